// The snapshot of a stage end (docs/interface.md §4): snapshots/STAGE/particles.csv and .vtu (per
// particle: position, velocity, stress) and necks.csv and .vtu (per neck: radius and stresses).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/output/run_folder.hpp"

namespace sdem {

// The files of a snapshot, in snapshots/STAGE/.
inline constexpr const char* kSnapshotFiles[] = {"particles.csv", "particles.vtu", "necks.csv", "necks.vtu"};

// Records and writes the snapshot of SIM at the end of STAGE in FOLDER; returns its entry of
// summary.json's "snapshots" (time, density, macro stress, statistics of the particle and neck
// stresses).
nlohmann::json write_snapshot(RunFolder& folder, const Simulation& sim, const std::string& stage);

}  // namespace sdem
