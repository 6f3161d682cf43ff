#include "sinterdem/study/calibrate.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/driver/cracks.hpp"
#include "sinterdem/driver/history_columns.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/study/calibration.hpp"
#include "sinterdem/study/report_tool.hpp"

namespace sdem::calibration {

namespace {

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool holds_results(const fs::path& dir) {
    std::error_code ec;
    for (const char* name : {RunFolder::kManifestName, "history.csv", "summary.json", "case.toml",
                             "snapshots", "calibration.csv", "runs"})
        if (fs::exists(fs::symlink_status(dir / name, ec))) return true;
    return false;
}

}  // namespace

void Calibration::validate() {
    // The case, the overrides and every parameter key resolve before any run: each key at both of
    // its bounds, so that a key the reader does not know or whose value is not a number stops here.
    const Case base = read_case(o_.case_path, s_.overrides, "calibrate");
    case_threads_ = base.simulation.threads;
    if (s_.stop_after && std::none_of(base.stages.begin(), base.stages.end(),
                                      [&](const StageConfig& st) { return st.name == *s_.stop_after; })) {
        std::string names;
        for (const StageConfig& st : base.stages)
            names += fmt::format("{}'{}'", names.empty() ? "" : ", ", st.name);
        bad(s_, 0, "run.stop_after",
            fmt::format("the case has no stage '{}'; expected one of {}", *s_.stop_after, names));
    }
    for (Parameter& p : s_.parameters) {
        std::optional<double> now;
        try {
            now = case_number(o_.case_path, s_.overrides, p.key, "calibrate");
            for (double bound : {p.min, p.max}) {
                std::vector<std::string> ov = s_.overrides;
                ov.push_back(fmt::format("{}={}", p.key, bound));
                (void)read_case(o_.case_path, ov, "calibrate");
            }
        } catch (const InputError& e) {
            bad(s_, p.line, "parameter.key", fmt::format("'{}' cannot be fitted: {}", p.key, e.what()));
        }
        // The start: the case's value, or the middle of the range when the case has none inside it.
        p.start =
            now && *now >= p.min && *now <= p.max && (!p.log || *now > 0.0) ? to_normalized(p, *now) : 0.5;
    }
    double end = 0.0;
    for (const StageConfig& st : case_for(s_.overrides).stages) end += st.duration;
    // The numeric columns of history.csv (stage and rve hold names).
    std::vector<std::string> walls;
    for (const WallConfig& w : base.walls) walls.push_back(w.name);
    std::set<std::string> columns;
    for (const std::string& c : history_columns(walls, CrackLog(base).enabled()))
        if (c != "stage" && c != "rve") columns.insert(c);
    for (const Target& g : s_.targets) {
        if (g.kind == Target::kSummary) continue;
        if (!columns.count(g.column)) {
            std::string list;
            for (const std::string& c : columns) list += fmt::format("{}{}", list.empty() ? "" : ", ", c);
            bad(s_, g.line, "target.column",
                fmt::format("history.csv has no column '{}'; expected one of {}", g.column, list));
        }
        const double last = g.kind == Target::kPoint ? g.time : g.curve.back().time;
        if (last > end * (1.0 + 1e-12))
            bad(s_, g.line, g.kind == Target::kPoint ? "target.time" : "target.file",
                fmt::format("the target reaches t = {} s but the runs end at t = {} s{}", last, end,
                            s_.stop_after ? " (run.stop_after = '" + *s_.stop_after + "')" : ""));
    }
}

int Calibration::run() {
    validate();
    case_text_ = read_text(o_.case_path);
    // Runs at once: as many as the cores hold at the threads of each run (0: all cores).
    const int threads = o_.threads.value_or(case_threads_);
    const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    jobs_ = o_.jobs.value_or(threads == 0 ? 1 : std::max(1, cores / threads));
    std::error_code ec;
    if (o_.force && o_.resume) throw InputError("--force and --resume cannot be combined");
    if (fs::exists(dir_ / "history.csv", ec))
        throw InputError(
            fmt::format("{} holds a single run (history.csv); expected a new or a calibration folder "
                        "for --out",
                        dir_.string()));
    if (!o_.force && !o_.resume && holds_results(dir_))
        throw InputError(
            fmt::format("{} holds the results of another calibration; pass --resume to continue it or "
                        "--force to overwrite it",
                        dir_.string()));
    folder_.emplace(RunFolder::prepare(dir_, o_.force, o_.resume));
    fs::create_directories(dir_ / "runs");

    const InterruptScope interrupts;  // a signal between runs stops before the next one
    int code = kExitOk;
    try {
        optimize();
        if (s_.sensitivity) sensitivity();
    } catch (const Interrupted& i) {
        code = i.code;
    } catch (const RuntimeFailure& e) {
        fmt::print(stderr, "sinterdem: the calibration stopped: {}\n", e.what());
        code = kExitRuntime;
    }
    if (evals_.empty()) return code;
    write_table();
    const fs::path best_case = dir_ / "runs" / evals_[best_].hash / "case.toml";
    folder_->record("best.toml");
    write_file_atomically(folder_->path("best.toml"), read_text(best_case));
    if (code == kExitSigint || code == kExitSigterm) {
        if (!o_.quiet)
            fmt::print(
                stderr,
                "sinterdem calibrate: interrupted; continue with --resume (finished runs are cached)\n");
        write_report(kExitRuntime);
        return code;
    }
    int plots = kExitOk;
    write_report(kExitOk);  // calibration.json for the plots
    try {
        plots = run_report_script({"calibration", dir_.string()});
    } catch (const std::runtime_error& e) {
        fmt::print(stderr, "sinterdem: calibration.csv is written, but not the plots: {}\n", e.what());
        plots = kExitRuntime;
    }
    if (plots != kExitOk) write_report(plots);
    for (const std::string& w : warnings_) fmt::print(stderr, "sinterdem calibrate: WARNING: {}\n", w);
    if (!o_.quiet)
        fmt::print(stderr, "sinterdem calibrate: {} runs ({} cached); best objective {:.6g}; report in {}\n",
                   evals_.size(), cache_hits_, evals_[best_].objective, (dir_ / "calibration.md").string());
    if (code != kExitOk) return code;
    return plots == kExitOk ? kExitOk : kExitRuntime;
}

}  // namespace sdem::calibration

namespace sdem {

int run_calibration(const CalibrateOptions& options) {
    if (options.budget && *options.budget < 1) throw InputError("--budget: expected at least 1 run");
    if (options.jobs && *options.jobs < 1) throw InputError("--jobs: expected at least 1 run at once");
    calibration::Calibration c(options, calibration::read_spec(options.spec_path));
    return c.run();
}

}  // namespace sdem
