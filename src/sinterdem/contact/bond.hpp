// The cohesive-bond law of a pair contact after sintering (below the onset; paper Section 2.3 and
// docs/sintering.md "Cooling"): the springs of the neck's elastic model (sintering.hpp, "One
// elastic neck") on the elastic overlap about the frozen viscous overlap, tension allowed, with
// dashpots 2 ζ sqrt(m* k) on both:
//   normal:      F_n = F_s(u − u_v) + c_n du/dt,   c_n = 2 ζ sqrt(m* k_n),
//   tangential:  F_t^{n+1} = F_t^n + k_t v_t dt (no slip, bonded_tangential_force) + c_t v_t,
//                c_t = 2 ζ sqrt(m* k_t),
// k_n = 2 E* a, k_t = 8 G* a for the disc (Boussinesq; Mindlin; Johnson, Contact Mechanics,
// 1985, ch. 3 and 7), or Hertz–Mindlin on u − u_v. With a damage D (BondFailure, broken_bond.hpp)
// the tensile F_s and the shear spring's force are scaled by (1 − D); the history keeps the
// undamaged spring force.
//
// Sign convention (docs/sign-conventions.md): u > 0 in contact, du/dt = −v_n; F_n > 0 repulsive,
// < 0 tensile when u < u_v; v_t is the motion of j relative to i at the contact point; F_t acts on i.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "sinterdem/contact/geometry.hpp"
#include "sinterdem/contact/law.hpp"
#include "sinterdem/contact/pair_parameters.hpp"
#include "sinterdem/contact/sintering.hpp"

namespace sdem {

struct BondLaw {
    struct Params {
        const PairParameters& pair;  // E*, G*, ζ
        NeckElasticity elasticity;   // the elastic model of the neck it was
    };
    // The pair's history, in place (the neck's, frozen: u_v and a are only read).
    struct History {
        Vec3& shear_force;              // F_t spring part [N], in the tangent plane
        const double& viscous_overlap;  // u_v / (r_i + r_j)
        const double& neck_radius;      // a / (r_i + r_j)
        double damage = 0.0;            // D of BondFailure
    };
    static constexpr std::array<HistoryField, 4> history{{{"tangential", OnSwap::Negate},
                                                          {"viscous_overlap", OnSwap::Keep},
                                                          {"neck_radius", OnSwap::Keep},
                                                          {"equilibrium", OnSwap::Keep}}};

    static ContactForce evaluate(const Params& p, const PairKinematics& g, double dt, const History& h) {
        const double a = h.neck_radius * g.rsum;
        const double ue = g.overlap - h.viscous_overlap * g.rsum;
        const NeckSpring bn = neck_normal_spring(p.elasticity, p.pair.e_star, g.r_star, a, ue);
        const double c_n = 2.0 * p.pair.damping_ratio * std::sqrt(g.m_star * bn.stiffness);
        const double intact = 1.0 - h.damage;
        ContactForce f;
        f.normal_elastic = ue < 0.0 ? intact * bn.force : bn.force;
        f.normal_total = f.normal_elastic - c_n * g.vn;
        const double k_t = neck_tangential_stiffness(p.elasticity, p.pair.g_star, g.r_star, a, ue);
        const Vec3 vt{g.vtx, g.vty, g.vtz};
        f.tangential = intact * bonded_tangential_force(k_t, vt, dt, h.shear_force) +
                       (2.0 * p.pair.damping_ratio * std::sqrt(g.m_star * k_t)) * vt;
        return f;
    }
};

}  // namespace sdem
