// Compaction of the inserted grains to the final container: the radii grow back to their final
// size in a frictionless, strongly damped DEM run without gravity, then the packing relaxes until
// the unbalanced forces and the motion are negligible (docs/specimen-generation.md).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sinterdem/generate/container.hpp"
#include "sinterdem/generate/insertion.hpp"
#include "sinterdem/io/case.hpp"

namespace sdem::generation {

struct Compaction {
    // By id (the grains' order): the phase's material, the final radius and the packed position,
    // wrapped into a periodic box.
    std::vector<ParticleRecord> particles;
    std::uint64_t grow_steps = 0, relax_steps = 0, quenches = 0;
    bool balanced = false;  // the relaxation ended on its criteria, not on the step limit
    // A packing that relaxed to no overlap is below its jamming density; one that balanced
    // with overlaps left jammed on the way to the target and starts prestressed.
    bool jammed = false;
    double max_overlap = 0.0;  // relative to the smaller radius, at the end
    double unbalance = 0.0;    // mean |F_i| / mean |f_contact| at the end
};

// Compacts GRAINS, inserted into K at radii scaled by G0, with the interactions of case C between
// the materials PHASE_MATERIAL (by phase). VERBOSE: progress on stderr, with SECONDS since the
// generation started.
Compaction compact(const Case& c, const Container& k, const std::vector<Grain>& grains, double g0,
                   const std::vector<std::string>& phase_material, bool verbose,
                   const std::function<double()>& seconds);

}  // namespace sdem::generation
