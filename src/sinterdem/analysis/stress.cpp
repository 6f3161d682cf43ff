#include "sinterdem/analysis/stress.hpp"

#include <cmath>

#include "sinterdem/contact/geometry.hpp"
#include "sinterdem/core/parallel.hpp"

#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/engine/simulation.hpp"

namespace sdem {

namespace {

struct ContactGeometry {
    Vec3 n;         // unit normal i -> j
    double di, dj;  // centre-to-contact distances
    Vec3 branch;    // x_j - x_i (with the periodic image)
};

ContactGeometry pair_geometry(const Simulation& sim, std::size_t i, std::size_t k) {
    const auto& p = sim.particles();
    const auto& pl = sim.pairs();
    const std::uint32_t j = pl.partner[k];
    ContactGeometry g;
    g.branch = p.x[j] + sim.image_shifts()[pl.image[k]] - p.x[i];
    const double dist = norm(g.branch);
    g.n = (1.0 / dist) * g.branch;
    const double ri = p.radius[i], rj = p.radius[j];
    g.di = radical_plane_distance(dist, (ri * ri - rj * rj) / dist);
    g.dj = dist - g.di;
    return g;
}

// V_p sigma_p of particle i (Eq. 13 without the division by V_p).
Mat3 particle_moment(const Simulation& sim, std::size_t i) {
    const auto& pl = sim.pairs();
    const auto& pc = sim.pair_contacts();
    const auto& wc = sim.wall_contacts();
    Mat3 m;
    for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
        if (!pc.touching[k]) continue;
        const ContactGeometry g = pair_geometry(sim, i, k);
        add_outer(m, g.di * g.n, pc.force[k]);
    }
    for (std::uint32_t s = pl.as_partner_begin[i]; s < pl.as_partner_begin[i + 1]; ++s) {
        const std::uint32_t k = pl.as_partner[s];
        if (!pc.touching[k]) continue;
        // Pair k belongs to its lower index; here i is its partner.
        const std::size_t a = pl.owner[k];
        const ContactGeometry g = pair_geometry(sim, a, k);
        add_outer(m, -g.dj * g.n, -pc.force[k]);
    }
    const std::size_t nw = sim.walls().size();
    for (std::size_t w = 0; w < nw; ++w) {
        const std::size_t c = i * nw + w;
        if (!wc.touching[c]) continue;
        add_outer(m, wc.lever[c] * wc.normal[c], wc.force[c]);
    }
    return m;
}

}  // namespace

MacroStress rve_stress_from_contacts(const Simulation& sim) {
    const auto& pl = sim.pairs();
    const auto& pc = sim.pair_contacts();
    const auto& wc = sim.wall_contacts();
    const std::size_t n = sim.particles().size(), nw = sim.walls().size();
    struct Acc {
        MacroStress s;
        Acc& operator+=(const Acc& o) {
            s.total += o.s.total;
            s.sintering += o.s.sintering;
            s.viscoelastic += o.s.viscoelastic;
            return *this;
        }
    };
    // Per particle: the pairs it owns (as i) and its wall contacts; summed in a fixed order.
    const Acc a = deterministic_sum<Acc>(n, [&](std::size_t i) {
        Acc r;
        for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
            if (!pc.touching[k]) continue;
            const ContactGeometry g = pair_geometry(sim, i, k);
            add_outer(r.s.total, g.branch, pc.force[k]);
            add_outer(r.s.sintering, g.branch, pc.normal_sintering[k] * g.n);
            add_outer(r.s.viscoelastic, g.branch, -pc.normal_elastic[k] * g.n);
        }
        for (std::size_t w = 0; w < nw; ++w) {
            const std::size_t c = i * nw + w;
            if (!wc.touching[c]) continue;
            const Vec3 l = wc.lever[c] * wc.normal[c];
            add_outer(r.s.total, l, wc.force[c]);
            add_outer(r.s.viscoelastic, l, -wc.normal_elastic[c] * wc.normal[c]);
        }
        return r;
    });
    MacroStress s = a.s;
    const double inv_v = 1.0 / sim.rve_volume();
    s.total *= inv_v;
    s.sintering *= inv_v;
    s.viscoelastic *= inv_v;
    return s;
}

Mat3 rve_stress_from_particles(const Simulation& sim) {
    Mat3 s = deterministic_sum<Mat3>(sim.particles().size(),
                                     [&](std::size_t i) { return particle_moment(sim, i); });
    s *= 1.0 / sim.rve_volume();
    return s;
}

std::vector<Mat3> particle_stresses(const Simulation& sim) {
    const auto& p = sim.particles();
    std::vector<Mat3> out(p.size());
#pragma omp parallel for schedule(static) if (p.size() >= kParallelMin)
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double r = p.radius[i];
        out[i] = particle_moment(sim, i);
        out[i] *= 1.0 / (4.0 / 3.0 * kPi * r * r * r);
    }
    return out;
}

double von_mises(const Mat3& s) {
    const auto& m = s.m;
    const double a = m[0][0] - m[1][1], b = m[1][1] - m[2][2], c = m[2][2] - m[0][0];
    const double shear = m[0][1] * m[0][1] + m[1][2] * m[1][2] + m[0][2] * m[0][2];
    return std::sqrt(0.5 * (a * a + b * b + c * c) + 3.0 * shear);
}

}  // namespace sdem
