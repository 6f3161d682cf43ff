// Contact laws of the sintering stage and of the bonds it leaves (paper Sections 2.2–2.3, Eqs. 3–12;
// Nosewicz et al., Materials 13 (2020) 4015). Stateless functions: the per-contact memory is
// NeckState, passed in and returned by value.
//
// Material transport (paper Eqs. 4–6):
//   D_gb  = D0gb exp(−ΔH_gb / (R T))                      (Eq. 6)
//   D_eff = D_gb δ Ω / (k_B T)          [m^5/(N s)]        (Eq. 5)
//   η     = π a^4 / (8 D_eff)           [N s/m]            (Eq. 4)
// Sintering driving force (Parhami–McMeeking, Eq. 7) and end of sintering (Eq. 8):
//   F_sint = π γ_s [4 r̄ (1 − cos Ψ/2) + a sin Ψ/2],   a_max = r_min sin Ψ/2,
//   with Ψ read in degrees; F_sint = 0 when the pair has driving_force = false (NiAl–Al2O3).
//   r̄ is the sphere radius R of the two-sphere model Eq. 7 comes from (Parhami & McMeeking,
//   Mech. Mater. 27 (1998) 111; Bouvard & McMeeking, J. Am. Ceram. Soc. 79 (1996) 666): two equal
//   spheres of radius R, where 4R(1 − cos Ψ/2) = a^2/ρ is the Laplace term of the neck surface of
//   curvature radius ρ = a^2 / (4R(1 − cos Ψ/2)). The neck fills the gap between the spheres,
//   whose width at distance x from the axis is x^2/R for equal spheres and x^2/(2R*) for radii
//   r_i, r_j (1/(2R*) = (1/r_i + 1/r_j)/2); the neck law a^2 = 4R*u is the same substitution of
//   2R* for R in Coble's a^2 = 2Ru. So r̄ = 2R* = 2 r_i r_j/(r_i + r_j), the harmonic mean of the
//   radii (default; r for equal spheres; MUSEN's 2R*), or R* ("effective") or r_min ("min",
//   the authors' Kratos code; also r for equal spheres): driving_force_radius_of().
// Neck radius (the paper leaves it out; Coble / Bouvard–McMeeking, as in MUSEN and, to within
// 2 %, Kratos DEM_sintering_continuum; docs/sintering-model.md A.2 item 1, A.3, B.1):
//   a(u) = sqrt(4 R* u) on the total overlap u (0 for u <= 0); irreversible while sintering:
//   a^{n+1} = min(max(a^n, a(u^{n+1}), a_floor), a_max), a_floor = 1e-3 r_min keeps η > 0.
// Normal force, Maxwell element (a spring in series with the dashpot η, Eq. 3 and Fig. 2) in
// parallel with the driving force; the paper's spring is Hertz (below), the default the disc of
// "One elastic neck" (further down), which is integrated the same way with k = 2 E* a:
//   u = u_e + u_v,   F_M = F_H(u_e) = η du_v/dt,   F_n = F_M − F_sint,
//   F_H(x) = 4/3 E* sqrt(R*) sgn(x) |x|^{3/2}   (signed Hertz: a bond also carries tension).
//   Time integration, default: implicit backward Euler on u_v (docs/sintering-model.md B.2): for given
//   u^{n+1} solve  g(u_v) = F_H(u^{n+1} − u_v) − η (u_v − u_v^n)/dt = 0.  g is strictly decreasing and the
//   root lies between u_v^n and u^{n+1}; it is unconditionally stable, does not ring when dt ≫ η/k, and keeps
//   F_M on the Hertz curve of u − u_v (to round-off; exactly for a frozen dashpot and at the switch to
//   equilibrium below). In dimensionless form, with D = |u^{n+1} − u_v^n| and the elastic part x = D / s^2:
//     s^3 − s = β,   β = 4/3 E* sqrt(R* D) dt / η  (spring over dashpot),   s >= 1,
//   and the viscous increment is D − x = β D / s^3 (maxwell_root_reciprocal solves it for 1/s:
//   a polynomial without iterating for the nearly frozen dashpots, β <= 1/8, Newton above).
//   For comparison, the Kratos trapezoidal (Crank–Nicolson) update of dF/dt = k (du/dt − F/η)
//   (docs/sintering-model.md A.2 item 3): incremental in F, its amplification factor (1 − r/2)/(1 + r/2),
//   r = k dt/η, tends to −1 for dt ≫ η/k, so it rings on small necks (design E.7).
//   Once a >= a_max the neck is in equilibrium: viscous flow stops (u_v frozen), F_sint = 0 and
//   the contact carries its spring's force of u − u_v — the cohesive bond of cooling (docs/sintering-model.md
//   B.7, Kratos A.2 items 2 and 6). F_M is continuous across the switch; the total jumps by +F_sint(a_max).
//   Equilibrium is a per-contact state (NeckState::equilibrium): once reached it is kept through
//   any later heating or cooling, also after the neck has been a bond below the onset.
// Tangential force while sintering, viscous (Bouvard–McMeeking, as in MUSEN; docs/sintering-model.md A.3,
// B.2):
//   F_t = η_t π a^2 (2R*)^2 / (8 D_eff) v_t,  η_t dimensionless (default 0.01), in series with
//   the neck's shear spring k_t below.
// Tangential force of a bond after sintering (docs/sintering-model.md B.2, B.7): incremental linear spring
// k_t,
//   no slip: F_t^{n+1} = F_t^n + k_t v_t dt.
//
// One elastic neck (NeckElasticity, case key neck_elasticity; docs/sintering.md): the normal spring
// of the Maxwell element, the bond's normal spring and the shear spring of both are one elastic
// model of the neck, x = u − u_v its elastic overlap:
//   Disc (default): the neck is a bonded disc of radius a joining two elastic half-spaces. A rigid
//     flat circular punch of radius a on a half-space (E, ν, G) needs P = 2 a E/(1 − ν^2) δ_n
//     (Boussinesq; Johnson, Contact Mechanics, 1985, ch. 3, rigid flat punch) and, without slip,
//     Q = 8 G a/(2 − ν) δ_t (Mindlin 1949; Johnson ch. 3, tangential loading of a circular region,
//     and ch. 7). The two bodies in series add their compliances, which gives the E* of paper Eq. 2
//     and the G* of pair_parameters.hpp:
//       k_n = 2 E* a,   k_t = 8 G* a,   F_M = k_n x,   energy E* a x^2 = F_M x / 2.
//     The Maxwell element keeps this secant form F_M = k_n(a) x while a grows, as Hertz does.
//     At activation (a virgin neck, a stored 0) the dashpot starts at u_v = u − F_H(u)/k_n(a),
//     so that F_M equals the Hertz force of the frictional contact it replaces: with
//     a = sqrt(4 R* u), u_v = 2u/3.
//   Hertz: the paper's spring, Hertz on the elastic overlap, with Mindlin's no-slip shear spring of
//     the same Hertz contact (contact radius sqrt(R* |x|)):
//       k_n = 2 E* sqrt(R* |x|),   k_t = 8 G* sqrt(R* |x|),   F_M = F_H(x),   energy 2/5 F_M x.
//   Either way k_t/k_n = 4 G*/E* (2(1 − ν)/(2 − ν) for like materials), and the neck → bond
//   switch keeps the spring, so F_M is continuous there.
//
// Activation above the onset (not in the paper, whose onset is a numerical device; docs/sintering.md
// "Activation"): with x = (T − T_on)/ΔT, ΔT = activation_range, the neck works with
//   D_act = s(x) D_eff   and   s(x) F_sint,   s = 0 (x <= 0), 3x^2 − 2x^3 (0 < x < 1), 1 (x >= 1),
// so at the onset η = ∞ (the Maxwell element is the Hertz spring of the contact it replaces, and
// the neck shear the elastic spring loaded with the frictional force) and both rise with a zero
// slope; above T_on + ΔT Eqs. 4–7 hold as printed. In cooling the same s takes them back to a
// frozen neck at the onset, where it becomes the bond. ΔT = 0: the step switch at the onset.
//
// Per pair of materials the constants of these laws (the trigonometric factors of Eqs. 7–8 and
// π/(8 D_eff) of Eq. 4) are evaluated once (NeckConstants, make_neck_constants); the per-contact laws take
// them.
//
// Sign convention (docs/sign-conventions.md): overlap u > 0 in contact, du/dt > 0 approaching;
// normal forces > 0 repulsive, except F_sint which is reported > 0 attractive (it enters the
// total with a minus sign); u_v > 0 is viscous approach. v_t is the tangential velocity of j
// relative to i at the contact point; returned tangential forces act on i (on j: the negative).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "sinterdem/contact/sintering_parameters.hpp"
#include "sinterdem/core/vec3.hpp"

namespace sdem {

// Default ratio η_t of the viscous tangential law (MUSEN's default; docs/sintering-model.md B.2): the case
// key tangential_viscosity_ratio of [interaction.sintering].
inline constexpr double kDefaultTangentialViscosityRatio = SinteringParameters{}.tangential_viscosity_ratio;
// Smallest neck radius used in η, as a fraction of r_min (docs/sintering-model.md B.1): keeps η > 0 at u ~ 0.
inline constexpr double kNeckFloorFraction = 1e-3;

// --- Material transport and geometry (paper Eqs. 4–8, docs/sintering-model.md B.1)
// ---------------------------

// D_eff = D0gb exp(−ΔH/(R T)) δ Ω / (k_B T) [m^5/(N s)] (Eqs. 5–6). 0 for T <= 0, and it
// underflows to 0 at low T, which makes η infinite: the neck is frozen.
double effective_diffusion(const SinteringParameters& cfg, double temperature);

// s(T) of the activation (see top): 0 up to the onset, 1 from onset + activation_range.
double activation_fraction(const SinteringParameters& cfg, double temperature);

// Constants of the neck laws of one pair of materials at one temperature, shared by all its
// contacts: make_neck_constants(cfg, d_eff, s). Only π/(8 D_eff) and s depend on the temperature.
struct NeckConstants {
    double sin_half = 0.0;            // sin(Ψ/2): a_max = r_min sin(Ψ/2) (Eq. 8), a-term of Eq. 7
    double one_minus_cos_half = 0.0;  // 1 − cos(Ψ/2): r̄-term of Eq. 7
    double pi_gamma = 0.0;            // s π γ_s [J/m^2] of Eq. 7; 0 when driving_force is false
    double activation = 1.0;          // s, the activation fraction of the neck
    double d_eff = 0.0;               // D_eff [m^5/(N s)] (Eqs. 5–6), times s once activated
    double viscosity_factor =
        std::numeric_limits<double>::infinity();  // π/(8 D_eff) [N s/m^5]; +inf if D_eff == 0
};

// Ψ/2 [rad], Ψ read in degrees.
double half_dihedral_angle(const SinteringParameters& cfg);
// D_EFF is the diffusion the neck works with (s D_eff(T) in the engine); ACTIVATION scales F_sint.
NeckConstants make_neck_constants(const SinteringParameters& cfg, double d_eff, double activation = 1.0);

// η = π a^4 / (8 D_eff) [N s/m] (Eq. 4); +inf when D_eff == 0.
inline double neck_viscosity(const NeckConstants& law, double a) {
    const double a2 = a * a;
    return law.viscosity_factor * a2 * a2;
}
double neck_viscosity(double a, double d_eff);

// F_sint = π γ_s [4 r̄ (1 − cos Ψ/2) + a sin Ψ/2] [N], > 0 attractive (Eq. 7);
// 0 when cfg.driving_force is false.
inline double sintering_force(const NeckConstants& law, double r_bar, double a) {
    return law.pi_gamma * (4.0 * r_bar * law.one_minus_cos_half + a * law.sin_half);
}
double sintering_force(const SinteringParameters& cfg, double r_bar, double a);

// a_max = r_min sin(Ψ/2) [m] (Eq. 8).
inline double max_neck_radius(const NeckConstants& law, double r_min) {
    return r_min * law.sin_half;
}
double max_neck_radius(const SinteringParameters& cfg, double r_min);

// a = sqrt(4 R* u) [m] (Coble / Bouvard–McMeeking, docs/sintering-model.md B.1); 0 for u <= 0.
inline double neck_radius_from_overlap(double r_star, double u) {
    return u > 0.0 ? std::sqrt(4.0 * r_star * u) : 0.0;
}

// --- Signed Hertz spring ---------------------------------------------------------------------

// F_H(x) = 4/3 E* sqrt(R*) sgn(x) |x|^{3/2} = 4/3 E* sqrt(R* |x|) x [N]; x = u − u_v is the
// elastic overlap.
inline double signed_hertz(double e_star, double r_star, double x) {
    return 4.0 / 3.0 * e_star * std::sqrt(r_star * std::abs(x)) * x;
}
// dF_H/dx = 2 E* sqrt(R* |x|) [N/m].
inline double signed_hertz_stiffness(double e_star, double r_star, double x) {
    return 2.0 * e_star * std::sqrt(r_star * std::abs(x));
}

// --- Elastic model of the neck (see top) -------------------------------------------------------

struct NeckSpring {
    double force = 0.0;      // F [N], > 0 repulsive (x > 0), < 0 tensile
    double stiffness = 0.0;  // k_n = dF/dx [N/m]
};

// Normal spring of the neck of radius a at elastic overlap x = u − u_v.
inline NeckSpring neck_normal_spring(NeckElasticity model, double e_star, double r_star, double a, double x) {
    if (model == NeckElasticity::Disc) {
        const double k = 2.0 * e_star * a;
        return {k * x, k};
    }
    const double root = std::sqrt(r_star * std::abs(x));
    return {4.0 / 3.0 * e_star * root * x, 2.0 * e_star * root};
}
// Shear spring k_t of the same neck [N/m]: 8 G* a (disc) or 8 G* sqrt(R* |x|) (Hertz–Mindlin).
inline double neck_tangential_stiffness(NeckElasticity model, double g_star, double r_star, double a,
                                        double x) {
    return 8.0 * g_star * (model == NeckElasticity::Disc ? a : std::sqrt(r_star * std::abs(x)));
}
// Elastic energy of the normal spring, the integral of F dx from 0 [J]: E* a x^2 (disc),
// 8/15 E* sqrt(R*) |x|^{5/2} = 2/5 F x (Hertz).
inline double neck_normal_energy(NeckElasticity model, double e_star, double r_star, double a, double x) {
    const NeckSpring s = neck_normal_spring(model, e_star, r_star, a, x);
    return (model == NeckElasticity::Disc ? 0.5 : 0.4) * s.force * x;
}
// Elastic energy of a no-slip shear spring of stiffness k_t carrying F_t, |F_t|^2/(2 k_t) [J]
// (0 when k_t = 0, where F_t cannot grow).
inline double shear_spring_energy(double k_t, const Vec3& f_t) {
    return k_t > 0.0 ? 0.5 * norm2(f_t) / k_t : 0.0;
}

// --- Maxwell element (Hertz spring in series with the dashpot η) -----------------------------

struct MaxwellStep {
    double force = 0.0;            // F_M = F_H(u^{n+1} − u_v^{n+1}) [N], > 0 repulsive
    double viscous_overlap = 0.0;  // u_v^{n+1} [m]
    double viscous_rate = 0.0;     // du_v/dt over the step [m/s]
    double stiffness = 0.0;        // spring tangent 2 E* sqrt(R* |u − u_v|) [N/m]: damping, critical step
    double algorithmic_stiffness = 0.0;  // dF_M^{n+1}/du^{n+1} of the update [N/m]
};

// β^{-1/3} within 1.2e-5 for finite β > 0 (a start, not a result): a third of the exponent
// taken off in the bits (within 3.5 %), then two Newton steps on r^-3 = β without division,
// r <- r (4 − β r^3) / 3.
inline double inverse_cube_root_estimate(double beta) {
    double r = std::bit_cast<double>(0x553ef0ff289dd794ull - std::bit_cast<std::uint64_t>(beta) / 3);
    r = r * (4.0 - beta * (r * r * r)) * (1.0 / 3.0);
    return r * (4.0 - beta * (r * r * r)) * (1.0 / 3.0);
}

// y = 1/s for the root s >= 1 of s^3 − s = β, β >= 0 (the backward-Euler Maxwell step in
// dimensionless form, see top), i.e. the root in (0, 1] of g(y) = β y^3 + y^2 − 1, to round-off.
//  - β <= 1/8 (nearly frozen dashpots), without iterating or dividing: the near-minimax
//    polynomial of degree 12 on [0, 1/8] (Chebyshev fit; error 1.9e-17, below 0.2 ulp) by
//    Estrin's scheme. Its coefficients follow the series y = 1 − β/2 + 5β^2/8 − β^3 + ...
//  - otherwise Newton on g, convex and increasing on y > 0: from the start it lands on or above
//    the root and then descends onto it, and its relative error after a step is at most the
//    square of the one before (g''/(2 g') <= 1/y), so a step below 2^-27 y leaves less than
//    2^-54. Start within 3e-4: for β <= 1 the Padé [3/3] approximant q/p of the inverse of the
//    series s = 1 + β/2 − 3β^2/8 + β^3/2 − ... (two or three steps); above, with r ~ β^{-1/3}
//    from inverse_cube_root_estimate and ρ = r^2, the expansion
//    y = r (1 − ρ/3 + ρ^2/9 − 2ρ^3/81 + 2ρ^5/729 − 7ρ^6/6561) (two steps, three near β = 1).
inline double maxwell_root_reciprocal(double beta) {
    if (beta <= 0.125) {
        const double b = beta, b2 = b * b, b4 = b2 * b2, b8 = b4 * b4;
        const double p01 = 1.0 + b * -0.49999999999994852357;
        const double p23 = 0.62499999997683938275 + b * -0.99999999589117367691;
        const double p45 = 1.8046871197376075815 + b * -3.4999789517117763522;
        const double p67 = 7.1213175771441982873 + b * -14.981795489670792363;
        const double p89 = 32.114741248869314648 + b * -67.900945479210623114;
        const double p1011 = 130.49701879867646414 + b * -192.63721208749986382;
        const double p12 = 153.48613165791719165;
        return ((p01 + b2 * p23) + b4 * (p45 + b2 * p67)) + b8 * ((p89 + b2 * p1011) + b4 * p12);
    }
    double y;
    if (beta <= 1.0) {
        y = (21440.0 + beta * (71376.0 + beta * (58584.0 + beta * 7737.0))) /
            (21440.0 + beta * (82096.0 + beta * (86232.0 + beta * 20983.0)));
    } else {
        const double r = inverse_cube_root_estimate(beta), rho = r * r;
        y = r * (1.0 + rho * (-1.0 / 3.0 +
                              rho * (1.0 / 9.0 + rho * (-2.0 / 81.0 +
                                                        rho * rho * (2.0 / 729.0 + rho * (-7.0 / 6561.0))))));
    }
    for (int it = 0; it < 16; ++it) {
        const double by = beta * y;
        const double step = ((by + 1.0) * y * y - 1.0) / ((3.0 * by + 2.0) * y);
        y -= step;
        if (!(std::abs(step) > 0x1p-27 * y)) break;
    }
    return y;
}

// Backward Euler (default, docs/sintering-model.md B.2). Solves g(u_v) = 0 (see top) as s^3 − s = β
// (maxwell_root_reciprocal), to round-off; of the two parts of the trial overlap, u_v^{n+1}
// keeps the smaller one exact (u_v^n plus the viscous increment, or u minus the elastic part).
// F_M and the stiffness are those of the solved elastic part x, sqrt(R* x) = sqrt(R* D) / s
// without a second root: equal to F_H(u − u_v^{n+1}) to round-off of u (exactly when the dashpot
// does not move or takes everything).
// eta may be +inf (frozen: u_v = u_v^n) or 0 (no resistance: u_v = u, F = 0); dt <= 0 freezes.
// viscous_rate = F_M/η, equal to (u_v^{n+1} − u_v^n)/dt to round-off (and (u − u_v^n)/dt without
// resistance); algorithmic_stiffness = k c/(k + c) with c = η/dt (spring and dashpot in series).
inline MaxwellStep maxwell_backward_euler(double e_star, double r_star, double eta, double u,
                                          double viscous_overlap, double dt) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    MaxwellStep s;
    const double trial = u - viscous_overlap;  // elastic overlap if the dashpot did not move
    const double d = std::abs(trial);
    const double inv_eta = 1.0 / eta;  // 0 for a frozen dashpot
    // Spring over dashpot, 4/3 E* sqrt(R* D) dt / η: 0 when frozen (η = +inf, dt <= 0, no trial
    // overlap, or below the doubles), +inf without resistance (η = 0, or above the doubles).
    double beta = 0.0;
    const double root_d = std::sqrt(r_star * d);
    if (dt > 0.0 && d > 0.0) beta = eta > 0.0 ? 4.0 / 3.0 * e_star * root_d * dt * inv_eta : kInf;
    const bool inviscid = !(beta < kInf);
    if (!(beta > 0.0) || inviscid) {
        s.viscous_overlap = inviscid ? u : viscous_overlap;
        const double x = u - s.viscous_overlap;
        s.force = signed_hertz(e_star, r_star, x);
        s.stiffness = signed_hertz_stiffness(e_star, r_star, x);
    } else {
        const double y = maxwell_root_reciprocal(beta);
        const double x = d * y * y;     // elastic part
        const double w = beta * x * y;  // viscous increment, β D / s^3
        const double sign = trial > 0.0 ? 1.0 : -1.0;
        // A nearly frozen dashpot keeps u_v^n to the last bit, a nearly free one u − u_v = x.
        s.viscous_overlap = w < x ? viscous_overlap + sign * w : u - sign * x;
        const double root_x = root_d * y;  // sqrt(R* x)
        s.force = 4.0 / 3.0 * e_star * root_x * (sign * x);
        s.stiffness = 2.0 * e_star * root_x;
    }
    s.viscous_rate = inviscid ? trial / dt : s.force * inv_eta;
    const double c = dt > 0.0 ? eta / dt : kInf;  // dashpot "stiffness" over the step
    if (c == kInf) {
        s.algorithmic_stiffness = s.stiffness;
    } else if (c > 0.0) {
        s.algorithmic_stiffness = s.stiffness * c / (s.stiffness + c);
    }
    return s;
}

// Backward Euler with the disc's linear spring k = 2 E* a (see top): g(u_v) = k (u − u_v) −
// η (u_v − u_v^n)/dt = 0 is linear, x = u − u_v = (u − u_v^n) c/(k + c) with c = η/dt; eta +inf
// (or dt <= 0) freezes the dashpot, eta = 0 relaxes at once. Same fields as the Hertz step.
inline MaxwellStep maxwell_backward_euler_linear(double k, double eta, double u, double viscous_overlap,
                                                 double dt) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    MaxwellStep s;
    const double trial = u - viscous_overlap;
    const double c = dt > 0.0 ? eta / dt : kInf;
    double x = trial;
    s.viscous_overlap = viscous_overlap;
    if (c == 0.0) {
        x = 0.0;
        s.viscous_overlap = u;
    } else if (c < kInf) {
        // Of the two parts of the trial overlap, u_v^{n+1} keeps the smaller one exact: a nearly
        // frozen dashpot keeps u_v^n to the last bit, a nearly free one u − u_v = x.
        const double w = trial * (k / (k + c));  // viscous increment
        x = trial * (c / (k + c));
        s.viscous_overlap = std::abs(w) < std::abs(x) ? viscous_overlap + w : u - x;
    }
    s.force = k * x;
    s.stiffness = k;
    s.viscous_rate = c == 0.0 ? (dt > 0.0 ? trial / dt : 0.0) : s.force / eta;
    s.algorithmic_stiffness = c == kInf ? k : k * c / (k + c);
    return s;
}

// Crank–Nicolson, the Kratos update (docs/sintering-model.md A.2 item 3), for comparison only. The force is
// the element's own history (it drifts off F_H(u − u_v)); k is the tangent at the old elastic overlap |u^n −
// u_v^n| (at the trial |u^{n+1} − u_v^n| if that is zero, so a virgin element can load):
//   F^{n+1} = (F^n (1 − r/2) + k (u^{n+1} − u^n)) / (1 + r/2),  r = k dt/η,
//   du_v/dt = (F^{n+1} + F^n)/(2η),  u_v^{n+1} = u_v^n + dt du_v/dt.
// eta may be +inf (elastic); eta <= 0 relaxes at once (F = 0, u_v = u).
MaxwellStep maxwell_crank_nicolson(double e_star, double r_star, double eta, double u, double u_old,
                                   double force_old, double viscous_overlap, double dt);

// --- Tangential laws -------------------------------------------------------------------------

// c_t = η_t π a^2 (2R*)^2 / (8 D_eff) [N s/m] (+inf when D_eff == 0).
inline double viscous_tangential_coefficient(const NeckConstants& law, double eta_t, double a,
                                             double r_star) {
    const double d = 2.0 * r_star;
    return eta_t * law.viscosity_factor * (a * a) * (d * d);
}
double viscous_tangential_coefficient(double eta_t, double a, double r_star, double d_eff);
// F_t = c_t v_t on i, along the motion of j relative to i (no history).
Vec3 viscous_tangential_force(double eta_t, double a, double r_star, double d_eff, const Vec3& v_t);

// k_t = 8 G* a [N/m] of a bonded disc of radius a (neck_tangential_stiffness with Disc).
inline double bonded_tangential_stiffness(double g_star, double a) {
    return 8.0 * g_star * a;
}
// Incremental no-slip spring of stiffness k_t: force_history += k_t v_t dt, returned (force on i).
// The history is the tangential force itself, so a change of k_t never makes it jump; the caller
// rotates it into the current tangent plane (rotate_history_into_plane) before the call and
// chooses its value at bonding (the neck's shear force, for continuity).
inline Vec3 bonded_tangential_force(double k_t, const Vec3& v_t, double dt, Vec3& force_history) {
    force_history += (k_t * dt) * v_t;
    return force_history;
}
// Same with the disc's k_t = 8 G* a.
inline Vec3 bonded_tangential_force(double g_star, double a, const Vec3& v_t, double dt,
                                    Vec3& force_history) {
    return bonded_tangential_force(bonded_tangential_stiffness(g_star, a), v_t, dt, force_history);
}

// Shear of a sintering neck: the Bouvard–McMeeking dashpot c_t (above) in series with the
// neck's elastic shear spring k_t (neck_tangential_stiffness; a Maxwell element in shear), integrated by
// backward Euler on the tangential force F (the history):
//   dF/dt = k_t v_t - (k_t / c_t) F   =>   F^{n+1} = (F^n + k_t v_t dt) c_t / (c_t + k_t dt).
// For c_t -> 0 it is the viscous law F = c_t v_t; for the very viscous necks of cool or ceramic
// contacts it is the elastic bond. Unlike the bare dashpot (stable only for dt < 2 m*/c_t, which
// for Al2O3 necks is far below the elastic step) it is stable at the step the springs allow.
// c_t = +inf is the elastic bond, c_t = 0 no shear force.
inline Vec3 neck_tangential_force(double k_t, double c_t, const Vec3& v_t, double dt, Vec3& force_history) {
    const double keep = !(c_t > 0.0)                                     ? 0.0
                        : c_t == std::numeric_limits<double>::infinity() ? 1.0
                                                                         : c_t / (c_t + k_t * dt);
    force_history = keep * (force_history + (k_t * dt) * v_t);
    return force_history;
}

// --- Sintering neck ----------------------------------------------------------------------------

// Per-contact memory of a sintering (and later bonded) contact. Zero-initialised at activation:
// the first step then sets a = a(u) at the overlap present, as Kratos does (docs/sintering-model.md B.1).
struct NeckState {
    double viscous_overlap = 0.0;  // u_v [m], accumulated viscous approach
    double neck_radius = 0.0;      // a [m], never decreases; == a_max when it enters equilibrium
    // a has reached a_max (Eq. 8): from then on the neck is in equilibrium for good, whatever the
    // later thermal strain does to a / a_max (see advance_neck).
    bool equilibrium = false;
};

// Parameters of one sintering contact, all derived: build with make_neck_pair().
struct NeckPair {
    double e_star = 0.0;  // E* (paper Eq. 2) [Pa]
    double r_star = 0.0;  // R* = r_i r_j/(r_i + r_j) [m]: Hertz spring and neck law
    double r_bar = 0.0;   // radius in Eq. 7 [m]: driving_force_radius_of(cfg, R*, r_min)
    double r_min = 0.0;   // min(r_i, r_j) [m]: a_max (Eq. 8) and the neck floor
    double d_eff = 0.0;   // D_eff at the contact temperature [m^5/(N s)]
    // Springs of the neck (see top); make_neck_pair takes the case's, the aggregate the paper's.
    NeckElasticity elasticity = NeckElasticity::Hertz;
};

// r̄ of Eq. 7 for cfg.driving_force_radius [m]: 2R* (harmonic), R* (effective) or r_min.
inline double driving_force_radius_of(const SinteringParameters& cfg, double r_star, double r_min) {
    switch (cfg.driving_force_radius) {
        case SinteringParameters::DrivingForceRadius::Effective:
            return r_star;
        case SinteringParameters::DrivingForceRadius::Min:
            return r_min;
        case SinteringParameters::DrivingForceRadius::Harmonic:
            break;
    }
    return 2.0 * r_star;
}

// r_bar = driving_force_radius_of(cfg, r_star, r_min), d_eff = effective_diffusion(cfg,
// temperature). Temperature in K.
NeckPair make_neck_pair(const SinteringParameters& cfg, double e_star, double temperature, double r_star,
                        double r_min);

struct NeckForce {
    double maxwell = 0.0;    // F_M [N], > 0 repulsive; σ^ev = F_M/A_gb, A_gb = π a^2 (Eqs. 11–12)
    double sintering = 0.0;  // F_sint [N], > 0 attractive; σ^sint = F_sint/(π a^2) (Eq. 10)
    double total = 0.0;      // F_M − F_sint [N], > 0 repulsive (damping not included)
};

struct NeckStep {
    NeckForce force;
    NeckState state;                     // state after the step
    double viscous_rate = 0.0;           // du_v/dt [m/s] (0 in equilibrium)
    double viscosity = 0.0;              // η(a^{n+1}) used in the step [N s/m] (+inf in equilibrium)
    double stiffness = 0.0;              // normal spring tangent k_n of the model [N/m]
    double algorithmic_stiffness = 0.0;  // dF_M/du of the Maxwell update [N/m]
    bool equilibrium = false;            // a has reached a_max: flow stopped, F_sint = 0
};

// --- Cohesive bond after sintering -----------------------------------------------------------

struct BondNormalForce {
    double force = 0.0;      // F_H(u − u_v) [N]: > 0 repulsive, < 0 tensile when u < u_v
    double stiffness = 0.0;  // 2 E* sqrt(R* |u − u_v|) [N/m]
};

// Normal force of a bonded contact below the onset temperature (docs/sintering-model.md B.7): the neck's
// spring (see top) on the elastic overlap about the frozen viscous overlap, tension allowed; no failure
// criterion here. With Hertz equal to signed_hertz and signed_hertz_stiffness of u − u_v.
inline BondNormalForce cohesive_bond_normal(NeckElasticity model, double e_star, double r_star, double a,
                                            double u, double viscous_overlap) {
    const NeckSpring s = neck_normal_spring(model, e_star, r_star, a, u - viscous_overlap);
    return {s.force, s.stiffness};
}
// The paper's Hertz bond (no neck radius needed).
inline BondNormalForce cohesive_bond_normal(double e_star, double r_star, double u, double viscous_overlap) {
    return cohesive_bond_normal(NeckElasticity::Hertz, e_star, r_star, 0.0, u, viscous_overlap);
}

// Viscous overlap at which the disc spring of a fresh neck of radius a > 0 carries the Hertz force
// F_H(u) of the frictional contact it replaces: u − F_H(u)/(2 E* a) (2u/3 for a = sqrt(4 R* u)).
inline double disc_activation_viscous_overlap(double e_star, double r_star, double a, double u) {
    return u > 0.0 ? u - signed_hertz(e_star, r_star, u) / (2.0 * e_star * a) : u;
}

// Advances one sintering neck from t^n to t^{n+1} = t^n + dt, given the total overlap u = u^{n+1}:
//   1. if state.equilibrium (or state.neck_radius >= a_max): the cohesive bond, u_v and a kept
//      as passed, F_sint = 0;
//   2. a = min(max(state.neck_radius, sqrt(4 R* u), a_floor), a_max) (implicit in a);
//   3. backward-Euler Maxwell step with η(a) and the pair's spring (a virgin disc neck, stored
//      a = 0, starts from disc_activation_viscous_overlap);
//   4. F_sint(a), or 0 if a reached a_max in this step (then a = a_max exactly and
//      state.equilibrium = true).
// With u^{n+1} unchanged, the call after the switch returns the same F_M as the switching step.
// Equilibrium is a state, kept by the caller in state.equilibrium, not a comparison repeated on
// each call: a neck stored relative to r_i + r_j reads back up to an ulp below a_max, and on
// cooling (or heating) a two-phase pair changes a / a_max by the difference of the phases'
// thermal strains (a follows the mean expansion of the pair, a_max that of the smaller particle);
// neither may reopen the flow.
// LAW = make_neck_constants(cfg, pair.d_eff) (pair.d_eff itself is not read here).
inline NeckStep advance_neck(const NeckConstants& law, const NeckPair& pair, double u, double dt,
                             const NeckState& state) {
    NeckStep out;
    const double a_max = max_neck_radius(law, pair.r_min);
    const bool disc = pair.elasticity == NeckElasticity::Disc;
    if (state.equilibrium || state.neck_radius >= a_max) {
        // Equilibrium neck: the bond of cooling, with the same spring as the last flow step.
        const BondNormalForce b = cohesive_bond_normal(pair.elasticity, pair.e_star, pair.r_star,
                                                       state.neck_radius, u, state.viscous_overlap);
        out.force = {b.force, 0.0, b.force};
        out.state = state;
        out.state.equilibrium = true;
        out.viscosity = std::numeric_limits<double>::infinity();
        out.stiffness = b.stiffness;
        out.algorithmic_stiffness = b.stiffness;
        out.equilibrium = true;
        return out;
    }
    // max(a^n, sqrt(4 R* u)) without the root while the neck does not grow: a root of at most
    // fl(a^2) is at most a (sqrt(fl(a^2)) == a for doubles).
    double a = state.neck_radius;
    const double a_of_u = 4.0 * pair.r_star * u;  // a(u)^2
    if (a_of_u > a * a) a = std::sqrt(a_of_u);
    a = std::max(a, kNeckFloorFraction * pair.r_min);
    out.equilibrium = a >= a_max;
    if (out.equilibrium) a = a_max;
    out.viscosity = neck_viscosity(law, a);
    // A virgin neck with the disc spring starts where it carries the frictional contact's force.
    const double uv_old = disc && state.neck_radius == 0.0
                              ? disc_activation_viscous_overlap(pair.e_star, pair.r_star, a, u)
                              : state.viscous_overlap;
    MaxwellStep m = disc ? maxwell_backward_euler_linear(2.0 * pair.e_star * a, out.viscosity, u, uv_old, dt)
                         : maxwell_backward_euler(pair.e_star, pair.r_star, out.viscosity, u, uv_old, dt);
    if (out.equilibrium) {
        // The switching step already carries the bond's spring force of u − u_v, so F_M does not
        // move at all when the next call (the bond) sees the same overlap.
        const BondNormalForce b =
            cohesive_bond_normal(pair.elasticity, pair.e_star, pair.r_star, a, u, m.viscous_overlap);
        m.force = b.force;
        m.stiffness = b.stiffness;
    }
    const double f_sint = out.equilibrium ? 0.0 : sintering_force(law, pair.r_bar, a);
    out.force = {m.force, f_sint, m.force - f_sint};
    out.state = {m.viscous_overlap, a, out.equilibrium};
    out.viscous_rate = m.viscous_rate;
    out.stiffness = m.stiffness;
    out.algorithmic_stiffness = m.algorithmic_stiffness;
    return out;
}
// Same with the law of cfg at pair.d_eff.
NeckStep advance_neck(const SinteringParameters& cfg, const NeckPair& pair, double u, double dt,
                      const NeckState& state);
// Same, with the pair built by make_neck_pair(cfg, e_star, temperature, r_star, r_min).
NeckStep advance_neck(const SinteringParameters& cfg, double e_star, double temperature, double r_star,
                      double r_min, double u, double dt, const NeckState& state);

}  // namespace sdem
