#include "sinterdem/driver/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "sinterdem/core/error.hpp"
#include "sinterdem/driver/plausibility.hpp"
#include "sinterdem/driver/snapshot.hpp"
#include "sinterdem/driver/time_step_control.hpp"
#include "sinterdem/generate/specimen.hpp"

namespace sdem {

namespace {

// How often the automatic time step is re-evaluated (steps).
constexpr std::uint64_t kTimeStepRefresh = 100;

}  // namespace

Runner::Runner(const Case& c, const RunOptions& o, RunFolder folder, Clock::time_point start,
               std::uint64_t fingerprint, const Checkpoint* resume)
    : start_(start), options_(o), folder_(std::move(folder)), sim_(c), fingerprint_(fingerprint) {
    const auto& cs = sim_.config();
    explicit_dt_ = cs.simulation.time_step.value_or(0.0);
    total_duration_ = 0.0;
    for (const auto& s : cs.stages) total_duration_ += s.duration;
    history_every_ = cs.output.history_every.value_or(total_duration_ / 200.0);
    for (auto id : cs.output.track) track_ids_.push_back(id);
    is_tty_ = isatty(STDERR_FILENO) != 0;
    if (cs.output.elastic_probe) probe_stage_ = checked_probe_stage(cs);
    if (resume) {
        // case.toml deleted since the start: a run from a particle file rewrites it exactly, from
        // the case and the state before the checkpoint replaces it; a generated specimen's
        // case (punch placed by the generator) cannot be rebuilt from here.
        const bool case_lost = !std::filesystem::exists(folder_.path("case.toml"));
        if (case_lost && !c.particles.generate)
            restored_case_ =
                resolved_case_text(explicit_dt_ > 0.0 ? explicit_dt_ : sim_.critical_time_step());
        else if (case_lost)
            throw InputError(
                fmt::format("cannot resume the run in {}: its case.toml is missing (deleted?), and the "
                            "resolved case of a generated specimen cannot be rebuilt; put it back, "
                            "or start the run afresh with --force",
                            o.out_dir));
        restore(*resume);
        restore_snapshots(c);
        require_snapshots();
    } else {
        dt_ = explicit_dt_ > 0.0 ? explicit_dt_ : sim_.critical_time_step();
        if (!(dt_ > 0.0) || !std::isfinite(dt_))
            throw InputError(input_error_message(cs.path, cs.line_of("simulation.time_step"),
                                                 "simulation.time_step",
                                                 "the automatic time step could not be estimated (no "
                                                 "particles?); give a value in seconds"));
        min_dt_ = max_dt_ = dt_;
    }
    warnings_ = plausibility_warnings(cs, dt_);
    for (const std::string& w : warnings_) fmt::print(stderr, "sinterdem: WARNING: {}\n", w);
    last_checkpoint_ = Clock::now();
}

void Runner::attach_specimen(const GeneratedSpecimen& g) {
    write_specimen_files(folder_, g.particles, sim_.config());
    specimen_ = g.quality;
}

int Runner::run() {
    try {
        return run_stages();
    } catch (const RuntimeFailure& e) {
        // The outputs so far stay readable; the checkpoint of the last good state is kept, never
        // replaced by the failed one.
        status_ = "failed";
        error_ = e.what();
        try {
            history_.flush();
            cracks_.flush();
            track_.flush();
            write_summary();
        } catch (const std::exception&) {
            // The failure being reported matters more than a summary that could not be written.
        }
        if (!have_checkpoint_) throw;
        throw RuntimeFailure(fmt::format(
            "{}; the checkpoint of the last good state (t = {} s, step {}) is kept in {}", e.what(),
            checkpoint_time_, checkpoint_steps_, folder_.path(kCheckpointPath).string()));
    }
}

int Runner::run_stages() {
    const auto& cs = sim_.config();
    std::size_t first = 0;
    bool inside_first = false;  // resumed in the middle of stage `first`: it has begun already
    double t = 0.0;
    if (resumed_) {
        reopen_logs();
        if (!restored_case_.empty()) {
            folder_.record("case.toml");
            write_file_atomically(folder_.path("case.toml"), restored_case_);
        }
        first = resume_.stage + (resume_.stage_finished ? 1 : 0);
        inside_first = !resume_.stage_finished;
        // Stage start times summed in the same order as an uninterrupted run sums them.
        for (std::size_t k = 0; k < first && k < cs.stages.size(); ++k) t += cs.stages[k].duration;
        if (!options_.quiet)
            fmt::print(stderr, "sinterdem: resuming at t = {} s (step {}) from {}\n", sim_.time(),
                       sim_.steps(), folder_.path(kCheckpointPath).string());
    } else {
        write_resolved_case();
        open_logs();
        write_history_row();
        write_track_rows();
        save_checkpoint(0, false);
        if (const int signal = pending_interrupt()) return interrupted(signal);
    }
    for (std::size_t k = first; k < cs.stages.size(); ++k) {
        const StageConfig& stage = cs.stages[k];
        if (!(inside_first && k == first)) sim_.begin_stage(k, t);
        const double t_end = t + stage.duration;
        if (const int signal = run_stage(k, t_end)) return interrupted(signal);
        t = t_end;
        sim_.set_time(t_end);
        write_history_row();
        check_quasi_static(stage.name);
        check_wall_targets(stage.name);
        if (cs.output.snapshots) snapshots_[stage.name] = write_snapshot(folder_, sim_, stage.name);
        if (probe_stage_ && *probe_stage_ == k) effective_elastic_ = elastic_probe_json(stage.name);
        history_.flush();
        cracks_.flush();
        track_.flush();
        write_summary();
        save_checkpoint(k, true);
        if (const int signal = pending_interrupt()) return interrupted(signal);
    }
    history_.close();
    cracks_.close();
    track_.close();
    status_ = "completed";
    write_summary();
    if (!options_.quiet)
        fmt::print(stderr, "sinterdem: finished {} steps in {:.1f} s; results in {}\n", sim_.steps(),
                   wall_seconds(), options_.out_dir);
    return kExitOk;
}

int Runner::run_stage(std::size_t k, double t_end) {
    const auto& cs = sim_.config();
    for (;;) {
        const double remaining = t_end - sim_.time();
        if (remaining <= 1e-12 * std::max(1.0, std::abs(t_end))) break;
        if (sim_.steps() % kTimeStepRefresh == 0) refresh_time_step();
        // The last step of a stage is shortened (or a near-multiple stretched by < 1e-6) so the
        // stage ends exactly on time.
        const bool last = remaining <= dt_ * (1.0 + 1e-6);
        const double step = last ? remaining : dt_;
        sim_.advance(step, keeps_pair_forces(last));  // throws RuntimeFailure on a non-finite state
        if (cracks_.enabled()) cracks_.record_bonds(sim_);
        if (last) sim_.set_time(t_end);
        if (sim_.steps() % std::uint64_t(cs.output.track_every) == 0) write_track_rows();
        if (history_due(sim_.time()) && !last) write_history_row();
        if (sim_.steps() % 1000 == 0) progress();
        // Checkpoints only read the state, so when they happen does not change the results.
        if (const int signal = pending_interrupt()) {
            save_checkpoint(k, false);
            return signal;
        }
        if (checkpoint_due(sim_.steps())) save_checkpoint(k, false);
    }
    return 0;
}

void Runner::refresh_time_step() {
    dt_ = refreshed_time_step(sim_, dt_, explicit_dt_, warned_above_bound_);
    if (explicit_dt_ > 0.0) return;
    min_dt_ = std::min(min_dt_, dt_);
    max_dt_ = std::max(max_dt_, dt_);
}

bool Runner::step_beyond_limit() const {
    const Simulation::TimeStepBounds b = sim_.time_step_bounds();
    if (dt_ <= b.stability) return false;
    return explicit_dt_ <= 0.0 || dt_ > sim_.network_stability(dt_).critical_step;
}

int Runner::interrupted(int signal) {
    status_ = "interrupted";
    interrupted_by_ = interrupt_name(signal);
    history_.flush();
    cracks_.flush();
    track_.flush();
    write_summary();
    fmt::print(stderr,
               "sinterdem: interrupted by {} at t = {} s (step {}); outputs so far and the checkpoint (t "
               "= {} s) are in "
               "{}; continue with --resume\n",
               interrupted_by_, sim_.time(), sim_.steps(), checkpoint_time_, options_.out_dir);
    return interrupt_exit_code(signal);
}

void Runner::progress() {
    if (options_.quiet) return;
    const double w = wall_seconds();
    if (w - last_progress_ < (is_tty_ ? 0.5 : 10.0)) return;
    last_progress_ = w;
    const auto& cs = sim_.config();
    const double done = std::clamp(sim_.time() / total_duration_, 0.0, 1.0);
    const double eta = done > 0.0 ? w * (1.0 - done) / done : 0.0;
    const std::string line =
        fmt::format("stage {} ({}/{}): t = {:.6g} s, {:.1f} % done, {:.0f} s left, {} steps",
                    cs.stages[sim_.stage()].name, sim_.stage() + 1, cs.stages.size(), sim_.time(),
                    100.0 * done, eta, sim_.steps());
    if (is_tty_)
        fmt::print(stderr, "\r{:<100}", line);
    else
        fmt::print(stderr, "{}\n", line);
    std::fflush(stderr);
}

}  // namespace sdem
