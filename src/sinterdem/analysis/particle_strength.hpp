// Transgranular failure risk of a particle (docs/cracks.md): a strength per particle from the
// weakest-link (Weibull) statistics of brittle solids, and the largest principal stress it is
// compared with.
//
// Strength (Weibull 1951, J. Appl. Mech. 18, 293–297): a particle of volume V survives a uniform
// tensile stress sigma with probability P_s = exp(-(V / V_0) (sigma / sigma_0)^m), sigma_0 the
// scale strength at the reference volume V_0 and m the Weibull modulus. A particle draws
// U in (0, 1) from the seed and its id alone and takes the sigma at which P_s = U:
//   sigma = sigma_0 ((V_0 / V) (-ln U))^(1/m),
// so its median is sigma_0 ((V_0 / V) ln 2)^(1/m) and the strengths of equal particles are
// Weibull-distributed with modulus m and scale sigma_0 (V_0 / V)^(1/m). Without m every particle
// has sigma_0; without V_0 it is V (no size effect).
//
// Stress: the largest eigenvalue of the symmetrised particle stress (paper Eq. 13–14,
// analysis/stress.hpp), tension-positive, by the trigonometric solution of the characteristic
// cubic (Smith 1961, Commun. ACM 4, 168).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/vec3.hpp"

namespace sdem {

// U in (0, 1) of particle ID under SEED: splitmix64 (Steele, Lea & Flood 2014) of the two, its
// 53 high bits centred in their interval.
inline double strength_draw(std::uint64_t seed, std::int64_t id) {
    std::uint64_t z = seed * 0x9e3779b97f4a7c15ull ^ (static_cast<std::uint64_t>(id) + 0x632be59bd9b4e019ull);
    for (int round = 0; round < 2; ++round) {
        z += 0x9e3779b97f4a7c15ull;
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        z ^= z >> 31;
    }
    return (static_cast<double>(z >> 11) + 0.5) * 0x1.0p-53;
}

// The strength [Pa] of a particle of volume V [m^3] with draw U (see top).
inline double weibull_strength(double sigma_0, std::optional<double> modulus, std::optional<double> v_0,
                               double v, double u) {
    if (!modulus) return sigma_0;
    const double ratio = v_0 ? *v_0 / v : 1.0;
    return sigma_0 * std::pow(ratio * -std::log(u), 1.0 / *modulus);
}

// The eigenvalues of the symmetric part of S, largest first.
struct PrincipalStresses {
    double largest = 0.0, middle = 0.0, smallest = 0.0;
};
inline PrincipalStresses principal_stresses(const Mat3& s) {
    const Mat3 a = s.symmetric();
    const double p1 = a.m[0][1] * a.m[0][1] + a.m[0][2] * a.m[0][2] + a.m[1][2] * a.m[1][2];
    const double q = a.trace() / 3.0;
    const double d0 = a.m[0][0] - q, d1 = a.m[1][1] - q, d2 = a.m[2][2] - q;
    const double p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1;
    if (!(p2 > 0.0)) return {q, q, q};  // a multiple of the identity
    const double p = std::sqrt(p2 / 6.0);
    // det((A - q I) / p) / 2, in [-1, 1] up to round-off.
    const double b00 = d0 / p, b11 = d1 / p, b22 = d2 / p;
    const double b01 = a.m[0][1] / p, b02 = a.m[0][2] / p, b12 = a.m[1][2] / p;
    const double det =
        b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
    const double phi = std::acos(std::clamp(0.5 * det, -1.0, 1.0)) / 3.0;
    const double largest = q + 2.0 * p * std::cos(phi);
    const double smallest = q + 2.0 * p * std::cos(phi + 2.0 * kPi / 3.0);
    return {largest, 3.0 * q - largest - smallest, smallest};
}

}  // namespace sdem
