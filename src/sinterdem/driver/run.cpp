#include "sinterdem/driver/run.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sinterdem/analysis/elastic_probe.hpp"
#include "sinterdem/analysis/neck_population.hpp"
#include "sinterdem/analysis/statistics.hpp"
#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/driver/checkpoint.hpp"
#include "sinterdem/driver/guards.hpp"
#include "sinterdem/driver/plausibility.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/generate/specimen.hpp"
#include "sinterdem/io/case_writer.hpp"
#include "sinterdem/io/particle_file.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/output/csv.hpp"
#include "sinterdem/output/run_folder.hpp"
#include "sinterdem/output/vtu.hpp"

namespace sdem {

namespace {

using Clock = std::chrono::steady_clock;

// How often the automatic time step is re-evaluated (steps).
constexpr std::uint64_t kTimeStepRefresh = 100;

nlohmann::json matrix_json(const Mat3& m) {
    nlohmann::json a = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) a.push_back({m.m[r][0], m.m[r][1], m.m[r][2]});
    return a;
}

nlohmann::json stats_json(const SampleStatistics& s) {
    nlohmann::json j;
    j["count"] = s.count;
    if (s.count == 0) {
        j["mean"] = j["std"] = j["min"] = j["max"] = j["p01"] = j["p99"] = nullptr;
    } else {
        j["mean"] = s.mean;
        j["std"] = s.std;
        j["min"] = s.min;
        j["max"] = s.max;
        j["p01"] = s.p01;
        j["p99"] = s.p99;
    }
    return j;
}

// Position of a plane along the coordinate axis closest to its normal (its z for a punch), or
// along the normal for a tilted plane.
double plane_position(const Wall& w) {
    const Vec3& n = w.normal;
    const Vec3 a{std::abs(n.x), std::abs(n.y), std::abs(n.z)};
    const int k = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    return a[k] > 1.0 - 1e-12 ? w.point[k] : dot(w.point, n);
}

// [output] elastic_probe: the stage it runs after, or an input error naming why it cannot run.
std::optional<std::size_t> checked_probe_stage(const Case& cs) {
    const auto fail = [&](const std::string& why) {
        throw InputError(input_error_message(cs.path, cs.line_of("output.elastic_probe"),
                                             "output.elastic_probe", why + "; set elastic_probe = false"));
    };
    if (const std::string why = elastic_probe_unsupported(cs); !why.empty()) fail(why);
    const std::optional<std::size_t> k = elastic_probe_stage(cs);
    if (!k) fail("no stage ends with the walls holding the specimen");
    return k;
}

class Runner {
  public:
    // RESUME: the verified checkpoint of this folder to continue from (nullptr: a new run).
    // FOLDER: the output folder, claimed for this run (RunFolder::prepare).
    Runner(const Case& c, const RunOptions& o, RunFolder folder, Clock::time_point start,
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

    // A generated specimen: specimen.csv/.vtu go into the run folder, its quality into
    // summary.json as "specimen".
    void attach_specimen(const GeneratedSpecimen& g) {
        write_specimen_files(folder_, g.particles, sim_.config());
        specimen_ = g.quality;
    }

    // Returns the exit code: 0, or 130 / 143 after a signal.
    int run() {
        try {
            return run_stages();
        } catch (const RuntimeFailure& e) {
            // The outputs so far stay readable; the checkpoint of the last good state is kept, never
            // replaced by the failed one.
            status_ = "failed";
            error_ = e.what();
            try {
                history_.flush();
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

  private:
    double wall_seconds() const {
        return wall_offset_ + std::chrono::duration<double>(Clock::now() - start_).count();
    }

    int run_stages() {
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
            if (cs.output.snapshots) write_snapshot(stage.name);
            if (probe_stage_ && *probe_stage_ == k) effective_elastic_ = elastic_probe_json(stage.name);
            history_.flush();
            track_.flush();
            write_summary();
            save_checkpoint(k, true);
            if (const int signal = pending_interrupt()) return interrupted(signal);
        }
        history_.close();
        track_.close();
        status_ = "completed";
        write_summary();
        if (!options_.quiet)
            fmt::print(stderr, "sinterdem: finished {} steps in {:.1f} s; results in {}\n", sim_.steps(),
                       wall_seconds(), options_.out_dir);
        return kExitOk;
    }

    // Steps stage K to T_END. Returns 0 when it ended, or the signal that stopped it after the
    // checkpoint was written.
    int run_stage(std::size_t k, double t_end) {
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

    // Whether the coming step must keep each pair's force (Simulation::advance): when the
    // history row or the stage's snapshot after it reads the stresses, and when a checkpoint is
    // due after it, so that a checkpoint holds the forces of its state. (One that falls due during
    // the step holds those of an earlier step: nothing reads them before the next step overwrites
    // them.)
    bool keeps_pair_forces(bool last) const {
        // dt_: the time after the step unless it is the last.
        return last || history_due(sim_.time() + dt_) || checkpoint_due(sim_.steps() + 1) ||
               pending_interrupt() != 0;
    }

    // Whether a history row is due at time t, and a periodic checkpoint after step `steps` (looked
    // at every 16 steps).
    bool history_due(double t) const { return t >= next_history_ - 1e-12 * std::abs(next_history_); }
    bool checkpoint_due(std::uint64_t steps) const {
        return steps % 16 == 0 && Clock::now() - last_checkpoint_ >=
                                      std::chrono::duration<double>(sim_.config().output.checkpoint_every);
    }

    // Every kTimeStepRefresh steps: the step taken since the last refresh (or the given one, about
    // to be taken) must not exceed the stability limit of the contacts as they are now; then the
    // automatic step follows them.
    void refresh_time_step() {
        const Simulation::TimeStepBounds b = sim_.time_step_bounds();
        if (dt_ > b.stability)
            throw RuntimeFailure(
                fmt::format("the time step {:.6g} s exceeds the stability limit {:.6g} s of the contacts of "
                            "particle {} at t = {} s "
                            "(step {}): {}",
                            dt_, b.stability, b.particle, sim_.time(), sim_.steps(),
                            explicit_dt_ > 0.0
                                ? "give a smaller [simulation] time_step"
                                : "the contacts stiffened faster than the automatic time step follows; lower "
                                  "time_step_safety"));
        // "auto" mass scaling follows the stiffness, so the step stays at its target.
        Simulation::TimeStepBounds now = b;
        if (sim_.mass_scaling_auto()) {
            sim_.adapt_mass_scaling();
            now = sim_.time_step_bounds();
        }
        if (explicit_dt_ > 0.0) return;
        dt_ = now.automatic(sim_.config().simulation.time_step_safety);
        min_dt_ = std::min(min_dt_, dt_);
        max_dt_ = std::max(max_dt_, dt_);
    }

    // After a signal: the checkpoint is written (run_stage), now the outputs so far.
    int interrupted(int signal) {
        status_ = "interrupted";
        interrupted_by_ = interrupt_name(signal);
        history_.flush();
        track_.flush();
        write_summary();
        fmt::print(stderr,
                   "sinterdem: interrupted by {} at t = {} s (step {}); outputs so far and the checkpoint (t "
                   "= {} s) are in "
                   "{}; continue with --resume\n",
                   interrupted_by_, sim_.time(), sim_.steps(), checkpoint_time_, options_.out_dir);
        return interrupt_exit_code(signal);
    }

    // Writes DIR/checkpoint/checkpoint.bin atomically, with the logs flushed first so that their
    // recorded lengths are on the disk. STAGE is the current stage, FINISHED whether its
    // end-of-stage outputs are written.
    void save_checkpoint(std::size_t stage, bool finished) {
        last_checkpoint_ = Clock::now();
        // A state whose step already exceeds the stability limit is on its way to blowing up:
        // keep the previous checkpoint.
        if (dt_ > sim_.time_step_bounds().stability) return;
        // An implausible state is a failure, never a checkpoint (checkpoints fall due by the wall
        // clock, so what they see does not go into the summary).
        check_plausibility(false);
        history_.flush();
        track_.flush();
        RunnerState r;
        r.stage = stage;
        r.stage_finished = finished;
        r.time_step = dt_;
        r.time_step_min = min_dt_;
        r.time_step_max = max_dt_;
        r.next_history = next_history_;
        r.max_ratio = max_ratio_;
        r.max_unbalanced = max_unbalanced_;
        r.last_ratio = last_ratio_;
        r.last_unbalanced = last_unbalanced_;
        r.max_elastic = max_elastic_;
        r.max_contact_force = max_contact_force_;
        r.wall_seconds = wall_seconds();
        r.history_bytes = history_.size();
        r.track_bytes = track_.is_open() ? track_.size() : 0;
        nlohmann::json outputs;
        outputs["snapshots"] = snapshots_;
        outputs["specimen"] = specimen_;
        outputs["stages_exceeding_limits"] = quasi_static_violations_;
        outputs["walls_off_target"] = walls_off_target_;
        outputs["plausibility"] = plausibility_;
        if (!effective_elastic_.is_null()) outputs["effective_elastic"] = effective_elastic_;
        r.outputs_json = outputs.dump();
        const std::string bytes = encode_checkpoint(sim_, r, fingerprint_);
        std::filesystem::create_directories(folder_.path("checkpoint"));
        folder_.record(kCheckpointPath);
        write_file_atomically(folder_.path(kCheckpointPath), bytes);
        // A stage end's checkpoint is kept as well: --resume writes the stage's snapshot again
        // from it if the snapshot was deleted.
        if (finished && sim_.config().output.snapshots) {
            folder_.record(stage_checkpoint_path(stage));
            write_file_atomically(folder_.path(stage_checkpoint_path(stage)), bytes);
        }
        have_checkpoint_ = true;
        checkpoint_time_ = sim_.time();
        checkpoint_steps_ = sim_.steps();
    }

    void restore(const Checkpoint& cp) {
        restore_simulation(sim_, cp, folder_.path(kCheckpointPath).string());
        const RunnerState& r = cp.runner;
        dt_ = r.time_step;
        min_dt_ = r.time_step_min;
        max_dt_ = r.time_step_max;
        next_history_ = r.next_history;
        max_ratio_ = r.max_ratio;
        max_unbalanced_ = r.max_unbalanced;
        last_ratio_ = r.last_ratio;
        last_unbalanced_ = r.last_unbalanced;
        max_elastic_ = r.max_elastic;
        max_contact_force_ = r.max_contact_force;
        wall_offset_ = r.wall_seconds;
        const nlohmann::json outputs = nlohmann::json::parse(r.outputs_json, nullptr, false);
        if (outputs.is_discarded() || !outputs.is_object())
            throw InputError(fmt::format("cannot resume from {}: its output record is damaged",
                                         folder_.path(kCheckpointPath).string()));
        snapshots_ = outputs.value("snapshots", nlohmann::json::object());
        specimen_ = outputs.value("specimen", nlohmann::json());
        quasi_static_violations_ = outputs.value("stages_exceeding_limits", std::vector<std::string>{});
        walls_off_target_ = outputs.value("walls_off_target", nlohmann::json::array());
        plausibility_ = outputs.value("plausibility", nlohmann::json());
        effective_elastic_ = outputs.value("effective_elastic", nlohmann::json());
        resume_ = r;
        resumed_ = true;
        have_checkpoint_ = true;
        checkpoint_time_ = cp.time;
        checkpoint_steps_ = cp.steps;
    }

    // Cuts the logs back to their length at the checkpoint: rows written after it are written again.
    void reopen_logs() {
        folder_.record("history.csv");
        history_.reopen_for_resume(folder_.path("history.csv"), resume_.history_bytes);
        if (!track_ids_.empty()) {
            folder_.record("track.csv");
            track_.reopen_for_resume(folder_.path("track.csv"), resume_.track_bytes);
        }
    }

    void progress() {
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

    // The resolved case reruns to the same results: what the run chooses itself and keeps adapting
    // (time_step and mass_scaling "auto") stays "auto", its starting values go into comments; the
    // neighbour skin, fixed for the run, is written as the number the run uses. DT: the first
    // time step.
    std::string resolved_case_text(double dt) const {
        Case resolved = sim_.config();
        resolved.simulation.neighbor_skin = sim_.skin();
        // A generated specimen (specimen.csv of this folder) is named relative to the folder, where
        // the resolved case lies, so that the folder can be moved and still reruns.
        const std::filesystem::path specimen =
            std::filesystem::absolute(folder_.path("specimen.csv")).lexically_normal();
        if (!resolved.particles.file.empty() &&
            std::filesystem::path(resolved.particles.file).lexically_normal() == specimen)
            resolved.particles.file = "specimen.csv";
        std::string text;
        if (explicit_dt_ <= 0.0)
            text += fmt::format(
                "# time_step = \"auto\": {:.6g} s at the start of the run (see summary.json)\n", dt);
        if (sim_.mass_scaling_auto())
            text += fmt::format(
                "# mass_scaling = \"auto\": per particle, {:.6g} to {:.6g} at the start of the run (see "
                "summary.json)\n",
                sim_.mass_scaling_min(), sim_.mass_scaling());
        return text + case_to_toml(resolved);
    }

    void write_resolved_case() {
        folder_.record("case.toml");
        write_file_atomically(folder_.path("case.toml"), resolved_case_text(dt_));
    }

    static std::string stage_checkpoint_path(std::size_t stage) {
        return fmt::format("checkpoint/stage-{}.bin", stage);
    }
    static constexpr const char* kSnapshotFiles[] = {"particles.csv", "particles.vtu", "necks.csv",
                                                     "necks.vtu"};
    bool snapshot_complete(const std::string& stage) const {
        for (const char* name : kSnapshotFiles)
            if (!std::filesystem::exists(folder_.path("snapshots/" + stage + "/" + name))) return false;
        return true;
    }

    // On resume: the snapshot of a finished stage deleted since is written again from the
    // checkpoint of that stage end (the same state, so the same bytes). C: the case the
    // simulation was built from.
    void restore_snapshots(const Case& c) {
        const auto& stages = sim_.config().stages;
        for (std::size_t k = 0; k < stages.size(); ++k) {
            const std::string& name = stages[k].name;
            if (!snapshots_.contains(name) || snapshot_complete(name)) continue;
            const std::filesystem::path kept = folder_.path(stage_checkpoint_path(k));
            if (!std::filesystem::exists(kept)) continue;  // require_snapshots names the loss
            const Checkpoint cp = read_checkpoint(kept);
            if (cp.fingerprint != fingerprint_ || cp.runner.stage != k || !cp.runner.stage_finished) continue;
            Simulation stage_end(c);
            restore_simulation(stage_end, cp, kept.string());
            std::swap(sim_, stage_end);
            write_snapshot(name);
            std::swap(sim_, stage_end);
        }
    }

    // A snapshot of a finished stage that could not be written again is named rather than
    // silently left out.
    void require_snapshots() const {
        for (const auto& [stage, snap] : snapshots_.items())
            for (const char* name : kSnapshotFiles) {
                const std::filesystem::path p = folder_.path("snapshots/" + stage + "/" + name);
                if (!std::filesystem::exists(p))
                    throw InputError(fmt::format(
                        "cannot resume the run in {}: {}, written at the end of the finished stage '{}', is "
                        "missing "
                        "(deleted?) and so is that stage end's checkpoint {}; put it back, or start the run "
                        "afresh "
                        "with --force",
                        options_.out_dir, p.string(), stage, stage_checkpoint_path(stage_index(stage))));
            }
    }
    std::size_t stage_index(const std::string& stage) const {
        const auto& stages = sim_.config().stages;
        for (std::size_t k = 0; k < stages.size(); ++k)
            if (stages[k].name == stage) return k;
        return stages.size();
    }

    void open_logs() {
        std::string header =
            "time,step,stage,temperature,relative_density,sxx,syy,szz,sxy,sxz,syz,sxx_sint,syy_sint,szz_sint,"
            "sxx_ve,syy_ve,szz_ve,kinetic_energy,contacts,necks,time_step,elastic_energy,kinetic_elastic_"
            "ratio,"
            "unbalanced_force_ratio";
        for (const auto& w : sim_.walls()) header += fmt::format(",{}_pressure,{}_position", w.name, w.name);
        header += ",rve";
        folder_.record("history.csv");
        history_.open(folder_.path("history.csv"), header);
        if (!track_ids_.empty()) {
            folder_.record("track.csv");
            track_.open(folder_.path("track.csv"), "time,step,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz");
        }
    }

    void write_history_row() {
        const MacroStress s = rve_stress_from_contacts(sim_);
        const Mat3 t = s.total.symmetric();
        std::string row;
        csv_append(row, sim_.time());
        csv_append(row, sim_.steps());
        csv_append(row, std::string_view(sim_.config().stages[sim_.stage()].name));
        csv_append(row, sim_.temperature());
        csv_append(row, sim_.solid_volume() / sim_.rve_volume());
        for (auto [r, c] : {std::pair{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}})
            csv_append(row, t.m[r][c]);
        for (int d = 0; d < 3; ++d) csv_append(row, s.sintering.m[d][d]);
        for (int d = 0; d < 3; ++d) csv_append(row, s.viscoelastic.m[d][d]);
        csv_append(row, sim_.kinetic_energy());
        csv_append(row, sim_.contact_count());
        csv_append(row, sim_.neck_count());
        csv_append(row, dt_);
        // Both ratios are taken against the largest load the run has carried so far, so that an
        // unloaded specimen at rest does not read as dynamic just because its stored energy is ~0.
        const double ke = sim_.fluctuating_kinetic_energy(), ee = sim_.elastic_energy();
        const Simulation::ForceBalance fb = sim_.force_balance();
        max_elastic_ = std::max(max_elastic_, ee);
        max_contact_force_ = std::max(max_contact_force_, fb.mean_contact);
        const double ratio = max_elastic_ > 0.0 ? ke / max_elastic_ : 0.0;
        const double ub = max_contact_force_ > 0.0 ? fb.mean_net / max_contact_force_ : 0.0;
        csv_append(row, ee);
        csv_append(row, ratio);
        csv_append(row, ub);
        if (sim_.steps() > 0) note_quasi_static(ratio, ub);
        last_ratio_ = ratio;
        last_unbalanced_ = ub;
        for (const auto& w : sim_.walls()) {
            const double area = sim_.wall_pressure_area(w);
            csv_append(row, area > 0.0 ? w.normal_force / area : 0.0);
            csv_append(row, w.is_plane() ? plane_position(w) : w.radius);
        }
        // Which volume relative_density and the stresses of the row use.
        csv_append(row, std::string_view(sim_.rve_is_specimen() ? "specimen" : "walls"));
        row += '\n';
        history_.append(row);
        check_plausibility();
        next_history_ = next_history_time(sim_.time());
    }

    // The first multiple k h of history_every beyond T (by more than the tolerance of
    // history_due), computed from T rather than accumulated: a sum h + h + ... stops moving once h
    // is below the spacing of the doubles near T, this never loops. An h too small to move past T
    // at all gives a row at every step (the input bounds duration / h, OutputConfig).
    double next_history_time(double t) const {
        const double h = history_every_, tolerance = 1e-12 * std::abs(t);
        const double k = std::floor((t + tolerance) / h) + 1.0;
        if (k * h > t + tolerance) return k * h;
        return (k + 1.0) * h;
    }

    // Quasi-static limits (docs/sintering.md), checked on the state every stage ends in (the
    // state its snapshot reports); the largest ratios over all history rows go to summary.json.
    // kinetic_elastic_ratio = KE of the non-affine motion / (largest elastic energy so far);
    // unbalanced_force_ratio =
    // mean |net force| / (largest mean |contact force| so far).
    static constexpr double kMaxKineticElasticRatio = 1e-3, kMaxUnbalancedForceRatio = 2e-2;
    void note_quasi_static(double ratio, double unbalanced) {
        max_ratio_ = std::max(max_ratio_, ratio);
        max_unbalanced_ = std::max(max_unbalanced_, unbalanced);
    }
    void check_quasi_static(const std::string& stage) {
        if (!sim_.mass_scaling_auto() && sim_.mass_scaling() == 1.0) return;  // real inertia: a dynamic run
        stage_max_ratio_ = last_ratio_;
        stage_max_unbalanced_ = last_unbalanced_;
        if (stage_max_ratio_ > kMaxKineticElasticRatio || stage_max_unbalanced_ > kMaxUnbalancedForceRatio) {
            fmt::print(
                stderr,
                "sinterdem: WARNING: stage '{}' did not end quasi-static: kinetic/elastic energy {:.3g} "
                "(limit {:.0e}), unbalanced-force ratio {:.3g} (limit {:.0e}); inertia of the scaled "
                "masses (mass scaling {:.3g}) may distort the results. Lower mass_scaling or give a smaller "
                "time_step with mass_scaling = \"auto\".\n",
                stage, stage_max_ratio_, kMaxKineticElasticRatio, stage_max_unbalanced_,
                kMaxUnbalancedForceRatio, sim_.mass_scaling());
            quasi_static_violations_.push_back(stage);
        }
        stage_max_ratio_ = stage_max_unbalanced_ = 0.0;
    }

    // The plausibility guard (driver/guards.hpp) on the current state: an implausible state
    // is a run-time failure; with RECORD (history rows) the largest overlaps and density so far go
    // to summary.json.
    void check_plausibility(bool record = true) {
        const PlausibilityState st = measure_plausibility(sim_);
        const std::string bad = implausibility(sim_, st);
        if (!record) {
            if (!bad.empty()) throw RuntimeFailure(bad);
            return;
        }
        nlohmann::json& j = plausibility_;
        if (j.is_null())
            j = {{"max_pair_overlap", 0.0},
                 {"max_wall_overlap", 0.0},
                 {"max_relative_density", 0.0},
                 {"limits",
                  {{"pair_overlap", kMaxPairOverlap},
                   {"wall_overlap", kMaxWallOverlap},
                   {"density_tolerance", kDensityTolerance}}}};
        if (st.max_pair_overlap > j["max_pair_overlap"].get<double>()) {
            j["max_pair_overlap"] = st.max_pair_overlap;
            j["max_pair_overlap_at"] = {{"time", sim_.time()}, {"particles", {st.pair_i, st.pair_j}}};
        }
        if (st.max_wall_overlap > j["max_wall_overlap"].get<double>()) {
            j["max_wall_overlap"] = st.max_wall_overlap;
            j["max_wall_overlap_at"] = {
                {"time", sim_.time()}, {"particle", st.wall_particle}, {"wall", st.wall}};
        }
        if (st.relative_density > j["max_relative_density"].get<double>()) {
            j["max_relative_density"] = st.relative_density;
            j["max_relative_density_at"] = {{"time", sim_.time()}, {"overlap_margin", st.overlap_margin}};
        }
        if (!bad.empty()) throw RuntimeFailure(bad);
    }

    // Every pressure-controlled wall against its target at the end of STAGE: off by more than
    // kWallTargetTolerance of its scale, the stage fails its quasi-static check (stderr and
    // summary.json); off by more than kWallTargetFailure, the run fails.
    void check_wall_targets(const std::string& stage) {
        std::string far;
        for (const WallTarget& t : wall_targets(sim_)) {
            if (!t.off) continue;
            const std::string what = fmt::format(
                "wall '{}' ends stage '{}' at {:.4g} Pa against its target {:.4g} Pa (t = {} s; tolerance {} "
                "of "
                "{:.4g} Pa)",
                t.wall, stage, t.pressure, t.target, sim_.time(),
                t.far ? kWallTargetFailure : kWallTargetTolerance, t.scale);
            walls_off_target_.push_back({{"stage", stage},
                                         {"wall", t.wall},
                                         {"pressure", t.pressure},
                                         {"target", t.target},
                                         {"scale", t.scale},
                                         {"failed", t.far}});
            if (std::find(quasi_static_violations_.begin(), quasi_static_violations_.end(), stage) ==
                quasi_static_violations_.end())
                quasi_static_violations_.push_back(stage);
            if (t.far) {
                if (far.empty()) far = what;
                continue;
            }
            fmt::print(stderr, "sinterdem: WARNING: {}: the stage did not end quasi-static.\n", what);
        }
        if (!far.empty())
            throw RuntimeFailure(
                fmt::format("{}: the load is not applied; the wall's speed is capped at {} mean particle "
                            "radii per servo time "
                            "(docs/design.md): lower mass_scaling, lengthen the stage, or bring the wall "
                            "closer to the specimen",
                            far, 1e-3));
    }

    void write_track_rows() {
        if (track_ids_.empty()) return;
        const auto& p = sim_.particles();
        const Vec3 g = sim_.config().simulation.gravity;
        std::string rows;
        for (auto id : track_ids_) {
            const std::int64_t i = sim_.index_of(id);
            if (i < 0) continue;
            const Vec3 f = p.f[i] - p.mass[i] * g;  // contact forces only
            csv_append(rows, sim_.time());
            csv_append(rows, sim_.steps());
            csv_append(rows, id);
            for (const Vec3* q : {&p.x[i], &p.v[i], &p.w[i], &f})
                for (int k = 0; k < 3; ++k) csv_append(rows, (*q)[k]);
            rows += '\n';
        }
        track_.append(rows);
    }

    void write_snapshot(const std::string& stage) {
        const auto& p = sim_.particles();
        const auto& mats = sim_.materials();
        const std::vector<Mat3> stress = particle_stresses(sim_);
        std::vector<std::size_t> order(p.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::sort(order.begin(), order.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });

        std::string csv =
            "id,material,x,y,z,radius,vx,vy,vz,wx,wy,wz,sxx,syy,szz,sxy,sxz,syz,hydrostatic,von_mises\n";
        std::vector<Vec3> points;
        VtuField f_radius{"radius", 1, {}}, f_vel{"velocity", 3, {}}, f_stress{"stress", 9, {}},
            f_hyd{"hydrostatic", 1, {}}, f_vm{"von_mises", 1, {}};
        VtuIntField f_mat{"material", 1, {}}, f_id{"id", 1, {}};
        std::map<std::string, std::vector<double>> hyd_by_material;
        std::vector<double> hyd_all;
        for (std::size_t i : order) {
            const Mat3 s = stress[i].symmetric();
            const double h = s.trace() / 3.0, vm = von_mises(s);
            csv_append(csv, p.id[i]);
            csv_append(csv, std::string_view(mats[sim_.case_material(i)].name));
            for (int k = 0; k < 3; ++k) csv_append(csv, p.x[i][k]);
            csv_append(csv, p.radius[i]);
            for (int k = 0; k < 3; ++k) csv_append(csv, p.v[i][k]);
            for (int k = 0; k < 3; ++k) csv_append(csv, p.w[i][k]);
            for (auto [r, c] : {std::pair{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}})
                csv_append(csv, s.m[r][c]);
            csv_append(csv, h);
            csv_append(csv, vm);
            csv += '\n';
            points.push_back(p.x[i]);
            f_radius.values.push_back(p.radius[i]);
            for (int k = 0; k < 3; ++k) f_vel.values.push_back(p.v[i][k]);
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) f_stress.values.push_back(s.m[r][c]);
            f_hyd.values.push_back(h);
            f_vm.values.push_back(vm);
            f_mat.values.push_back(sim_.case_material(i));
            f_id.values.push_back(p.id[i]);
            hyd_all.push_back(h);
            hyd_by_material[mats[sim_.case_material(i)].name].push_back(h);
        }
        const std::string dir = "snapshots/" + stage + "/";
        std::filesystem::create_directories(folder_.path(dir));
        auto write = [&](const std::string& name, const std::string& content) {
            folder_.record(dir + name);
            write_file_atomically(folder_.path(dir + name), content);
        };
        write("particles.csv", csv);
        write("particles.vtu", points_vtu(points, {f_radius, f_vel, f_stress, f_hyd, f_vm}, {f_mat, f_id}));
        // Necks (bonded contacts, paper Eq. 9–12): sigma = F / (pi a^2), tension positive; the
        // Maxwell / elastic force is repulsive-positive, so its stress is -F_M / A.
        std::vector<std::size_t> rank(p.size());
        for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = k;
        const auto& pl = sim_.pairs();
        const auto& pc = sim_.pair_contacts();
        // population: active / equilibrium / bond (analysis/neck_population.hpp); the active necks
        // are the paper's Eq. 9–12 population and get their own statistics.
        std::string necks = "i,j,neck_radius,sigma_sint,sigma_ve,sigma_total,population\n";
        std::vector<double> active_sint, active_ve, active_tot;
        std::vector<std::array<std::int64_t, 2>> lines;
        VtuField n_a{"neck_radius", 1, {}}, n_sint{"sigma_sint", 1, {}}, n_ve{"sigma_ve", 1, {}},
            n_tot{"sigma_total", 1, {}};
        // necks.vtu's population: the NeckPopulation code, 1 active, 2 equilibrium, 3 bond.
        VtuIntField n_pop{"population", 1, {}};
        for (std::size_t k = 0; k < pl.size(); ++k) {
            if (pc.state[k] == kFrictional) continue;
            const std::size_t a = pl.owner[k], b = pl.partner[k];
            const double r = pc.neck_radius[k] * (p.radius[a] + p.radius[b]), area = kPi * r * r;
            const double s_sint = pc.normal_sintering[k] / area, s_ve = -pc.normal_elastic[k] / area;
            csv_append(necks, p.id[a]);
            csv_append(necks, p.id[b]);
            csv_append(necks, r);
            csv_append(necks, s_sint);
            csv_append(necks, s_ve);
            csv_append(necks, s_sint + s_ve);
            const NeckPopulation population = neck_population(sim_, k);
            csv_append(necks, std::string_view(neck_population_name(population)));
            necks += '\n';
            if (population == NeckPopulation::kActive) {
                active_sint.push_back(s_sint);
                active_ve.push_back(s_ve);
                active_tot.push_back(s_sint + s_ve);
            }
            lines.push_back({static_cast<std::int64_t>(rank[a]), static_cast<std::int64_t>(rank[b])});
            n_a.values.push_back(r);
            n_sint.values.push_back(s_sint);
            n_ve.values.push_back(s_ve);
            n_tot.values.push_back(s_sint + s_ve);
            n_pop.values.push_back(static_cast<std::int64_t>(population));
        }
        write("necks.csv", necks);
        write("necks.vtu", lines_vtu(points, lines, {n_a, n_sint, n_ve, n_tot}, {n_pop}));

        const MacroStress ms = rve_stress_from_contacts(sim_);
        nlohmann::json snap;
        snap["time"] = sim_.time();
        snap["temperature"] = sim_.temperature();
        snap["relative_density"] = sim_.solid_volume() / sim_.rve_volume();
        snap["rve"] = sim_.rve_is_specimen() ? "specimen" : "walls";
        snap["macro_stress"] = {{"total", matrix_json(ms.total.symmetric())},
                                {"sintering", matrix_json(ms.sintering.symmetric())},
                                {"viscoelastic", matrix_json(ms.viscoelastic.symmetric())}};
        nlohmann::json hyd;
        hyd["all"] = stats_json(sample_statistics(hyd_all));
        for (const auto& m : mats)
            if (hyd_by_material.count(m.name))
                hyd[m.name] = stats_json(sample_statistics(hyd_by_material[m.name]));
        snap["particle_hydrostatic"] = hyd;
        snap["neck_stress"] = {{"total", stats_json(sample_statistics(n_tot.values))},
                               {"sintering", stats_json(sample_statistics(n_sint.values))},
                               {"viscoelastic", stats_json(sample_statistics(n_ve.values))}};
        snap["neck_stress_active"] = {{"total", stats_json(sample_statistics(active_tot))},
                                      {"sintering", stats_json(sample_statistics(active_sint))},
                                      {"viscoelastic", stats_json(sample_statistics(active_ve))}};
        snapshots_[stage] = snap;
    }

    // The effective elastic constants of the specimen at the end of STAGE (analysis/elastic_probe.hpp),
    // measured on a copy of the simulation: the run goes on from its own state.
    nlohmann::json elastic_probe_json(const std::string& stage) {
        const auto t0 = Clock::now();
        const ElasticProbeResult r = elastic_probe(sim_, dt_);
        nlohmann::json j;
        j["young_modulus"] = r.young_modulus;
        j["poisson_ratio"] = r.poisson_ratio;
        j["stage"] = stage;
        j["c33"] = r.c33;
        j["c13"] = r.c13;
        j["c11_plus_c12"] = r.c11_plus_c12;
        j["isotropy"] = r.isotropy;
        j["axial_isotropic"] = {{"young_modulus", r.young_axial_isotropic},
                                {"poisson_ratio", r.poisson_axial_isotropic}};
        j["lateral_isotropic"] = {{"young_modulus", r.young_lateral_isotropic},
                                  {"poisson_ratio", r.poisson_lateral_isotropic}};
        j["strain"] = ElasticProbeOptions{}.strain;
        j["relative_density"] = sim_.solid_volume() / sim_.rve_volume();
        j["converged"] = r.converged;
        j["max_unbalanced_force_ratio"] = r.worst_unbalanced;
        j["steps"] = r.steps;
        j["wall_seconds"] = std::chrono::duration<double>(Clock::now() - t0).count();
        return j;
    }

    void write_summary() {
        nlohmann::json j;
        j["steps"] = sim_.steps();
        j["wall_seconds"] = wall_seconds();
        j["time_step"] = dt_;
        j["time_step_min"] = min_dt_;
        j["time_step_max"] = max_dt_;
        j["mass_scaling"] = sim_.mass_scaling();
        j["mass_scaling_min"] = sim_.mass_scaling_min();
        j["mass_scaling_mode"] = sim_.mass_scaling_auto() ? "auto" : "fixed";
        j["quasi_static"] = {{"max_kinetic_elastic_ratio", max_ratio_},
                             {"max_unbalanced_force_ratio", max_unbalanced_},
                             {"limits",
                              {{"kinetic_elastic_ratio", kMaxKineticElasticRatio},
                               {"unbalanced_force_ratio", kMaxUnbalancedForceRatio},
                               {"wall_target", kWallTargetTolerance},
                               {"wall_target_failure", kWallTargetFailure}}},
                             {"stages_exceeding_limits", quasi_static_violations_},
                             {"walls_off_target", walls_off_target_}};
        if (!plausibility_.is_null()) j["plausibility"] = plausibility_;
        j["threads"] = omp_get_max_threads();
        j["particles"] = sim_.particles().size();
        j["neighbor_builds"] = sim_.neighbor_builds();
        j["neighbor_skin"] = sim_.skin();
        j["time"] = sim_.time();
        j["snapshots"] = snapshots_.is_null() ? nlohmann::json::object() : snapshots_;
        if (!specimen_.is_null()) j["specimen"] = specimen_;
        if (!effective_elastic_.is_null()) j["effective_elastic"] = effective_elastic_;
        // "running" while stages remain, then "completed", "interrupted" or "failed".
        j["status"] = status_;
        if (!interrupted_by_.empty()) j["interrupted_by"] = interrupted_by_;
        if (!error_.empty()) j["error"] = error_;
        j["warnings"] = warnings_;  // plausibility warnings of the input (driver/plausibility.hpp)
        folder_.record("summary.json");
        write_file_atomically(folder_.path("summary.json"), j.dump(2) + "\n");
    }

    Clock::time_point start_;
    RunOptions options_;
    RunFolder folder_;
    Simulation sim_;
    std::uint64_t fingerprint_ = 0;
    bool resumed_ = false;
    RunnerState resume_;  // where a resumed run continues
    Clock::time_point last_checkpoint_;
    bool have_checkpoint_ = false;
    double checkpoint_time_ = 0.0, wall_offset_ = 0.0;
    std::uint64_t checkpoint_steps_ = 0;
    std::string status_ = "running", interrupted_by_, error_;
    std::string restored_case_;  // case.toml to write again on resume (it was deleted), or empty
    AppendLog history_, track_;
    std::vector<std::int64_t> track_ids_;
    nlohmann::json snapshots_ = nlohmann::json::object();
    nlohmann::json specimen_;
    std::optional<std::size_t> probe_stage_;  // [output] elastic_probe: after this stage
    nlohmann::json effective_elastic_;
    double explicit_dt_ = 0.0, dt_ = 0.0, min_dt_ = 0.0, max_dt_ = 0.0;
    double total_duration_ = 0.0, history_every_ = 0.0, next_history_ = 0.0, last_progress_ = 0.0;
    bool is_tty_ = false;
    double max_ratio_ = 0.0, max_unbalanced_ = 0.0, stage_max_ratio_ = 0.0, stage_max_unbalanced_ = 0.0;
    double last_ratio_ = 0.0, last_unbalanced_ = 0.0, max_elastic_ = 0.0, max_contact_force_ = 0.0;
    std::vector<std::string> quasi_static_violations_;
    std::vector<std::string> warnings_;
    nlohmann::json walls_off_target_ = nlohmann::json::array();
    nlohmann::json plausibility_;
};

}  // namespace

int run_case(const Case& c, const RunOptions& options) {
    if (c.output.elastic_probe) checked_probe_stage(c);  // before a folder is claimed
    const int threads = options.threads.value_or(c.simulation.threads);
    if (threads > 0) omp_set_num_threads(threads);
    const std::uint64_t fingerprint = case_fingerprint(c);
    std::optional<Checkpoint> checkpoint;
    if (options.resume) {
        if (options.force)
            throw InputError("--force and --resume cannot be combined: --force discards the run in " +
                             options.out_dir + " that --resume would continue");
        const std::filesystem::path cp = std::filesystem::path(options.out_dir) / kCheckpointPath;
        std::error_code ec;
        // The advice must not send the user back here: a folder holding that run's files needs --force.
        if (!std::filesystem::exists(std::filesystem::symlink_status(cp, ec)) &&
            RunFolder::holds_results(options.out_dir))
            throw InputError(
                fmt::format("cannot resume: there is no checkpoint {} (the run in {} stopped before "
                            "writing one); start it afresh with --force instead of --resume, which "
                            "removes only the files that run wrote",
                            cp.string(), options.out_dir));
        checkpoint = read_checkpoint(cp);
        if (checkpoint->fingerprint != fingerprint)
            throw InputError(
                fmt::format("cannot resume the run in {}: its checkpoint was written for another case (the "
                            "resolved case or its "
                            "particles differ from {}); resume with the case file and --set options the run "
                            "was started with, or "
                            "start afresh with --force",
                            options.out_dir, c.path));
        if (checkpoint->program_version != SINTERDEM_VERSION && !options.quiet)
            fmt::print(
                stderr,
                "sinterdem: WARNING: the checkpoint was written by sinterdem {}, this is {}; the results may "
                "differ in the last bits from an uninterrupted run\n",
                checkpoint->program_version, SINTERDEM_VERSION);
    }
    // The inputs of a new run must survive it: the folder guard refuses to replace or delete them.
    std::vector<RunInput> inputs;
    if (!c.path.empty()) inputs.push_back({"the case file", c.path});
    if (!c.particles.file.empty()) inputs.push_back({"the particle file", c.particles.file});
    const InterruptScope interrupts;
    if (c.particles.generate && checkpoint) {
        // The run being resumed generated its specimen: build the simulation from specimen.csv as
        // it did; the checkpoint then supplies the state (including the placed punch).
        Case g = c;
        g.particles.file = std::filesystem::absolute(std::filesystem::path(options.out_dir) / "specimen.csv")
                               .lexically_normal()
                               .string();
        g.particles.records = read_particle_file(g.particles.file);
        RunFolder folder = RunFolder::prepare(options.out_dir, false, true);
        Runner runner(g, options, std::move(folder), Clock::now(), fingerprint, &*checkpoint);
        return runner.run();
    }
    if (c.particles.generate) {
        // Claim the folder first, so that a refused folder fails before a long generation; the
        // runner then takes over this claim and its lock.
        const auto start = Clock::now();
        RunFolder folder = RunFolder::prepare(options.out_dir, options.force, options.resume, inputs);
        GeneratedSpecimen g = generate_specimen(c, !options.quiet);
        g.updated_case.particles.file =
            std::filesystem::absolute(std::filesystem::path(options.out_dir) / "specimen.csv")
                .lexically_normal()
                .string();
        Runner runner(g.updated_case, options, std::move(folder), start, fingerprint, nullptr);
        runner.attach_specimen(g);
        return runner.run();
    }
    RunFolder folder = RunFolder::prepare(options.out_dir, options.force, options.resume, inputs);
    Runner runner(c, options, std::move(folder), Clock::now(), fingerprint,
                  checkpoint ? &*checkpoint : nullptr);
    return runner.run();
}

}  // namespace sdem
