// The sintering-neck law of a pair contact (paper Sections 2.2–2.3, Eqs. 3–8; the equations, the
// time integration and the elastic models of the neck are in sintering.hpp):
//   normal:  F_n = F_M − F_sint + c_n (du/dt − du_v/dt),   c_n = 2 ζ sqrt(m* k_n),
//            F_M the Maxwell element (spring k_n of the neck's elastic model in series with the
//            dashpot η = π a^4 / (8 D_eff), Eq. 4; backward Euler, advance_neck), F_sint Eq. 7;
//            the numerical dashpot c_n acts on the spring branch only (docs/sintering.md);
//   tangential: the Bouvard–McMeeking dashpot c_t = η_t π a^2 (2R*)^2 / (8 D_eff) in series with
//            the neck's shear spring k_t (neck_tangential_force); the history is F_t itself.
// u_v and a are stored relative to r_i + r_j, so thermal expansion scales them with the particles.
//
// Sign convention (docs/sign-conventions.md): u > 0 in contact, du/dt = −v_n > 0 approaching;
// F_n > 0 repulsive, F_sint > 0 attractive (it enters F_n with a minus sign); u_v > 0 is viscous
// approach; v_t is the motion of j relative to i at the contact point; F_t acts on i.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "sinterdem/contact/geometry.hpp"
#include "sinterdem/contact/law.hpp"
#include "sinterdem/contact/pair_parameters.hpp"
#include "sinterdem/contact/sintering.hpp"

namespace sdem {

struct NeckLaw {
    struct Params {
        const PairParameters& pair;         // E*, G*, ζ
        const SinteringParameters& config;  // elastic model, r̄ of Eq. 7, η_t
        const NeckConstants& constants;     // constants of the pair of materials at the temperature
    };
    // The pair's history, in place.
    struct History {
        Vec3& shear_force;          // F_t [N], in the tangent plane (the caller rotates it)
        double& viscous_overlap;    // u_v / (r_i + r_j)
        double& neck_radius;        // a / (r_i + r_j), never decreasing
        std::uint8_t& equilibrium;  // a has reached a_max: flow stopped for good
    };
    static constexpr std::array<HistoryField, 4> history{{{"tangential", OnSwap::Negate},
                                                          {"viscous_overlap", OnSwap::Keep},
                                                          {"neck_radius", OnSwap::Keep},
                                                          {"equilibrium", OnSwap::Keep}}};

    static ContactForce evaluate(const Params& p, const PairKinematics& g, double dt, const History& h) {
        const double u = g.overlap, rsum = g.rsum, r_star = g.r_star;
        const NeckPair np{p.pair.e_star,
                          r_star,
                          driving_force_radius_of(p.config, r_star, g.r_min),
                          g.r_min,
                          p.constants.d_eff,
                          p.config.neck_elasticity};
        const NeckState old{h.viscous_overlap * rsum, h.neck_radius * rsum, h.equilibrium != 0};
        const NeckStep step = advance_neck(p.constants, np, u, dt, old);
        // A neck that did not flow or grow keeps its stored u_v and a to the bit (the round trip
        // through r_i + r_j would move them by an ulp).
        if (step.state.viscous_overlap != old.viscous_overlap)
            h.viscous_overlap = step.state.viscous_overlap * g.inv_rsum;
        if (step.state.neck_radius != old.neck_radius) h.neck_radius = step.state.neck_radius * g.inv_rsum;
        h.equilibrium = step.state.equilibrium;
        const double c_n = 2.0 * p.pair.damping_ratio * std::sqrt(g.m_star * step.stiffness);
        ContactForce f;
        f.normal_elastic = step.force.maxwell;
        f.normal_sintering = step.force.sintering;
        f.normal_total = step.force.total + c_n * (-g.vn - step.viscous_rate);
        const double a = step.state.neck_radius;
        const double ue = u - step.state.viscous_overlap;
        f.tangential = neck_tangential_force(
            neck_tangential_stiffness(p.config.neck_elasticity, p.pair.g_star, r_star, a, ue),
            viscous_tangential_coefficient(p.constants, p.config.tangential_viscosity_ratio, a, r_star),
            {g.vtx, g.vty, g.vtz}, dt, h.shear_force);
        return f;
    }
};

}  // namespace sdem
