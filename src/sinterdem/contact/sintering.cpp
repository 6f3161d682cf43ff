// Sintering contact laws; equations and conventions in sintering.hpp.
#include "sinterdem/contact/sintering.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sinterdem/core/constants.hpp"

namespace sdem {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

double half_dihedral_angle(const SinteringParameters& cfg) {
    return 0.5 * cfg.dihedral_angle * kPi / 180.0;
}

NeckConstants make_neck_constants(const SinteringParameters& cfg, double d_eff, double activation) {
    const double h = half_dihedral_angle(cfg);
    NeckConstants law;
    law.sin_half = std::sin(h);
    law.one_minus_cos_half = 1.0 - std::cos(h);
    law.pi_gamma = cfg.driving_force ? activation * (kPi * cfg.surface_energy) : 0.0;
    law.activation = activation;
    law.d_eff = d_eff;
    law.viscosity_factor = d_eff > 0.0 ? kPi / (8.0 * d_eff) : kInf;
    return law;
}

double activation_fraction(const SinteringParameters& cfg, double temperature) {
    const double x = temperature - cfg.onset_temperature;
    if (!(x > 0.0)) return 0.0;
    if (!(x < cfg.activation_range)) return 1.0;
    const double f = x / cfg.activation_range;
    return f * f * (3.0 - 2.0 * f);
}

double effective_diffusion(const SinteringParameters& cfg, double temperature) {
    if (!(temperature > 0.0)) return 0.0;
    const double d_gb =
        cfg.diffusion_prefactor * std::exp(-cfg.activation_enthalpy / (kGasConstant * temperature));
    return d_gb * cfg.grain_boundary_width * cfg.atomic_volume / (kBoltzmann * temperature);
}

double neck_viscosity(double a, double d_eff) {
    if (!(d_eff > 0.0)) return kInf;
    const double a2 = a * a;
    return kPi * a2 * a2 / (8.0 * d_eff);
}

double sintering_force(const SinteringParameters& cfg, double r_bar, double a) {
    return sintering_force(make_neck_constants(cfg, 0.0), r_bar, a);
}

double max_neck_radius(const SinteringParameters& cfg, double r_min) {
    return r_min * std::sin(half_dihedral_angle(cfg));
}

MaxwellStep maxwell_crank_nicolson(double e_star, double r_star, double eta, double u, double u_old,
                                   double force_old, double viscous_overlap, double dt) {
    MaxwellStep s;
    if (!(eta > 0.0)) {
        s.viscous_overlap = u;
        if (dt > 0.0) s.viscous_rate = (u - viscous_overlap) / dt;
        return s;
    }
    double k = signed_hertz_stiffness(e_star, r_star, u_old - viscous_overlap);
    if (k == 0.0) k = signed_hertz_stiffness(e_star, r_star, u - viscous_overlap);
    const double half_r = eta == kInf ? 0.0 : 0.5 * k * dt / eta;
    s.force = (force_old * (1.0 - half_r) + k * (u - u_old)) / (1.0 + half_r);
    s.viscous_rate = (s.force + force_old) / (2.0 * eta);
    s.viscous_overlap = viscous_overlap + dt * s.viscous_rate;
    s.stiffness = k;
    s.algorithmic_stiffness = k / (1.0 + half_r);
    return s;
}

double viscous_tangential_coefficient(double eta_t, double a, double r_star, double d_eff) {
    if (!(d_eff > 0.0)) return kInf;
    const double d = 2.0 * r_star;
    return eta_t * kPi * a * a * d * d / (8.0 * d_eff);
}

Vec3 viscous_tangential_force(double eta_t, double a, double r_star, double d_eff, const Vec3& v_t) {
    return viscous_tangential_coefficient(eta_t, a, r_star, d_eff) * v_t;
}

NeckPair make_neck_pair(const SinteringParameters& cfg, double e_star, double temperature, double r_star,
                        double r_min) {
    NeckPair p;
    p.e_star = e_star;
    p.r_star = r_star;
    p.r_bar = driving_force_radius_of(cfg, r_star, r_min);
    p.r_min = r_min;
    p.d_eff = effective_diffusion(cfg, temperature);
    p.elasticity = cfg.neck_elasticity;
    return p;
}

NeckStep advance_neck(const SinteringParameters& cfg, const NeckPair& pair, double u, double dt,
                      const NeckState& state) {
    return advance_neck(make_neck_constants(cfg, pair.d_eff), pair, u, dt, state);
}

NeckStep advance_neck(const SinteringParameters& cfg, double e_star, double temperature, double r_star,
                      double r_min, double u, double dt, const NeckState& state) {
    return advance_neck(cfg, make_neck_pair(cfg, e_star, temperature, r_star, r_min), u, dt, state);
}

}  // namespace sdem
