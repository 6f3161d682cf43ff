// Diagnostics of the state: energies, force balance, contact counts, the specimen's and the RVE's
// volume, and the message of a step that made a value non-finite.
#include "sinterdem/engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/core/affine_fit.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/core/error.hpp"

namespace sdem {

double Simulation::elastic_energy() const {
    // Hertz: E = 2/5 F_e u_e for a spring F = K u^{3/2}, on u for frictional contacts and walls.
    // Necks and bonds: the integral of their normal spring on x = u - u_v (2/5 F x for Hertz,
    // 1/2 F x for the disc), plus their shear spring's |F_t|^2 / (2 k_t).
    const std::size_t n = p_.size(), nw = walls_.size();
    return deterministic_sum<double>(n, [&](std::size_t i) {
        double e = 0.0;
        for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k) {
            if (!pc_.touching[k]) continue;
            const std::uint32_t j = pairs_.partner[k];
            const double rsum = p_.radius[i] + p_.radius[j];
            const double u = rsum - norm(p_.x[j] + shifts_[pairs_.image[k]] - p_.x[i]);
            if (pc_.state[k] == kFrictional) {
                e += 0.4 * std::abs(pc_.normal_elastic[k] * u);
                continue;
            }
            const std::size_t pair = std::size_t(p_.material[i]) * nm_ + p_.material[j];
            const NeckElasticity model = sintering_[pair]->neck_elasticity;
            const PairParameters& pp = pair_params_[pair];
            const double r_star = p_.radius[i] * p_.radius[j] / rsum;
            const double a = pc_.neck_radius[k] * rsum, x = u - pc_.viscous_overlap[k] * rsum;
            e += neck_normal_energy(model, pp.e_star, r_star, a, x) +
                 shear_spring_energy(neck_tangential_stiffness(model, pp.g_star, r_star, a, x),
                                     pc_.tangential[k]);
        }
        for (std::size_t w = 0; w < nw; ++w) {
            const std::size_t c = i * nw + w;
            if (wc_.touching[c]) e += 0.4 * wc_.normal_elastic[c] * (p_.radius[i] - wc_.lever[c]);
        }
        return e;
    });
}

Simulation::ForceBalance Simulation::force_balance() const {
    struct Acc {
        double net = 0.0, contact = 0.0;
        std::size_t contacts = 0;
        Acc& operator+=(const Acc& o) {
            net += o.net;
            contact += o.contact;
            contacts += o.contacts;
            return *this;
        }
    };
    const std::size_t n = p_.size(), nw = walls_.size();
    const Vec3 g = gravity_;
    const Acc a = deterministic_sum<Acc>(n, [&](std::size_t i) {
        Acc r;
        r.net = norm(p_.f[i] - p_.mass[i] * g);
        for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k)
            if (pc_.touching[k]) {
                r.contact += norm(pc_.force[k]);
                ++r.contacts;
            }
        for (std::size_t w = 0; w < nw; ++w)
            if (wc_.touching[i * nw + w]) {
                r.contact += norm(wc_.force[i * nw + w]);
                ++r.contacts;
            }
        return r;
    });
    ForceBalance b;
    if (n > 0) b.mean_net = a.net / static_cast<double>(n);
    if (a.contacts > 0) b.mean_contact = a.contact / static_cast<double>(a.contacts);
    return b;
}

void Simulation::fail_non_finite() const {
    const auto finite = [](const Vec3& a) {
        return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
    };
    const std::size_t n = p_.size(), nw = walls_.size();
    // The lowest id among the bad particles, so the message does not depend on the storage order.
    std::size_t bad = n;
    for (std::size_t i = 0; i < n; ++i)
        if (!(finite(p_.x[i]) && finite(p_.v[i]) && finite(p_.w[i]) && finite(p_.f[i]) && finite(p_.t[i])) &&
            (bad == n || p_.id[i] < p_.id[bad]))
            bad = i;
    if (bad == n) {
        // Everything is finite, but a velocity is so large that the check overflowed.
        std::size_t fastest = 0;
        for (std::size_t i = 1; i < n; ++i)
            if (norm2(p_.v[i]) + norm2(p_.w[i]) > norm2(p_.v[fastest]) + norm2(p_.w[fastest])) fastest = i;
        throw RuntimeFailure(
            fmt::format("particle {} has a velocity of {:.3g} m/s and an angular velocity of {:.3g} rad/s at "
                        "t = {} s (step {}): "
                        "the time step is too large for the contact stiffness, or the input is unstable",
                        n > 0 ? p_.id[fastest] : -1, n > 0 ? norm(p_.v[fastest]) : 0.0,
                        n > 0 ? norm(p_.w[fastest]) : 0.0, time_, steps_));
    }
    const std::size_t i = bad;
    const char* what = !finite(p_.x[i])   ? "position"
                       : !finite(p_.f[i]) ? "force"
                       : !finite(p_.t[i]) ? "torque"
                       : !finite(p_.v[i]) ? "velocity"
                                          : "angular velocity";
    std::string culprit;
    auto pair_culprit = [&](std::uint32_t k) {
        if (!culprit.empty() || !pc_.touching[k] || finite(pc_.force[k])) return;
        culprit = fmt::format("; the force of the contact between particles {} and {} is not finite",
                              p_.id[pairs_.owner[k]], p_.id[pairs_.partner[k]]);
    };
    for (std::uint32_t k = pairs_.begin[i]; k < pairs_.begin[i + 1]; ++k) pair_culprit(k);
    const PairList& pl = pairs();
    for (std::uint32_t s = pl.as_partner_begin[i]; s < pl.as_partner_begin[i + 1]; ++s)
        pair_culprit(pl.as_partner[s]);
    for (std::size_t wl = 0; wl < nw && culprit.empty(); ++wl)
        if (wc_.touching[i * nw + wl] && !finite(wc_.force[i * nw + wl]))
            culprit = fmt::format("; the force of its contact with wall '{}' is not finite", walls_[wl].name);
    throw RuntimeFailure(fmt::format(
        "particle {} has a non-finite {} at t = {} s (step {}){}: the time step is too large for the contact "
        "stiffness, or the input is unstable",
        p_.id[i], what, time_, steps_, culprit));
}

double Simulation::kinetic_energy() const {
    return deterministic_sum<double>(p_.size(), [&](std::size_t i) {
        return 0.5 * norm2(p_.v[i]) / p_.inv_mass[i] + 0.5 * norm2(p_.w[i]) / p_.inv_inertia[i];
    });
}

double Simulation::fluctuating_kinetic_energy() const {
    // The least-squares velocity gradient L of the affine flow, mass-weighted, about the centre of
    // mass: the kinetic energy of the velocities that flow does not explain.
    const std::size_t n = p_.size();
    if (n == 0) return 0.0;
    const Vec3 x0 = p_.x[0];  // a reference point keeps the sums well conditioned
    const AffineFit fit = fit_affine(n, [&](std::size_t i) {
        return AffinePoint{1.0 / p_.inv_mass[i], p_.x[i] - x0, p_.v[i]};
    });
    const Vec3 xc = fit.x_mean, vc = fit.y_mean;
    const Mat3& grad = fit.gradient;
    return deterministic_sum<double>(n, [&](std::size_t i) {
        const Vec3 x = p_.x[i] - x0 - xc;
        const Vec3 dv = p_.v[i] - vc - grad * x;
        return 0.5 * norm2(dv) / p_.inv_mass[i] + 0.5 * norm2(p_.w[i]) / p_.inv_inertia[i];
    });
}

int Simulation::contact_count() const {
    std::size_t c = 0;
    for (auto t : pc_.touching) c += t;
    for (auto t : wc_.touching) c += t;
    return static_cast<int>(c);
}

double Simulation::solid_volume() const {
    return deterministic_sum<double>(p_.size(), [&](std::size_t i) {
        const double r = p_.radius[i];
        return 4.0 / 3.0 * kPi * r * r * r;
    });
}

void Simulation::axial_extent(const Vec3& axis, double& lo, double& hi) const {
    // Two planes facing each other along the axis bound the specimen; otherwise the particles do.
    const Wall* low = nullptr;
    const Wall* high = nullptr;
    for (const auto& w : walls_) {
        if (!w.is_plane()) continue;
        const double c = dot(w.normal, axis);
        if (c > 1.0 - 1e-9 && !low) low = &w;
        if (c < -1.0 + 1e-9 && !high) high = &w;
    }
    if (low && high) {
        lo = dot(low->point, axis);
        hi = dot(high->point, axis);
        return;
    }
    lo = std::numeric_limits<double>::max();
    hi = -lo;
    for (std::size_t i = 0; i < p_.size(); ++i) {
        const double s = dot(p_.x[i], axis);
        lo = std::min(lo, s - p_.radius[i]);
        hi = std::max(hi, s + p_.radius[i]);
    }
    if (p_.size() == 0) lo = hi = 0.0;
}

bool Simulation::walls_hold_specimen() const {
    // Without walls there is nothing to let go: the RVE is the interface's (periodic box or extent).
    if (walls_.empty()) return true;
    for (int k = 0; k < 3; ++k)
        if (box_.periodic[k]) return true;
    const auto holds = [&](const Wall& w) {
        return w.control.mode != WallControl::Mode::Pressure || wall_pressure_target(w) != 0.0;
    };
    for (std::size_t a = 0; a < walls_.size(); ++a) {
        const Wall& w = walls_[a];
        if (!holds(w)) continue;
        if (!w.is_plane()) return true;
        for (std::size_t b = a + 1; b < walls_.size(); ++b)
            if (walls_[b].is_plane() && holds(walls_[b]) && dot(w.normal, walls_[b].normal) < -1.0 + 1e-9)
                return true;
    }
    return false;
}

bool Simulation::rve_is_specimen() const {
    if (case_.stages.empty()) return false;
    switch (case_.stages[stage_].rve) {
        case StageConfig::Rve::Walls:
            return false;
        case StageConfig::Rve::Specimen:
            return true;
        case StageConfig::Rve::Auto:
            break;
    }
    return !walls_hold_specimen();
}

double Simulation::rve_volume() const {
    return rve_is_specimen() ? specimen_volume() : walls_volume();
}

void Simulation::update_rve_reference() {
    if (!rve_is_specimen()) {
        rve_reference_volume_ = 0.0;
        rve_reference_id_.clear();
        rve_reference_x_.clear();
        return;
    }
    if (rve_reference_volume_ > 0.0) return;
    const std::size_t n = p_.size();
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p_.id[a] < p_.id[b]; });
    rve_reference_id_.resize(n);
    rve_reference_x_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        rve_reference_id_[k] = p_.id[order[k]];
        rve_reference_x_[k] = p_.x[order[k]];
    }
    rve_reference_volume_ = walls_volume();
}

double Simulation::specimen_volume() const {
    const std::size_t n = p_.size();
    if (!(rve_reference_volume_ > 0.0) || rve_reference_id_.size() != n || n < 4) return walls_volume();
    // F = (sum dx dX^T)(sum dX dX^T)^-1 over the centres, dX and dx about their means.
    const Vec3 x0 = rve_reference_x_[0];
    const Mat3 f =
        fit_affine(n, [&](std::size_t i) {
            const auto it = std::lower_bound(rve_reference_id_.begin(), rve_reference_id_.end(), p_.id[i]);
            return AffinePoint{
                1.0, rve_reference_x_[static_cast<std::size_t>(it - rve_reference_id_.begin())] - x0,
                p_.x[i] - x0};
        }).gradient;
    const auto& m = f.m;
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    return det > 0.0 ? rve_reference_volume_ * det : walls_volume();
}

double Simulation::walls_volume() const {
    for (const auto& w : walls_) {
        if (w.is_plane()) continue;
        double lo = 0.0, hi = 0.0;
        axial_extent(w.normal, lo, hi);
        return kPi * w.radius * w.radius * std::max(hi - lo, 0.0);
    }
    double v = 1.0;
    for (int k = 0; k < 3; ++k) {
        if (box_.periodic[k]) {
            v *= box_.length(k);
            continue;
        }
        Vec3 axis{};
        axis[k] = 1.0;
        double lo = 0.0, hi = 0.0;
        axial_extent(axis, lo, hi);
        v *= std::max(hi - lo, 0.0);
    }
    return v;
}

}  // namespace sdem
