#include "sinterdem/generate/specimen.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include <fmt/format.h>

#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/error.hpp"
#include "sinterdem/generate/compaction.hpp"
#include "sinterdem/generate/container.hpp"
#include "sinterdem/generate/insertion.hpp"
#include "sinterdem/generate/size_distribution.hpp"

namespace sdem {

using generation::box_container;
using generation::Container;
using generation::fail;
using generation::find_die;
using generation::Grain;
using generation::insert_grains;
using generation::slab_count;
using generation::sphere_volume;
using generation::unit_double;

namespace {

using Clock = std::chrono::steady_clock;

// Relative density of the random insertion: low enough that sequential insertion of a
// polydisperse mix, largest first, never jams (its limit is near 0.38 for equal spheres).
constexpr double kInsertionDensity = 0.30;

// Largest-remainder split of n particles in proportion to the weights (each phase >= 1).
std::vector<std::size_t> split_counts(std::size_t n, const std::vector<double>& weight) {
    const double total = std::accumulate(weight.begin(), weight.end(), 0.0);
    std::vector<std::size_t> count(weight.size());
    std::vector<std::pair<double, std::size_t>> rest;
    std::size_t used = 0;
    for (std::size_t k = 0; k < weight.size(); ++k) {
        const double exact = static_cast<double>(n) * weight[k] / total;
        count[k] = static_cast<std::size_t>(std::floor(exact));
        rest.push_back({exact - std::floor(exact), k});
        used += count[k];
    }
    std::stable_sort(rest.begin(), rest.end(), [](auto& a, auto& b) { return a.first > b.first; });
    for (std::size_t k = 0; used < n; ++k, ++used) ++count[rest[k % rest.size()].second];
    for (std::size_t k = 0; k < count.size(); ++k)
        if (count[k] == 0) {
            auto big = std::max_element(count.begin(), count.end());
            --*big;
            ++count[k];
        }
    return count;
}

}  // namespace

GeneratedSpecimen generate_specimen(const Case& c, bool verbose) {
    const auto start = Clock::now();
    auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
    if (!c.particles.generate) fail(c, "particles.generate", "the case has no [particles.generate] table");
    const GenerateConfig& gen = *c.particles.generate;
    const std::uint64_t seed = c.simulation.seed;

    // 1. Sizes.
    const std::size_t np = gen.phases.size();
    std::vector<SizeDistribution> dist;
    std::vector<std::string> phase_material;
    std::vector<double> weight;
    for (const auto& ph : gen.phases) {
        dist.emplace_back(ph.size);
        phase_material.push_back(ph.material);
        weight.push_back(ph.volume_fraction / dist.back().mean_particle_volume());
    }
    const std::size_t n = static_cast<std::size_t>(gen.count);
    const std::vector<std::size_t> counts = split_counts(n, weight);
    std::vector<Grain> grains;
    grains.reserve(n);
    for (std::size_t p = 0; p < np; ++p)
        for (double d : dist[p].sample(counts[p], derive_seed(seed, 100 + p)))
            grains.push_back({static_cast<int>(p), 0.5 * d, {}});
    // Ids in random order of phase and size.
    {
        std::mt19937_64 rng(derive_seed(seed, 1));
        for (std::size_t j = grains.size(); j > 1; --j) {
            const auto k =
                std::min(static_cast<std::size_t>(unit_double(rng) * static_cast<double>(j)), j - 1);
            std::swap(grains[j - 1], grains[k]);
        }
    }
    double solid = 0.0, r_max = 0.0;
    for (const Grain& gr : grains) {
        solid += sphere_volume(gr.radius);
        r_max = std::max(r_max, gr.radius);
    }

    // 2. Container.
    Container k;
    Case updated = c;
    if (gen.container == GenerateConfig::Container::Die) {
        auto die = find_die(c);
        if (!die)
            fail(c, "particles.generate.container",
                 "container \"die\" needs a cylinder wall and two plane walls across its axis: one "
                 "whose normal points along the axis (the lower punch or floor) and one whose normal "
                 "points against it (the upper punch)");
        k = *die;
        k.height = solid / (gen.relative_density * kPi * k.radius * k.radius);
        // The radius is the die's own (its key is named); the height follows from count, the
        // density and the radius, so a die too wide is fixed by more particles or a narrower die.
        if (k.radius < 2.0 * r_max)
            fail(c, fmt::format("wall[{}].radius", k.cylinder),
                 fmt::format("the die '{}' of radius {:.4g} m is narrower than the largest particle diameter "
                             "{:.4g} m; make the die wider (a radius of several particle diameters)",
                             c.walls[static_cast<std::size_t>(k.cylinder)].name, k.radius, 2.0 * r_max));
        if (k.height < 2.0 * r_max)
            fail(c, "particles.generate.count",
                 fmt::format(
                     "{} particles fill the die of radius {:.4g} m only to a height of {:.4g} m at relative "
                     "density {}, less than the largest particle diameter {:.4g} m; raise count or make the "
                     "die narrower",
                     n, k.radius, k.height, gen.relative_density, 2.0 * r_max));
        WallConfig& up = updated.walls[k.upper];
        up.point = up.point + (k.height - dot(up.point - k.origin, k.e[2])) * k.e[2];
    } else {
        if (!(c.domain.periodic[0] && c.domain.periodic[1] && c.domain.periodic[2]))
            fail(c, "domain.periodic",
                 "container \"box\" is the periodic domain: expected periodic = [true, true, true]");
        k = box_container(c);
        const double f = std::cbrt(solid / (gen.relative_density * k.volume()));
        k.length = f * k.length;
        updated.domain.max = updated.domain.min + k.length;
        const double shortest = std::min({k.length.x, k.length.y, k.length.z});
        if (shortest < 4.0 * r_max)
            fail(c, "particles.generate.count",
                 fmt::format("{} particles at relative density {} make a periodic box with a shortest "
                             "edge of {:.4g} m, less than twice the largest particle diameter {:.4g} m; "
                             "raise count",
                             n, gen.relative_density, shortest, 2.0 * r_max));
    }
    if (verbose)
        fmt::print(
            stderr, "generate: {} particles ({}), container {} of {:.4g} m^3\n", n,
            [&] {
                std::string s;
                for (std::size_t p = 0; p < np; ++p)
                    s += fmt::format("{}{} {}", p ? ", " : "", counts[p], phase_material[p]);
                return s;
            }(),
            k.die ? fmt::format("die R = {:.4g} m, H = {:.4g} m", k.radius, k.height) : std::string("box"),
            k.volume());

    // 3. Insertion, at a lower density if it ever jams.
    const int voxels = slab_count(n);
    double insertion_density = std::min(kInsertionDensity, 0.6 * gen.relative_density);
    double g0 = 1.0;
    for (int attempt = 0;; ++attempt) {
        g0 = std::cbrt(insertion_density / gen.relative_density);
        if (insert_grains(grains, k, g0, voxels, np,
                          derive_seed(seed, 2 + 1000 * static_cast<std::uint64_t>(attempt))))
            break;
        if (attempt >= 8) throw RuntimeFailure("specimen generation: the random insertion failed repeatedly");
        insertion_density *= 0.85;
    }
    const double t_insert = seconds();
    if (verbose)
        fmt::print(stderr, "generate: inserted at relative density {:.3f} in {:.1f} s\n", insertion_density,
                   t_insert);

    // 4-5. Compaction by growth, then relaxation.
    const generation::Compaction packed =
        generation::compact(c, k, grains, g0, phase_material, verbose, seconds);
    if (verbose) {
        fmt::print(stderr, "generate: compaction {} steps, relaxation {} steps, {} quenches{}, {:.1f} s\n",
                   packed.grow_steps, packed.relax_steps, packed.quenches,
                   packed.balanced ? "" : " (step limit reached before the forces balanced)",
                   seconds() - t_insert);
        if (packed.jammed)
            fmt::print(stderr,
                       "generate: warning: the packing jammed before reaching relative density {}: "
                       "overlaps of up to {:.2g} of the smaller radius remain and the specimen starts "
                       "prestressed; a lower relative_density (or a wider die) packs without them\n",
                       gen.relative_density, packed.max_overlap);
    }

    GeneratedSpecimen out;
    out.particles = packed.particles;
    updated.particles.records = out.particles;
    updated.particles.generate.reset();
    updated.particles.file.clear();
    out.updated_case = std::move(updated);

    out.quality = specimen_quality(out.particles, out.updated_case, &gen);
    out.quality["seed"] = seed;
    out.quality["generation"] = {{"seconds", seconds()},
                                 {"insertion_seconds", t_insert},
                                 {"insertion_relative_density", insertion_density},
                                 {"compaction_steps", packed.grow_steps},
                                 {"relaxation_steps", packed.relax_steps},
                                 {"forces_balanced", packed.balanced},
                                 {"jammed", packed.jammed},
                                 {"unbalanced_force_ratio", packed.unbalance},
                                 {"threads", omp_get_max_threads()}};
    if (verbose)
        fmt::print(stderr, "{}generate: done in {:.1f} s\n", quality_summary(out.quality), seconds());
    return out;
}

}  // namespace sdem
