// Cundall's local damping, used by both half kicks of a step (Simulation::advance and the force
// pass).
#pragma once

#include <cmath>

#include "sinterdem/core/vec3.hpp"

namespace sdem {

// Cundall's local damping: each component of the force loses alpha of its magnitude against the
// velocity, f_k - alpha |f_k| sgn(v_k). It removes the energy of oscillations (also of the slow
// rigid-body modes of a mass-scaled specimen between its walls) in proportion to the unbalanced
// force, so a specimen that creeps steadily (zero net force) feels none of it, unlike a viscous
// damper, which would drag on the creep of the scaled masses.
inline double damped(double f, double v, double alpha) {
    return v > 0.0 ? f - alpha * std::abs(f) : v < 0.0 ? f + alpha * std::abs(f) : f;
}
inline Vec3 damped(const Vec3& f, const Vec3& v, double alpha) {
    if (alpha == 0.0) return f;
    return {damped(f.x, v.x, alpha), damped(f.y, v.y, alpha), damped(f.z, v.z, alpha)};
}

}  // namespace sdem
