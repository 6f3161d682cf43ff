// The run's record of failures (docs/cracks.md): cracks.csv, one row per broken bond
// (Simulation::take_bond_breaks, after every step) and per particle whose largest principal stress
// first exceeds its Weibull strength (analysis/particle_strength.hpp, at every history row), the
// count of broken bonds for history.csv, and the counts per stage for summary.json. Enabled when
// the case has an [interaction.bond] table or a material tensile_strength; otherwise it writes
// nothing and every output is as without it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "sinterdem/io/case.hpp"
#include "sinterdem/output/atomic_file.hpp"

namespace sdem {

class Simulation;

class CrackLog {
  public:
    explicit CrackLog(const Case& c);
    bool enabled() const { return enabled_; }

    // cracks.csv: a new log with its header, or the one of a resumed run cut back to BYTES.
    void open(const std::filesystem::path& path);
    void reopen_for_resume(const std::filesystem::path& path, std::uintmax_t bytes);
    void flush() { log_.flush(); }
    void close() { log_.close(); }

    // After a step: writes and counts the bonds that broke in it.
    void record_bonds(Simulation& sim);
    // At a history row (the pair forces kept): flags the particles whose largest principal stress
    // exceeds their strength for the first time.
    void check_particles(const Simulation& sim);

    std::uint64_t broken_bonds() const { return broken_bonds_; }
    // summary.json's "cracks": per stage, the neck failures per interaction with a bond table
    // ("A-B" in its order) and the particle failures per material with a strength, 0 included.
    nlohmann::json summary() const;
    // What a checkpoint keeps (counts, flagged particles, the log's length) and its restore.
    nlohmann::json state() const;
    void restore(const nlohmann::json& j);

  private:
    void row(const Simulation& sim, std::string_view kind, std::int64_t i, std::int64_t j, const Vec3& x,
             double normal, double shear, double neck_radius, int material_i, int material_j);
    std::string interface_name(int material_i, int material_j) const;

    const Case& case_;
    bool enabled_ = false;
    AppendLog log_;
    std::uint64_t broken_bonds_ = 0;
    std::vector<std::int64_t> flagged_;  // ids of the particles flagged, sorted
    nlohmann::json counts_;              // {STAGE: {"neck": {...}, "particle": {...}}}
};

}  // namespace sdem
