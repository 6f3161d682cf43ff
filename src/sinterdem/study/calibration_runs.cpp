#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string_view>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/driver/checkpoint.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/study/calibration.hpp"
#include "sinterdem/study/child_runs.hpp"

namespace sdem::calibration {

namespace {

std::string hex64(std::uint64_t h) {
    return fmt::format("{:016x}", h);
}

std::uint64_t fnv1a(std::string_view text) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char ch : text) {
        h ^= ch;
        h *= 1099511628211ull;
    }
    return h;
}

}  // namespace

void Calibration::write_record(const Evaluation& e) {
    nlohmann::json j;
    j["parameters"] = nlohmann::json::object();
    for (std::size_t i = 0; i < e.x.size(); ++i) j["parameters"][s_.parameters[i].key] = e.x[i];
    j["values"] = e.values;
    j["residuals"] = e.residuals;
    j["objective"] = e.objective;
    const std::string rel = "runs/" + e.hash + ".json";
    folder_->record(rel);
    write_file_atomically(folder_->path(rel), j.dump(2) + "\n");
}

std::optional<Evaluation> Calibration::read_record(const std::string& hash, const std::vector<double>& u) {
    const fs::path p = dir_ / "runs" / (hash + ".json");
    std::error_code ec;
    if (!fs::exists(p, ec)) return std::nullopt;
    std::ifstream in(p);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.contains("objective") || !j.contains("values") || !j.contains("residuals"))
        return std::nullopt;  // a damaged record: the run is scored again
    Evaluation e;
    e.u = u;
    e.hash = hash;
    e.values = j["values"].get<std::vector<double>>();
    e.residuals = j["residuals"].get<std::vector<double>>();
    e.objective = j["objective"].get<double>();
    if (e.values.size() != s_.targets.size()) return std::nullopt;
    return e;
}

Calibration::Point Calibration::point_at(const std::vector<double>& u) const {
    Point p;
    p.x.resize(u.size());
    for (std::size_t i = 0; i < u.size(); ++i) p.x[i] = to_physical(s_.parameters[i], u[i]);
    p.overrides = overrides_for(p.x);
    // The hash covers everything a run depends on: the case file's text, the overrides (the
    // spec's and the fitted values, printed exactly) and the stage the runs stop after.
    std::string key = case_text_ + "\n--\n" + fs::absolute(o_.case_path).lexically_normal().string() + "\n";
    for (const std::string& ov : p.overrides) key += ov + "\n";
    key += "stop_after=" + s_.stop_after.value_or("") + "\n";
    p.hash = hex64(fnv1a(key));
    return p;
}

RunOptions Calibration::run_options(const fs::path& run_dir) const {
    RunOptions ro;
    ro.out_dir = run_dir.string();
    ro.threads = o_.threads;
    ro.quiet = true;
    std::error_code ec;
    ro.resume = fs::exists(run_dir / kCheckpointPath, ec);
    ro.force = !ro.resume;
    return ro;
}

void Calibration::prefetch(const std::vector<std::vector<double>>& points, const std::string& phase) {
    // Points the optimizer is known to ask next are run ahead, jobs_ at once, into the cache;
    // evaluate() then reads them in the optimizer's order, so the table is the same for any jobs_.
    if (jobs_ < 2) return;
    std::vector<std::pair<Point, std::vector<double>>> todo;
    std::vector<ProcessRun> runs;
    std::set<std::string> queued;
    std::size_t row = evals_.size();
    for (const std::vector<double>& u : points) {
        Point p = point_at(u);
        if (seen_.count(p.hash) || !queued.insert(p.hash).second) continue;
        ++row;
        if (read_record(p.hash, u)) continue;
        const fs::path run_dir = dir_ / "runs" / p.hash;
        ProcessRun r{case_for(p.overrides), run_options(run_dir), ""};
        r.announce = fmt::format("sinterdem calibrate: run {} ({}{}) -> {}\n", row, phase,
                                 r.options.resume ? ", resumed" : "", run_dir.string());
        runs.push_back(std::move(r));
        todo.emplace_back(std::move(p), u);
    }
    if (todo.size() < 2) return;  // nothing to share: evaluate() runs it
    const std::vector<int> codes = run_processes(runs, jobs_, o_.quiet);
    for (std::size_t k = 0; k < todo.size(); ++k) {
        if (codes[k] != kExitOk) continue;  // evaluate() runs it again in turn and reports it
        Evaluation e;
        e.hash = todo[k].first.hash;
        e.u = todo[k].second;
        try {
            score_run(s_, dir_ / "runs" / e.hash, e);
        } catch (const RuntimeFailure&) {
            continue;  // reported by evaluate() in turn
        }
        write_record(e);
        prefetched_.insert(e.hash);
    }
}

Evaluation Calibration::evaluate(const std::vector<double>& u, const std::string& phase) {
    const Point p = point_at(u);
    const std::vector<double>& x = p.x;
    const std::string& hash = p.hash;
    if (const auto it = seen_.find(hash); it != seen_.end()) {
        Evaluation e = evals_[it->second];
        e.phase = phase;
        e.cached = true;
        return e;  // the same point again this session: no new row
    }
    if (const int signal = pending_interrupt()) throw Interrupted{interrupt_exit_code(signal)};

    const fs::path run_dir = dir_ / "runs" / hash;
    std::optional<Evaluation> cached = read_record(hash, u);
    Evaluation e;
    if (cached && prefetched_.count(hash)) {
        e = *cached;  // run ahead this time
        ++runs_done_;
    } else if (cached) {
        e = *cached;
        e.cached = true;
        ++cache_hits_;
    } else {
        const Case c = case_for(p.overrides);
        const RunOptions ro = run_options(run_dir);
        const std::string announce =
            fmt::format("sinterdem calibrate: run {} ({}{}) -> {}\n", evals_.size() + 1, phase,
                        ro.resume ? ", resumed" : "", run_dir.string());
        int code = kExitOk;
        if (jobs_ > 1) {
            // In a process of its own, so that this one never starts OpenMP threads and can fork.
            code = run_processes({ProcessRun{c, ro, announce}}, 1, o_.quiet)[0];
            if (code < 0) throw Interrupted{interrupt_exit_code(pending_interrupt())};
            if (code == kExitInput)
                throw InputError(fmt::format("the run in {} stopped on bad input (above)", run_dir.string()));
        } else {
            if (!o_.quiet) fmt::print(stderr, "{}", announce);
            code = run_resuming(c, ro);
        }
        if (code == kExitSigint || code == kExitSigterm) throw Interrupted{code};
        if (code != kExitOk)
            throw RuntimeFailure(fmt::format("the run in {} exited with {}", run_dir.string(), code));
        ++runs_done_;
        e.hash = hash;
        e.u = u;
        score_run(s_, run_dir, e);
        write_record(e);
    }
    e.x = x;
    e.phase = phase;
    seen_[hash] = evals_.size();
    evals_.push_back(e);
    if (e.objective < evals_[best_].objective) best_ = evals_.size() - 1;
    write_table();
    if (!o_.quiet)
        fmt::print(stderr, "sinterdem calibrate: run {}{}: objective {:.6g}\n", evals_.size(),
                   e.cached ? " (cached)" : "", e.objective);
    return e;
}

}  // namespace sdem::calibration
