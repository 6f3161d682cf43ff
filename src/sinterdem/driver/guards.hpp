// Run-time guards on the state (docs/reliability.md, "Run-time guards"): states no physical
// process reaches, checked by the runner at every history row, every stage end and before every
// checkpoint, and every pressure-controlled wall against its target at each stage end.
//
// Overlap u = r_i + r_j - |x_j - x_i| of a pair, r - h of a particle and a wall (h: the distance
// of its centre from the wall), as a fraction of the smaller radius (of the particle's radius
// against a wall):
//   pairs  u / r_min <= kMaxPairOverlap = 0.75: a sintering neck stops flowing at
//          a_max = r_min sin(Psi/2) (paper Eq. 8) with a^2 = 4 R* u (contact/sintering.hpp), i.e. at
//          u / r_min = sin^2(Psi/2) (1 + r_min / r_max) / 4 <= 1/2 (0.46 for equal NiAl spheres);
//          what a bond or a frictional contact adds on top is elastic, and an elastic overlap of
//          0.1 R* already means a Hertz contact pressure of 0.2 E*. 0.75 lies halfway between the
//          largest overlap a neck reaches and u = r_min, where the smaller centre reaches the
//          other sphere's surface.
//   walls  u / r <= kMaxWallOverlap = 0.5, the input check's limit at t = 0 (kMaxInitialOverlap):
//          walls do not sinter, so a wall contact is elastic only.
// Relative density rho = sum V_i / V (the history's column) counts the lenses of overlapping
// pairs twice and the caps of particles beyond a wall; by Bonferroni's inequality the union of
// the spheres is at least sum V_i - sum V_lens, so a specimen inside its RVE has
//   rho <= 1 + (sum V_lens + sum V_cap) / V + kDensityTolerance,
// V_lens = pi u^2 (d^2 + 2 d (r_i + r_j) - 3 (r_i - r_j)^2) / (12 d) (d the centre distance),
// V_cap = pi u^2 (3 r - u) / 3 of the part beyond the wall's plane (for a die wall, the tangent
// plane: the part beyond the curved wall is slightly larger, which the tolerance covers).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sdem {

class Simulation;

inline constexpr double kMaxPairOverlap = 0.75;
inline constexpr double kMaxWallOverlap = 0.5;
inline constexpr double kDensityTolerance = 0.01;
// A pressure-controlled wall at a stage end: off its target when |p - p_target| exceeds
// kWallTargetTolerance x the scale (the largest target of the wall in the stage, else in the
// case), far off (a run-time failure) above kWallTargetFailure x the scale.
inline constexpr double kWallTargetTolerance = 0.05;
inline constexpr double kWallTargetFailure = 0.5;

struct PlausibilityState {
    double relative_density = 0.0;
    double overlap_margin = 0.0;            // (sum V_lens + sum V_cap) / V
    double max_pair_overlap = 0.0;          // u / r_min of the most overlapping pair
    std::int64_t pair_i = -1, pair_j = -1;  // its ids (lower first)
    double max_wall_overlap = 0.0;          // u / r of the most overlapping particle-wall contact
    std::int64_t wall_particle = -1;
    std::string wall;
};

// Measures the current state (serial, read-only; the same for any thread count).
PlausibilityState measure_plausibility(const Simulation& sim);
// Empty when plausible, else the message of the run-time failure, naming the quantity, the
// particles or the wall and the time.
std::string implausibility(const Simulation& sim, const PlausibilityState& s);

struct WallTarget {
    std::string wall;
    double pressure = 0.0, target = 0.0, scale = 0.0;
    bool off = false, far = false;
};
// Every pressure-controlled wall of the current stage against its target now.
std::vector<WallTarget> wall_targets(const Simulation& sim);

}  // namespace sdem
