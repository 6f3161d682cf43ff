// Frictional contact law of the compaction, heating and cooling stages (paper Section 2.1).
//
// Normal, Kelvin–Voigt (paper Eq. 1, effective modulus Eq. 2):
//   F_n = F_e + F_d,   F_e = 4/3 E* sqrt(R*) u^{3/2},   F_d = c_n du/dt,
//   c_n = 2 zeta sqrt(m* k_n),  k_n = dF_e/du = 2 E* sqrt(R* u),
//   and F_n = max(F_n, 0): a frictional contact never pulls.
//   With c_n ∝ u^{1/4} the coefficient of restitution depends on zeta only (see restitution.hpp,
//   which maps the case key `restitution` to zeta).
// Tangential, Mindlin no-slip spring capped by Coulomb (the paper's regularised Coulomb model):
//   k_t = 8 G* sqrt(R* u),  c_t = 2 zeta sqrt(m* k_t),
//   F_t = k_t xi + c_t v_t,  |F_t| <= mu F_n;  when the cap is reached the force is mu F_n along
//   the trial force and the spring alone is set to carry it (xi = F_t / k_t). Codes that instead
//   store xi = (F_t - c_t v_t)/k_t (spring + dashpot on the cap) let the spring point against the
//   slip when c_t |v_t| > mu F_n, so a contact whose normal force grows drops out of sliding and
//   transmits less than Coulomb's mu F_n (18 % less impulse in an oblique impact).
//   xi is the tangential displacement of j relative to i accumulated while in contact; before
//   each increment it is projected onto the current tangent plane with its length kept, so the
//   history follows the contact as the pair rotates.
//
// Sign convention: n points from particle i to partner j; overlap u > 0 in contact;
// du/dt > 0 when approaching; F_n > 0 is repulsive; v_t is the tangential velocity of j relative to
// i at the contact point; the returned tangential force acts on i (the force on j is its negative).
// Stateless: all state is the tangential history passed in by reference.
#pragma once

#include <array>
#include <cmath>

#include "sinterdem/contact/frictional_law.hpp"
#include "sinterdem/contact/law.hpp"
#include "sinterdem/contact/pair_parameters.hpp"
#include "sinterdem/core/vec3.hpp"

namespace sdem {

struct NormalForce {
    double total = 0.0;      // F_n after clipping [N], > 0 repulsive
    double elastic = 0.0;    // F_e [N]
    double stiffness = 0.0;  // k_n = dF_e/du [N/m]
};

// Hertz elastic force and tangent stiffness at overlap u >= 0.
inline double hertz_force(double e_star, double r_star, double u) {
    return 4.0 / 3.0 * e_star * std::sqrt(r_star * u) * u;
}
inline double hertz_stiffness(double e_star, double r_star, double u) {
    return 2.0 * e_star * std::sqrt(r_star * u);
}

// sqrt(R* u), shared by the normal and tangential laws of one contact (computed once per contact).
inline double contact_root(double r_star, double u) {
    return std::sqrt(r_star * u);
}

// The laws below are frictional_law.hpp's arithmetic for one contact (lane type double), which
// the batched law and the vector sweep share: every path gives the same numbers to the bit. They
// call functions of internal linkage, so they have it too (an unnamed namespace).
namespace {

inline NormalForce kelvin_voigt_normal_root(const PairParameters& p, double sqrt_ru, double m_star, double u,
                                            double du_dt) {
    const frictional::Normal<double> n =
        frictional::normal_force(p.e_star, p.damping_ratio, sqrt_ru, m_star, u, du_dt);
    return {n.total, n.elastic, n.stiffness};
}

inline NormalForce kelvin_voigt_normal(const PairParameters& p, double r_star, double m_star, double u,
                                       double du_dt) {
    return kelvin_voigt_normal_root(p, contact_root(r_star, u), m_star, u, du_dt);
}

// Keeps the tangential history in the tangent plane of normal n, with its length unchanged.
inline void rotate_history_into_plane(Vec3& xi, const Vec3& n) {
    frictional::rotate_history(xi.x, xi.y, xi.z, n.x, n.y, n.z);
}

// Mindlin + Coulomb tangential force on i. Updates xi (already in the tangent plane).
inline Vec3 mindlin_coulomb_tangential_root(const PairParameters& p, double sqrt_ru, double m_star,
                                            double normal_force, const Vec3& v_t, double dt, Vec3& xi) {
    const frictional::Tangential<double> f =
        frictional::tangential_force(p.g_star, p.damping_ratio, p.friction, sqrt_ru, m_star, normal_force,
                                     v_t.x, v_t.y, v_t.z, dt, xi.x, xi.y, xi.z);
    return {f.x, f.y, f.z};
}

inline Vec3 mindlin_coulomb_tangential(const PairParameters& p, double r_star, double m_star, double u,
                                       double normal_force, const Vec3& v_t, double dt, Vec3& xi) {
    return mindlin_coulomb_tangential_root(p, contact_root(r_star, u), m_star, normal_force, v_t, dt, xi);
}

}  // namespace

// The frictional law's per-contact history: xi, "j relative to i". The engine evaluates the law
// batched (frictional_batch.hpp) and, in all-frictional layers on AVX-512, in the vector sweep
// (engine/frictional_sweep.hpp): frictional_law.hpp's arithmetic, as the functions above.
struct FrictionalLaw {
    static constexpr std::array<HistoryField, 1> history{{{"tangential", OnSwap::Negate}}};
};

}  // namespace sdem
