#include "sinterdem/driver/runner.hpp"

#include <filesystem>

#include "sinterdem/core/error.hpp"
#include "sinterdem/driver/snapshot.hpp"

namespace sdem {

void Runner::save_checkpoint(std::size_t stage, bool finished) {
    last_checkpoint_ = Clock::now();
    // A state whose step already exceeds the stability limit is on its way to blowing up:
    // keep the previous checkpoint.
    if (step_beyond_limit()) return;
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
    if (cracks_.enabled()) {
        cracks_.flush();
        outputs["cracks"] = cracks_.state();
    }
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

void Runner::restore(const Checkpoint& cp) {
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
    cracks_state_ = outputs.value("cracks", nlohmann::json::object());
    cracks_.restore(cracks_state_);
    resume_ = r;
    resumed_ = true;
    have_checkpoint_ = true;
    checkpoint_time_ = cp.time;
    checkpoint_steps_ = cp.steps;
}

void Runner::reopen_logs() {
    if (cracks_.enabled()) {
        folder_.record("cracks.csv");
        cracks_.reopen_for_resume(folder_.path("cracks.csv"),
                                  cracks_state_.value("bytes", std::uintmax_t{0}));
    }
    folder_.record("history.csv");
    history_.reopen_for_resume(folder_.path("history.csv"), resume_.history_bytes);
    if (!track_ids_.empty()) {
        folder_.record("track.csv");
        track_.reopen_for_resume(folder_.path("track.csv"), resume_.track_bytes);
    }
}

bool Runner::snapshot_complete(const std::string& stage) const {
    for (const char* name : kSnapshotFiles)
        if (!std::filesystem::exists(folder_.path("snapshots/" + stage + "/" + name))) return false;
    return true;
}

void Runner::restore_snapshots(const Case& c) {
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
        snapshots_[name] = write_snapshot(folder_, stage_end, name);
    }
}

void Runner::require_snapshots() const {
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

std::size_t Runner::stage_index(const std::string& stage) const {
    const auto& stages = sim_.config().stages;
    for (std::size_t k = 0; k < stages.size(); ++k)
        if (stages[k].name == stage) return k;
    return stages.size();
}

}  // namespace sdem
