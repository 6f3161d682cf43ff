// The run of a case (driver/run.hpp): the stages, their outputs, the run-time checks and the
// checkpoints, in one object whose steps lie in the files named after them (runner.cpp: the stage
// loop, the time step, progress and signals; runner_outputs.cpp: case.toml, history.csv,
// track.csv and summary.json; runner_checks.cpp: the quasi-static, plausibility and wall-target
// checks; runner_resume.cpp: checkpoints and resuming).
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/driver/checkpoint.hpp"
#include "sinterdem/driver/cracks.hpp"
#include "sinterdem/driver/run.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/io/case.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/output/run_folder.hpp"

namespace sdem {

struct GeneratedSpecimen;

using Clock = std::chrono::steady_clock;

// [output] elastic_probe: the stage it runs after, or an input error naming why it cannot run.
std::optional<std::size_t> checked_probe_stage(const Case& cs);

class Runner {
  public:
    // RESUME: the verified checkpoint of this folder to continue from (nullptr: a new run).
    // FOLDER: the output folder, claimed for this run (RunFolder::prepare).
    Runner(const Case& c, const RunOptions& o, RunFolder folder, Clock::time_point start,
           std::uint64_t fingerprint, const Checkpoint* resume);

    // A generated specimen: specimen.csv/.vtu go into the run folder, its quality into
    // summary.json as "specimen".
    void attach_specimen(const GeneratedSpecimen& g);

    // Returns the exit code: 0, or 130 / 143 after a signal.
    int run();

  private:
    double wall_seconds() const {
        return wall_offset_ + std::chrono::duration<double>(Clock::now() - start_).count();
    }

    int run_stages();

    // Steps stage K to T_END. Returns 0 when it ended, or the signal that stopped it after the
    // checkpoint was written.
    int run_stage(std::size_t k, double t_end);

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
    void refresh_time_step();
    // A given step is refused only when the contact network is surely unstable at it
    // (Simulation::network_stability, docs/design.md "Time step"). The network is examined before
    // the first step and whenever the step exceeds the damped Gershgorin bound B; a step above B
    // that the network keeps gets one warning.
    // Whether the step in use is beyond the stability limit of the contacts as they are now (the
    // limit refresh_time_step refuses).
    bool step_beyond_limit() const;

    // After a signal: the checkpoint is written (run_stage), now the outputs so far.
    int interrupted(int signal);

    // Writes DIR/checkpoint/checkpoint.bin atomically, with the logs flushed first so that their
    // recorded lengths are on the disk. STAGE is the current stage, FINISHED whether its
    // end-of-stage outputs are written.
    void save_checkpoint(std::size_t stage, bool finished);

    void restore(const Checkpoint& cp);

    // Cuts the logs back to their length at the checkpoint: rows written after it are written again.
    void reopen_logs();

    void progress();

    // The resolved case reruns to the same results: what the run chooses itself and keeps adapting
    // (time_step and mass_scaling "auto") stays "auto", its starting values go into comments; the
    // neighbour skin, fixed for the run, is written as the number the run uses. DT: the first
    // time step.
    std::string resolved_case_text(double dt) const;

    void write_resolved_case();

    static std::string stage_checkpoint_path(std::size_t stage) {
        return fmt::format("checkpoint/stage-{}.bin", stage);
    }
    bool snapshot_complete(const std::string& stage) const;

    // On resume: the snapshot of a finished stage deleted since is written again from the
    // checkpoint of that stage end (the same state, so the same bytes). C: the case the
    // simulation was built from.
    void restore_snapshots(const Case& c);

    // A snapshot of a finished stage that could not be written again is named rather than
    // silently left out.
    void require_snapshots() const;
    std::size_t stage_index(const std::string& stage) const;

    void open_logs();

    void write_history_row();

    // The first multiple k h of history_every beyond T (by more than the tolerance of
    // history_due), computed from T rather than accumulated: a sum h + h + ... stops moving once h
    // is below the spacing of the doubles near T, this never loops. An h too small to move past T
    // at all gives a row at every step (the input bounds duration / h, OutputConfig).
    double next_history_time(double t) const;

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
    void check_quasi_static(const std::string& stage);

    // The plausibility guard (driver/guards.hpp) on the current state: an implausible state
    // is a run-time failure; with RECORD (history rows) the largest overlaps and density so far go
    // to summary.json.
    void check_plausibility(bool record = true);

    // Every pressure-controlled wall against its target at the end of STAGE: off by more than
    // kWallTargetTolerance of its scale, the stage fails its quasi-static check (stderr and
    // summary.json); off by more than kWallTargetFailure, the run fails.
    void check_wall_targets(const std::string& stage);

    void write_track_rows();

    // The effective elastic constants of the specimen at the end of STAGE (analysis/elastic_probe.hpp),
    // measured on a copy of the simulation: the run goes on from its own state.
    nlohmann::json elastic_probe_json(const std::string& stage);

    void write_summary();

    Clock::time_point start_;
    RunOptions options_;
    RunFolder folder_;
    Simulation sim_;
    CrackLog cracks_{sim_.config()};  // cracks.csv, broken_bonds, summary.json "cracks"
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
    nlohmann::json cracks_state_;  // the checkpoint's record of the cracks (resume)
    std::vector<std::int64_t> track_ids_;
    nlohmann::json snapshots_ = nlohmann::json::object();
    nlohmann::json specimen_;
    std::optional<std::size_t> probe_stage_;  // [output] elastic_probe: after this stage
    nlohmann::json effective_elastic_;
    double explicit_dt_ = 0.0, dt_ = 0.0, min_dt_ = 0.0, max_dt_ = 0.0;
    bool warned_above_bound_ = false;  // the warning for a given step above the bound is given
    double total_duration_ = 0.0, history_every_ = 0.0, next_history_ = 0.0, last_progress_ = 0.0;
    bool is_tty_ = false;
    double max_ratio_ = 0.0, max_unbalanced_ = 0.0, stage_max_ratio_ = 0.0, stage_max_unbalanced_ = 0.0;
    double last_ratio_ = 0.0, last_unbalanced_ = 0.0, max_elastic_ = 0.0, max_contact_force_ = 0.0;
    std::vector<std::string> quasi_static_violations_;
    std::vector<std::string> warnings_;
    nlohmann::json walls_off_target_ = nlohmann::json::array();
    nlohmann::json plausibility_;
};

}  // namespace sdem
