#include "sinterdem/driver/guards.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "sinterdem/core/constants.hpp"
#include "sinterdem/engine/simulation.hpp"

namespace sdem {

PlausibilityState measure_plausibility(const Simulation& sim) {
    PlausibilityState s;
    const Particles& p = sim.particles();
    const PairList& pl = sim.pairs();
    const PairContacts& pc = sim.pair_contacts();
    const auto shifts = sim.image_shifts();
    const std::size_t n = p.size();
    double lens = 0.0, caps = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
            if (!pc.touching[k]) continue;
            const std::uint32_t j = pl.partner[k];
            const double ri = p.radius[i], rj = p.radius[j];
            const double d = norm(p.x[j] + shifts[pl.image[k]] - p.x[i]);
            const double u = ri + rj - d;
            if (!(u > 0.0)) continue;  // a bond in tension
            const double small = std::min(ri, rj);
            // One sphere inside the other: the lens is the smaller sphere.
            lens +=
                d <= std::abs(ri - rj)
                    ? 4.0 / 3.0 * kPi * small * small * small
                    : kPi * u * u * (d * d + 2.0 * d * (ri + rj) - 3.0 * (ri - rj) * (ri - rj)) / (12.0 * d);
            const double f = u / small;
            const std::int64_t a = std::min(p.id[i], p.id[j]), b = std::max(p.id[i], p.id[j]);
            if (f > s.max_pair_overlap || (f == s.max_pair_overlap && s.pair_i >= 0 && a < s.pair_i)) {
                s.max_pair_overlap = f;
                s.pair_i = a;
                s.pair_j = b;
            }
        }
    const WallContacts& wc = sim.wall_contacts();
    const auto& walls = sim.walls();
    const std::size_t nw = walls.size();
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t w = 0; w < nw; ++w) {
            const std::size_t c = i * nw + w;
            if (!wc.touching[c]) continue;
            const double r = p.radius[i];
            const double u = std::min(r - wc.lever[c], 2.0 * r);
            if (!(u > 0.0)) continue;
            caps += kPi * u * u * (3.0 * r - u) / 3.0;
            const double f = u / r;
            if (f > s.max_wall_overlap ||
                (f == s.max_wall_overlap && s.wall_particle >= 0 && p.id[i] < s.wall_particle)) {
                s.max_wall_overlap = f;
                s.wall_particle = p.id[i];
                s.wall = walls[w].name;
            }
        }
    const double v = sim.rve_volume();
    s.relative_density = sim.solid_volume() / v;
    s.overlap_margin = (lens + caps) / v;
    return s;
}

std::string implausibility(const Simulation& sim, const PlausibilityState& s) {
    const std::string when = fmt::format("at t = {} s (step {})", sim.time(), sim.steps());
    const char* advice =
        "the load, a temperature or a material parameter is far off (a pressure in Pa typed for "
        "MPa? a thermal expansion coefficient's sign?), or the step is unstable";
    if (!(s.max_pair_overlap <= kMaxPairOverlap))
        return fmt::format(
            "implausible state {}: particles {} and {} overlap by {:.3g} of the smaller radius (limit {}: no "
            "sintering neck or elastic contact gets there); {}",
            when, s.pair_i, s.pair_j, s.max_pair_overlap, kMaxPairOverlap, advice);
    if (!(s.max_wall_overlap <= kMaxWallOverlap))
        return fmt::format(
            "implausible state {}: particle {} overlaps wall '{}' by {:.3g} of its radius (limit {}, as at "
            "the "
            "start: a wall contact is elastic only); {}",
            when, s.wall_particle, s.wall, s.max_wall_overlap, kMaxWallOverlap, advice);
    const double limit = 1.0 + s.overlap_margin + kDensityTolerance;
    if (!(s.relative_density <= limit))
        return fmt::format(
            "implausible state {}: the relative density is {:.4g}, above 1 + {:.3g} (the volume the overlaps "
            "count "
            "twice) + {}: the particles fill more than the RVE; {}",
            when, s.relative_density, s.overlap_margin, kDensityTolerance, advice);
    return {};
}

std::vector<WallTarget> wall_targets(const Simulation& sim) {
    std::vector<WallTarget> out;
    const Case& c = sim.config();
    for (const Wall& w : sim.walls()) {
        if (w.control.mode != WallControl::Mode::Pressure) continue;
        WallTarget t;
        t.wall = w.name;
        const double area = sim.wall_pressure_area(w);
        t.pressure = area > 0.0 ? w.normal_force / area : 0.0;
        t.target = sim.wall_pressure_target(w);
        t.scale = std::max(
            {std::abs(t.target), std::abs(w.control.pressure_start), std::abs(w.control.pressure_end)});
        if (t.scale == 0.0)
            for (const StageConfig& st : c.stages) {
                const auto it = st.walls.find(w.name);
                if (it == st.walls.end() || it->second.mode != WallControl::Mode::Pressure) continue;
                t.scale = std::max(
                    {t.scale, std::abs(it->second.pressure_start), std::abs(it->second.pressure_end)});
            }
        const double miss = std::abs(t.pressure - t.target);
        t.off = t.scale > 0.0 && miss > kWallTargetTolerance * t.scale;
        t.far = t.scale > 0.0 && miss > kWallTargetFailure * t.scale;
        out.push_back(t);
    }
    return out;
}

}  // namespace sdem
