// Time-step bounds: the Rayleigh step and the Gershgorin bound over the contact stiffnesses.
#include "sinterdem/engine/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <thread>

#include <omp.h>

#include <cmath>
#include <limits>
#include <numeric>
#include "sinterdem/core/parallel.hpp"

#include <fmt/format.h>

#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/hertz_mindlin.hpp"
#include "sinterdem/contact/restitution.hpp"
#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/core/error.hpp"
#include "sinterdem/engine/frictional_sweep.hpp"
#include "sinterdem/engine/local_damping.hpp"

namespace sdem {

// Normal and tangential stiffness of every particle's contacts, summed per particle [N/m], and
// with ZETA (not null) the largest damping ratio among each particle's contacts (0 without
// contacts): every dashpot is c = 2 zeta sqrt(m* k) on its spring (contact/hertz_mindlin.hpp and
// the neck and bond branches of compute_forces), so a two-body mode of a contact has exactly
// that damping ratio.
void Simulation::contact_stiffness_sums(std::vector<double>& kn, std::vector<double>& kt,
                                        std::vector<double>* zeta) const {
    const std::size_t n = p_.size();
    kn.assign(n, 0.0);
    kt.assign(n, 0.0);
    if (zeta) zeta->assign(n, 0.0);
    const std::size_t nw = walls_.size();
    for (std::size_t i = 0; i < n; ++i) {
        for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k) {
            if (!pc_.touching[k]) continue;
            const std::uint32_t j = pairs_.partner[k];
            const double dist = norm(p_.x[j] + shifts_[pairs_.image[k]] - p_.x[i]);
            const double u = p_.radius[i] + p_.radius[j] - dist;
            const double r_star = p_.radius[i] * p_.radius[j] / (p_.radius[i] + p_.radius[j]);
            const PairParameters& pp = pair_params_[std::size_t(p_.material[i]) * nm_ + p_.material[j]];
            // The springs of a neck or a bond act on u - u_v (in tension too), those of its elastic
            // model (disc or Hertz); a frictional contact is Hertz on u with Mindlin's spring.
            const bool bonded = pc_.state[k] != kFrictional;
            const double rsum = p_.radius[i] + p_.radius[j];
            double a = 0.0, b = 0.0;
            if (bonded) {
                const NeckElasticity model =
                    sintering_[std::size_t(p_.material[i]) * nm_ + p_.material[j]]->neck_elasticity;
                const double neck = pc_.neck_radius[k] * rsum, x = u - pc_.viscous_overlap[k] * rsum;
                a = neck_normal_spring(model, pp.e_star, r_star, neck, x).stiffness;
                b = neck_tangential_stiffness(model, pp.g_star, r_star, neck, x);
            } else {
                const double ue = std::max(u, 0.0);
                a = hertz_stiffness(pp.e_star, r_star, ue);
                b = 8.0 * pp.g_star * std::sqrt(r_star * ue);
            }
            kn[i] += a;
            kn[j] += a;
            kt[i] += b;
            kt[j] += b;
            if (zeta) {
                (*zeta)[i] = std::max((*zeta)[i], pp.damping_ratio);
                (*zeta)[j] = std::max((*zeta)[j], pp.damping_ratio);
            }
        }
        for (std::size_t wl = 0; wl < nw; ++wl) {
            const std::size_t c = i * nw + wl;
            if (!wc_.touching[c]) continue;
            const double u = std::max(p_.radius[i] - wc_.lever[c], 0.0);
            const PairParameters& pp = wall_params_[std::size_t(p_.material[i]) * nw + wl];
            const double a = hertz_stiffness(pp.e_star, p_.radius[i], u);
            const double b = 8.0 * pp.g_star * std::sqrt(p_.radius[i] * u);
            kn[i] += a;
            kt[i] += b;
            if (zeta) (*zeta)[i] = std::max((*zeta)[i], pp.damping_ratio);
        }
    }
}

Simulation::TimeStepBounds Simulation::time_step_bounds() const {
    const std::size_t n = p_.size();
    double dt_r = std::numeric_limits<double>::infinity(), dt_rd = dt_r;
    // Rayleigh step of every particle with its scaled mass, and that times the damped ratio of its
    // material's most damped interaction.
    for (std::size_t i = 0; i < n; ++i) {
        const MaterialConfig& m = particle_material(i);
        const double r = p_.radius[i];
        const double rho = 1.0 / (p_.inv_mass[i] * 4.0 / 3.0 * kPi * r * r * r);
        const double g = m.young_modulus / (2.0 * (1.0 + m.poisson_ratio));
        const double t = kPi * r * std::sqrt(rho / g) / (0.1631 * m.poisson_ratio + 0.8766);
        dt_r = std::min(dt_r, t);
        dt_rd = std::min(dt_rd, t * damped_step_ratio(zeta_of_material_[p_.material[i]]));
    }
    // Gershgorin bound on the contact stiffness matrix, summed over each particle's contacts:
    // omega^2 <= 2 sum(k_n + k_t) / m (translation) and 2 sum(k_t) r^2 / I (rotation). The damped
    // step of that frequency, with the largest damping ratio zeta of the particle's contacts
    // (gamma = 2 zeta omega), is damped_critical_step. It leaves out the coupling of translation
    // and rotation in the slip mode (docs/design.md).
    std::vector<double> kn, kt, zeta;
    contact_stiffness_sums(kn, kt, &zeta);
    double stability = std::numeric_limits<double>::infinity(), omega2 = 0.0;
    std::size_t stiffest = n;
    for (std::size_t i = 0; i < n; ++i) {
        const double r = p_.radius[i];
        const double o =
            std::max(2.0 * (kn[i] + kt[i]) * p_.inv_mass[i], 2.0 * kt[i] * r * r * p_.inv_inertia[i]);
        if (!(o > 0.0)) continue;
        omega2 = std::max(omega2, o);
        const double s = damped_critical_step(o, 2.0 * zeta[i] * std::sqrt(o));
        if (s < stability) {
            stability = s;
            stiffest = i;
        }
    }
    TimeStepBounds b;
    b.rayleigh = dt_r;
    b.rayleigh_damped = dt_rd;
    b.stability = stability;
    b.undamped = omega2 > 0.0 ? 2.0 / std::sqrt(omega2) : std::numeric_limits<double>::infinity();
    if (stiffest < n) b.particle = p_.id[stiffest];
    return b;
}

double Simulation::TimeStepBounds::automatic(double safety) const {
    return std::min(safety * std::min(rayleigh, undamped),
                    kDampedStepFraction * std::min(stability, rayleigh_damped));
}

double Simulation::critical_time_step() const {
    return time_step_bounds().automatic(case_.simulation.time_step_safety);
}

}  // namespace sdem
