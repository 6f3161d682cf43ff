// Macroscopic stress (paper Nosewicz et al. 2020, Eq. 13, 17, 18; tension positive), force
// balance of the whole system, the stress of a static packing under a pressure-controlled punch,
// and thread-count independence of the dynamics.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/parallel.hpp"
#include "sinterdem/engine/frictional_sweep.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "support/every_isa.hpp"
#include "support/rig.hpp"

namespace {

using sdem::Vec3;

constexpr double kRadius = 1e-4;  // mean particle radius [m]

// NiAl powder (paper Table 1) in a rigid die. The cylinder has its own material so that its
// friction can be chosen apart from the punch and floor.
sdem::Case die_case(double friction, double wall_friction, double cylinder_friction, double restitution) {
    sdem::Case c = rig::base_case();
    c.materials.push_back(rig::material("NiAl", 5900.0, 183e9, 0.34));
    c.materials.push_back(rig::rigid_material("punch"));
    c.materials.push_back(rig::rigid_material("die"));
    c.interactions.push_back(rig::restitution("NiAl", "NiAl", restitution, friction));
    c.interactions.push_back(rig::restitution("NiAl", "punch", restitution, wall_friction));
    c.interactions.push_back(rig::restitution("NiAl", "die", restitution, cylinder_friction));
    return c;
}

void add_die_walls(sdem::Case& c, double die_radius, double height) {
    c.walls.push_back(rig::cylinder("die", "die", {0, 0, 0}, {0, 0, 1}, die_radius));
    c.walls.push_back(rig::plane("floor", "punch", {0, 0, 0}, {0, 0, 1}));
    c.walls.push_back(rig::plane("punch", "punch", {0, 0, height}, {0, 0, -1}));
}

// Random sequential placement of n spheres (radii uniform in [1 - spread, 1 + spread] kRadius)
// inside the region accepted by inside(x, r); two centres are at least `closeness` (ri + rj)
// apart: < 1 gives overlapping packings, >= 1 non-overlapping ones. Velocities random of size v0.
template <class Inside, class Sample>
void place_particles(sdem::Case& c, std::mt19937_64& rng, int n, double spread, double closeness, double v0,
                     Inside&& inside, Sample&& sample) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<Vec3> xs;
    std::vector<double> rs;
    long attempts = 0;
    while (static_cast<int>(xs.size()) < n) {
        if (++attempts > 2000000) throw std::runtime_error("place_particles: region too full");
        const double r = kRadius * (1.0 - spread + 2.0 * spread * unit(rng));
        const Vec3 x = sample(rng);
        if (!inside(x, r)) continue;
        bool free = true;
        for (std::size_t k = 0; k < xs.size() && free; ++k) {
            const double d = closeness * (r + rs[k]);
            free = sdem::norm2(x - xs[k]) >= d * d;
        }
        if (!free) continue;
        xs.push_back(x);
        rs.push_back(r);
    }
    for (int k = 0; k < n; ++k) {
        const Vec3 v{v0 * (2.0 * unit(rng) - 1.0), v0 * (2.0 * unit(rng) - 1.0),
                     v0 * (2.0 * unit(rng) - 1.0)};
        const double w0 = v0 / kRadius;
        const Vec3 w{w0 * (2.0 * unit(rng) - 1.0), w0 * (2.0 * unit(rng) - 1.0),
                     w0 * (2.0 * unit(rng) - 1.0)};
        c.particles.records.push_back(rig::particle(k + 1, "NiAl", xs[k], rs[k], v, w));
    }
}

// Particles in the die of radius R and height H; the packing overlaps the walls too when
// closeness < 1 (centres down to closeness * r from a wall).
void fill_die(sdem::Case& c, std::mt19937_64& rng, int n, double die_radius, double height, double spread,
              double closeness, double v0) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    place_particles(
        c, rng, n, spread, closeness, v0,
        [&](const Vec3& x, double r) {
            return std::hypot(x.x, x.y) <= die_radius - closeness * r && x.z >= closeness * r &&
                   x.z <= height - closeness * r;
        },
        [&](std::mt19937_64& g) {
            return Vec3{die_radius * (2.0 * unit(g) - 1.0), die_radius * (2.0 * unit(g) - 1.0),
                        height * unit(g)};
        });
}

// Largest |component| of a tensor, the scale of the round-off comparisons.
double max_abs(const sdem::Mat3& a) {
    double m = 0.0;
    for (const auto& row : a.m)
        for (double v : row) m = std::max(m, std::abs(v));
    return m;
}

double max_abs_difference(const sdem::Mat3& a, const sdem::Mat3& b) {
    double m = 0.0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(a.m[r][c] - b.m[r][c]));
    return m;
}

// Counts of touching pairs and wall contacts (a test on an empty contact set proves nothing).
int touching_pairs(const sdem::Simulation& sim) {
    int n = 0;
    for (auto t : sim.pair_contacts().touching) n += t;
    return n;
}
int wall_contacts(const sdem::Simulation& sim) {
    int n = 0;
    for (auto t : sim.wall_contacts().touching) n += t;
    return n;
}

// Overlapping, moving packing: normal and tangential forces (spring history after a few steps).
void shake(sdem::Simulation& sim, int steps) {
    const double dt = sim.critical_time_step();
    for (int k = 0; k < steps; ++k) sim.advance(dt);
}

// --- a. Eq. 17 = Eq. 18 -------------------------------------------------------------------------

// Eq. 17 sum_p V_p sigma_p / V with Eq. 13 sigma_p = (1/V_p) sum_c s_c (x) F_c, against Eq. 18
// sum_c L_c (x) F_c / V: equal to round-off because s_i - s_j = L_c for every pair.
void expect_eq17_equals_eq18(const sdem::Simulation& sim) {
    const sdem::Mat3 s17 = sdem::rve_stress_from_particles(sim);
    const sdem::Mat3 s18 = sdem::rve_stress_from_contacts(sim).total;
    const double scale = max_abs(s18);
    ASSERT_GT(scale, 0.0);
    const double rel = max_abs_difference(s17, s18) / scale;
    std::printf("    Eq.17 vs Eq.18: max |diff| / max |sigma| = %.3e (max |sigma| = %.4g Pa)\n", rel, scale);
    EXPECT_LE(rel, 1e-12);
    // The same from the per-particle stresses of Eq. 13: sum_p V_p sigma_p / V.
    const std::vector<sdem::Mat3> sp = sdem::particle_stresses(sim);
    sdem::Mat3 s13;
    for (std::size_t i = 0; i < sp.size(); ++i) {
        const double r = sim.particles().radius[i];
        sdem::Mat3 m = sp[i];
        m *= 4.0 / 3.0 * sdem::kPi * r * r * r / sim.rve_volume();
        s13 += m;
    }
    EXPECT_LE(max_abs_difference(s13, s18) / scale, 1e-12);
    // A compressed packing has a compressive mean stress (tension positive).
    EXPECT_LT(s18.trace(), 0.0);
}

TEST(RveStress, Eq17EqualsEq18InDie) {
    std::mt19937_64 rng(21);
    sdem::Case c = die_case(0.3, 0.2, 0.1, 0.5);
    const double die_radius = 6 * kRadius, height = 12 * kRadius;
    // Centres down to 0.88 (ri + rj) apart: overlaps up to 12 % of the radii sum, density ~0.45.
    fill_die(c, rng, 130, die_radius, height, 0.25, 0.88, 0.05);
    add_die_walls(c, die_radius, height);
    sdem::Simulation sim(c);
    shake(sim, 5);
    std::printf("    %d touching pairs, %d wall contacts\n", touching_pairs(sim), wall_contacts(sim));
    ASSERT_GT(touching_pairs(sim), 100);
    ASSERT_GT(wall_contacts(sim), 20);
    expect_eq17_equals_eq18(sim);
}

TEST(RveStress, Eq17EqualsEq18InPeriodicBox) {
    std::mt19937_64 rng(22);
    sdem::Case c = die_case(0.3, 0.0, 0.0, 0.5);
    const double len = 10 * kRadius;
    c.domain.present = true;
    c.domain.min = {0, 0, 0};
    c.domain.max = {len, len, len};
    c.domain.periodic = {true, true, true};
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    // Positions are drawn in the box; overlaps across the periodic boundary are checked through
    // the minimum image so the packing is overlapping but not absurdly so.
    std::vector<Vec3> xs;
    std::vector<double> rs;
    long attempts = 0;
    while (xs.size() < 100) {
        ASSERT_LT(++attempts, 2000000) << "box too full";
        const double r = kRadius * (0.75 + 0.5 * unit(rng));
        const Vec3 x{len * unit(rng), len * unit(rng), len * unit(rng)};
        bool free = true;
        for (std::size_t k = 0; k < xs.size() && free; ++k) {
            Vec3 d = x - xs[k];
            for (int a = 0; a < 3; ++a) d[a] -= len * std::round(d[a] / len);
            const double m = 0.88 * (r + rs[k]);
            free = sdem::norm2(d) >= m * m;
        }
        if (!free) continue;
        xs.push_back(x);
        rs.push_back(r);
    }
    for (std::size_t k = 0; k < xs.size(); ++k) {
        const Vec3 v{0.05 * (2 * unit(rng) - 1), 0.05 * (2 * unit(rng) - 1), 0.05 * (2 * unit(rng) - 1)};
        c.particles.records.push_back(
            rig::particle(static_cast<std::int64_t>(k + 1), "NiAl", xs[k], rs[k], v));
    }
    sdem::Simulation sim(c);
    shake(sim, 5);
    std::printf("    %d touching pairs\n", touching_pairs(sim));
    ASSERT_GT(touching_pairs(sim), 50);
    // Some contacts must cross the boundary, or the images were not exercised.
    int across = 0;
    const auto& pl = sim.pairs();
    for (std::size_t k = 0; k < pl.size(); ++k)
        if (sim.pair_contacts().touching[k] && pl.image[k] != sdem::kNoShift) ++across;
    ASSERT_GT(across, 10);
    EXPECT_DOUBLE_EQ(sim.rve_volume(), len * len * len);
    expect_eq17_equals_eq18(sim);
}

// --- b. Newton's third law ------------------------------------------------------------------------

// Without gravity, sum_p F_p + sum_w F_w = 0: every contact force appears once on each side
// (particle–particle: +F on i, -F on j; particle–wall: F on the particle, -F in the wall reaction).
void expect_forces_balance(const sdem::Simulation& sim) {
    Vec3 total{};
    double scale = 0.0;
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) total += p.f[i];
    for (const auto& w : sim.walls()) total += w.force;
    const auto& pc = sim.pair_contacts();
    for (std::size_t k = 0; k < pc.touching.size(); ++k)
        if (pc.touching[k]) scale += sdem::norm(pc.force[k]);
    const auto& wc = sim.wall_contacts();
    for (std::size_t k = 0; k < wc.touching.size(); ++k)
        if (wc.touching[k]) scale += sdem::norm(wc.force[k]);
    ASSERT_GT(scale, 0.0);
    const double rel = sdem::norm(total) / scale;
    std::printf("    |sum F| / sum |F_contact| = %.3e (sum |F_contact| = %.4g N)\n", rel, scale);
    EXPECT_LE(rel, 1e-13);
}

TEST(ForceBalance, ParticlesPlusWallsSumToZeroInDie) {
    std::mt19937_64 rng(31);
    sdem::Case c = die_case(0.4, 0.3, 0.3, 0.4);
    const double die_radius = 6 * kRadius, height = 12 * kRadius;
    fill_die(c, rng, 130, die_radius, height, 0.25, 0.88, 0.2);
    add_die_walls(c, die_radius, height);
    sdem::Simulation sim(c);
    for (int round = 0; round < 3; ++round) {
        shake(sim, 5);
        std::printf("    %d touching pairs, %d wall contacts\n", touching_pairs(sim), wall_contacts(sim));
        ASSERT_GT(touching_pairs(sim), 50);
        ASSERT_GT(wall_contacts(sim), 10);
        expect_forces_balance(sim);
    }
}

TEST(ForceBalance, ParticlesPlusWallsSumToZeroInPeriodicSlab) {
    // Periodic along x and y, floor and lid along z.
    std::mt19937_64 rng(32);
    sdem::Case c = die_case(0.4, 0.3, 0.0, 0.4);
    const double len = 10 * kRadius, height = 10 * kRadius;
    c.domain.present = true;
    c.domain.min = {0, 0, 0};
    c.domain.max = {len, len, height};
    c.domain.periodic = {true, true, false};
    c.walls.push_back(rig::plane("floor", "punch", {0, 0, 0}, {0, 0, 1}));
    c.walls.push_back(rig::plane("lid", "punch", {0, 0, height}, {0, 0, -1}));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    place_particles(
        c, rng, 100, 0.25, 0.88, 0.2,
        [&](const Vec3& x, double r) { return x.z >= 0.88 * r && x.z <= height - 0.88 * r; },
        [&](std::mt19937_64& g) {
            return Vec3{len * unit(g), len * unit(g), height * unit(g)};
        });
    sdem::Simulation sim(c);
    for (int round = 0; round < 3; ++round) {
        shake(sim, 5);
        std::printf("    %d touching pairs, %d wall contacts\n", touching_pairs(sim), wall_contacts(sim));
        ASSERT_GT(touching_pairs(sim), 40);
        ASSERT_GT(wall_contacts(sim), 3);
        expect_forces_balance(sim);
    }
}

// --- c. Static packing under a pressure-controlled punch -----------------------------------------

// Sum of the elastic energies 2/5 F_e u of all contacts: the scale against which kinetic energy
// is "negligible".
double elastic_energy(const sdem::Simulation& sim) {
    const auto& p = sim.particles();
    const auto& pl = sim.pairs();
    const auto& pc = sim.pair_contacts();
    double e = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
            if (!pc.touching[k]) continue;
            const std::uint32_t j = pl.partner[k];
            const double dist = sdem::norm(p.x[j] + sim.image_shifts()[pl.image[k]] - p.x[i]);
            e += 0.4 * pc.normal_elastic[k] * (p.radius[i] + p.radius[j] - dist);
        }
    const auto& wc = sim.wall_contacts();
    const std::size_t nw = sim.walls().size();
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t w = 0; w < nw; ++w) {
            const std::size_t c = i * nw + w;
            if (wc.touching[c]) e += 0.4 * wc.normal_elastic[c] * (p.radius[i] - wc.lever[c]);
        }
    return e;
}

const sdem::Wall& wall_named(const sdem::Simulation& sim, const std::string& name) {
    for (const auto& w : sim.walls())
        if (w.name == name) return w;
    throw std::runtime_error("no wall " + name);
}

// Face-centred cubic lattice points (nearest-neighbour distance d) inside the die, centres at
// least r_max from every wall, slightly jittered: a dense start, so the punch travel is short.
void fill_die_fcc(sdem::Case& c, std::mt19937_64& rng, double die_radius, double height, double r_min,
                  double r_max) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double d = 2.0 * r_max * 1.002, a = d * std::sqrt(2.0), jitter = 0.02 * r_max;
    const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    const int m = static_cast<int>(std::ceil(die_radius / a)) + 1;
    std::int64_t id = 0;
    for (int iz = 0; iz * a < height; ++iz)
        for (int iy = -m; iy <= m; ++iy)
            for (int ix = -m; ix <= m; ++ix)
                for (const Vec3& b : basis) {
                    Vec3 x{(ix + b.x) * a, (iy + b.y) * a, r_max * 1.01 + (iz + b.z) * a};
                    for (int k = 0; k < 3; ++k) x[k] += jitter * (2.0 * unit(rng) - 1.0);
                    if (std::hypot(x.x, x.y) > die_radius - 1.01 * r_max) continue;
                    if (x.z > height - 1.01 * r_max) continue;
                    const double r = r_min + (r_max - r_min) * unit(rng);
                    c.particles.records.push_back(rig::particle(++id, "NiAl", x, r));
                }
}

// Measures of rest. Rattlers (particles with fewer than 4 contacts, not part of the load-bearing
// skeleton) are counted apart: a particle without contacts keeps its spin exactly (no rolling or
// twisting resistance acts on it), and one caged by a few contacts bounces for a long time; neither
// loads the packing.
struct RestMeasures {
    double skeleton_kinetic = 0.0;  // KE (translation + rotation) of particles with >= 4 contacts [J]
    double rattler_kinetic = 0.0;   // KE of the others [J]
    double unbalanced = 0.0;        // sum_p |F_p| / sum_c |F_c|, skeleton particles only
    int rattlers = 0;
};

RestMeasures rest_measures(const sdem::Simulation& sim) {
    const auto& p = sim.particles();
    const auto& pl = sim.pairs();
    const auto& pc = sim.pair_contacts();
    const auto& wc = sim.wall_contacts();
    const std::size_t nw = sim.walls().size();
    std::vector<int> contacts(p.size(), 0);
    std::vector<double> load(p.size(), 0.0);
    for (std::size_t k = 0; k < pl.size(); ++k)
        if (pc.touching[k]) {
            ++contacts[pl.owner[k]];
            ++contacts[pl.partner[k]];
            load[pl.owner[k]] += sdem::norm(pc.force[k]);
            load[pl.partner[k]] += sdem::norm(pc.force[k]);
        }
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t w = 0; w < nw; ++w)
            if (wc.touching[i * nw + w]) {
                ++contacts[i];
                load[i] += sdem::norm(wc.force[i * nw + w]);
            }
    RestMeasures m;
    double unbalanced = 0.0, total = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double ke =
            0.5 * sdem::norm2(p.v[i]) / p.inv_mass[i] + 0.5 * sdem::norm2(p.w[i]) / p.inv_inertia[i];
        if (contacts[i] >= 4) {
            m.skeleton_kinetic += ke;
            unbalanced += sdem::norm(p.f[i]);
            total += load[i];
        } else {
            m.rattler_kinetic += ke;
            ++m.rattlers;
        }
    }
    m.unbalanced = total > 0.0 ? unbalanced / total : 1.0;
    return m;
}

// In static equilibrium without body forces, Eq. 18 reduces to the wall contacts:
//   V sigma = sum_walls x_c (x) F_c.
// With a frictionless cylinder only the floor (z = z0, +N) and the punch (z = z1, -N) carry z
// forces, so sigma_zz = -N (z1 - z0) / (A (z1 - z0)) = -N / A = -p, and the floor reaction is
// N = p A, A = pi R^2 the die cross-section.
TEST(StaticPacking, RveStressEqualsPunchPressure) {
    const auto t0 = std::chrono::steady_clock::now();
    // A couple of hundred particles: one thread is faster than the parallel overhead, and the
    // test must not depend on a loaded machine's scheduling.
    const int saved_threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const double p = 5e6;  // Pa
    const double die_radius = 6 * kRadius, height0 = 30 * kRadius;
    std::mt19937_64 rng(41);
    // Interparticle and punch/floor friction; the cylinder is frictionless (see above).
    sdem::Case c = die_case(0.3, 0.3, 0.0, 0.3);
    c.simulation.mass_scaling = 100.0;
    // The default time_step_safety (0.2): larger factors do not settle with this much damping.
    c.simulation.time_step_safety = 0.2;
    fill_die_fcc(c, rng, die_radius, height0, 0.85 * kRadius, 1.1 * kRadius);
    add_die_walls(c, die_radius, height0);
    // Stage 0 closes the die at a fixed speed, 3e-3 radii per step (the pressure servo alone moves
    // at most kServoMaxStep radii per step); stage 1 holds the punch at p.
    const double dt0 = sdem::Simulation(c).critical_time_step();
    c.stages.clear();
    sdem::StageConfig approach = rig::stage("approach", 1.0);
    sdem::WallControl closing;
    closing.mode = sdem::WallControl::Mode::Velocity;
    closing.velocity = {0, 0, -3e-3 * kRadius / dt0};
    approach.walls["punch"] = closing;
    c.stages.push_back(approach);
    sdem::StageConfig hold = rig::stage("hold", 1.0);
    sdem::WallControl pressure;
    pressure.mode = sdem::WallControl::Mode::Pressure;
    pressure.pressure_start = pressure.pressure_end = p;
    hold.walls["punch"] = pressure;
    c.stages.push_back(hold);

    sdem::Simulation sim(c);
    const double area = sdem::kPi * die_radius * die_radius;
    const double target = p * area;
    EXPECT_NEAR(sim.wall_pressure_area(wall_named(sim, "punch")), area, 1e-12 * area);

    // Approach until the punch has carried a third of the target force for 200 steps in a row
    // (a single impact on the top layer is not yet a jammed packing).
    double dt = dt0;
    std::uint64_t steps = 0, loaded_steps = 0;
    while (loaded_steps < 200 && steps < 100000) {
        if (steps % 250 == 0) dt = sim.critical_time_step();
        sim.advance(dt);
        ++steps;
        loaded_steps = wall_named(sim, "punch").normal_force >= target / 3.0 ? loaded_steps + 1 : 0;
    }
    ASSERT_LT(steps, 100000u) << "the punch never loaded the packing";
    const std::uint64_t approach_steps = steps;
    sim.begin_stage(1, sim.time());

    // Hold until the punch and the floor both carry p A and the skeleton is at rest: its kinetic
    // energy below 1e-4 of the stored elastic energy, its unbalanced force below 1e-4 of the contact
    // forces.
    double punch_err = 1.0, floor_err = 1.0, ke_ratio = 1.0;
    RestMeasures rest;
    const std::uint64_t max_steps = 60000;
    while (steps < max_steps) {
        // The contacts stiffen as the load rises: keep the step below the critical one.
        dt = sim.critical_time_step();
        for (int k = 0; k < 250; ++k) sim.advance(dt);
        steps += 250;
        punch_err = wall_named(sim, "punch").normal_force / target - 1.0;
        floor_err = wall_named(sim, "floor").normal_force / target - 1.0;
        rest = rest_measures(sim);
        ke_ratio = rest.skeleton_kinetic / elastic_energy(sim);
        if (std::abs(punch_err) < 1e-3 && std::abs(floor_err) < 1e-3 && ke_ratio < 1e-4 &&
            rest.unbalanced < 1e-4)
            break;
    }
    const sdem::Mat3 s = sdem::rve_stress_from_contacts(sim).total.symmetric();
    omp_set_num_threads(saved_threads);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("    %zu particles, %d rattlers; approach %llu steps, total %llu steps, %.2f s\n",
                sim.particles().size(), rest.rattlers, static_cast<unsigned long long>(approach_steps),
                static_cast<unsigned long long>(steps), secs);
    std::printf(
        "    punch %+.2e, floor %+.2e; skeleton KE/E_el %.2e, rattler KE/E_el %.2e, unbalanced %.2e\n",
        punch_err, floor_err, ke_ratio, rest.rattler_kinetic / elastic_energy(sim), rest.unbalanced);
    std::printf("    sigma_zz = %.6g Pa (-p = %.6g Pa), rel. error %+.2e; sigma_xx %.4g, sigma_yy %.4g\n",
                s.m[2][2], -p, s.m[2][2] / -p - 1.0, s.m[0][0], s.m[1][1]);
    ASSERT_GT(touching_pairs(sim), 300);
    EXPECT_LT(ke_ratio, 1e-4) << "the skeleton is not at rest after " << steps << " steps";
    EXPECT_LT(rest.unbalanced, 1e-4) << "the skeleton is not in equilibrium after " << steps << " steps";
    EXPECT_NEAR(s.m[2][2] / -p, 1.0, 0.01);
    EXPECT_NEAR(wall_named(sim, "floor").normal_force / area / p, 1.0, 0.01);
    EXPECT_NEAR(wall_named(sim, "punch").normal_force / area / p, 1.0, 0.01);
}

// --- d. Determinism ---------------------------------------------------------------------------

struct Snapshot {
    std::vector<std::int64_t> id;
    std::vector<Vec3> x, v, w, f, t;
    std::vector<Vec3> wall_force;
    std::uint64_t builds = 0;
    int contacts = 0;
};

// A dynamic, frictional, partly periodic case: particles thrown at each other between planes,
// periodic along x, under gravity, slightly overlapping at the start so contacts form at once.
// Enough motion for many neighbour rebuilds (re-ordering, history carried over).
sdem::Case determinism_case() {
    std::mt19937_64 rng(51);
    sdem::Case c = die_case(0.4, 0.3, 0.0, 0.5);
    c.simulation.gravity = {0, 0, -9.81};
    c.simulation.mass_scaling = 10.0;
    const double lx = 30 * kRadius, ly = 16 * kRadius, lz = 16 * kRadius;
    c.domain.present = true;
    c.domain.min = {0, 0, 0};
    c.domain.max = {lx, ly, lz};
    c.domain.periodic = {true, false, false};
    c.walls.push_back(rig::plane("floor", "punch", {0, 0, 0}, {0, 0, 1}));
    c.walls.push_back(rig::plane("lid", "punch", {0, 0, lz}, {0, 0, -1}));
    c.walls.push_back(rig::plane("front", "punch", {0, 0, 0}, {0, 1, 0}));
    c.walls.push_back(rig::plane("back", "punch", {0, ly, 0}, {0, -1, 0}));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    place_particles(
        c, rng, 500, 0.3, 0.97, 2.0,
        [&](const Vec3& x, double r) { return x.y >= r && x.y <= ly - r && x.z >= r && x.z <= lz - r; },
        [&](std::mt19937_64& g) {
            return Vec3{lx * unit(g), ly * unit(g), lz * unit(g)};
        });
    return c;
}

Snapshot snapshot_of(const sdem::Simulation& sim) {
    Snapshot s;
    const auto& p = sim.particles();
    // By id: storage order is an implementation detail that must not matter.
    std::vector<std::int64_t> ids(p.id.begin(), p.id.end());
    std::sort(ids.begin(), ids.end());
    for (std::int64_t id : ids) {
        const auto i = static_cast<std::size_t>(sim.index_of(id));
        s.id.push_back(id);
        s.x.push_back(p.x[i]);
        s.v.push_back(p.v[i]);
        s.w.push_back(p.w[i]);
        s.f.push_back(p.f[i]);
        s.t.push_back(p.t[i]);
    }
    for (const auto& w : sim.walls()) s.wall_force.push_back(w.force);
    s.builds = sim.neighbor_builds();
    s.contacts = sim.contact_count();
    return s;
}

Snapshot run_determinism_case(int threads, int steps, double dt) {
    omp_set_num_threads(threads);
    sdem::Simulation sim(determinism_case());
    for (int k = 0; k < steps; ++k) sim.advance(dt);
    return snapshot_of(sim);
}

bool bit_equal(const Vec3& a, const Vec3& b) {
    return std::memcmp(&a, &b, sizeof(Vec3)) == 0;
}

// The force loops write per-pair slots and reduce in a fixed order, and every global sum is blocked
// with a fixed block size, so results must be bit-identical for any thread count.
TEST(Determinism, OneAndTwoThreadsGiveBitIdenticalResults) {
    const int saved = omp_get_max_threads();
    const double dt = [] {
        sdem::Simulation probe(determinism_case());
        return probe.critical_time_step();
    }();
    const int steps = 400;
    const auto t0 = std::chrono::steady_clock::now();
    const Snapshot one = run_determinism_case(1, steps, dt);
    const auto t1 = std::chrono::steady_clock::now();
    const Snapshot two = run_determinism_case(2, steps, dt);
    const auto t2 = std::chrono::steady_clock::now();
    omp_set_num_threads(saved);
    std::printf("    1 thread %.2f s, 2 threads %.2f s\n", std::chrono::duration<double>(t1 - t0).count(),
                std::chrono::duration<double>(t2 - t1).count());

    std::printf("    %d steps, %llu neighbour builds, %d contacts at the end\n", steps,
                static_cast<unsigned long long>(one.builds), one.contacts);
    ASSERT_GT(one.builds, 2u) << "no re-ordering happened: the test would not exercise it";
    ASSERT_GT(one.contacts, 30);
    EXPECT_EQ(one.builds, two.builds);
    EXPECT_EQ(one.contacts, two.contacts);
    ASSERT_EQ(one.id, two.id);
    int differing = 0;
    for (std::size_t k = 0; k < one.id.size(); ++k) {
        const bool same = bit_equal(one.x[k], two.x[k]) && bit_equal(one.v[k], two.v[k]) &&
                          bit_equal(one.w[k], two.w[k]) && bit_equal(one.f[k], two.f[k]) &&
                          bit_equal(one.t[k], two.t[k]);
        if (!same && ++differing <= 5)
            ADD_FAILURE() << "particle id " << one.id[k] << " differs: x " << one.x[k].x - two.x[k].x << " f "
                          << one.f[k].x - two.f[k].x;
    }
    EXPECT_EQ(differing, 0);
    ASSERT_EQ(one.wall_force.size(), two.wall_force.size());
    for (std::size_t w = 0; w < one.wall_force.size(); ++w)
        EXPECT_TRUE(bit_equal(one.wall_force[w], two.wall_force[w])) << "wall " << w;
}

// A fully periodic, overlapping, moving lattice of m^3 spheres, large enough for the parallel force
// pass (kParallelMin particles, several blocks of pairs) and with pairs across every periodic
// boundary.
sdem::Case periodic_lattice_case(int m) {
    std::mt19937_64 rng(61);
    sdem::Case c = die_case(0.4, 0.3, 0.0, 0.5);
    // Spacing 2 r0 with radii 0.96-1.04 r0: about half the nearest neighbours overlap, and the gaps of
    // the others spread over 0-8 % of r0, so with a small skin the moving lattice needs rebuilds.
    const double spacing = 2.0 * kRadius, len = m * spacing;
    c.simulation.neighbor_skin = 0.003 * kRadius;
    c.domain.present = true;
    c.domain.min = {0, 0, 0};
    c.domain.max = {len, len, len};
    c.domain.periodic = {true, true, true};
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::int64_t id = 0;
    for (int iz = 0; iz < m; ++iz)
        for (int iy = 0; iy < m; ++iy)
            for (int ix = 0; ix < m; ++ix) {
                Vec3 x{(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing};
                for (int k = 0; k < 3; ++k) x[k] += 0.02 * kRadius * (2.0 * unit(rng) - 1.0);
                const Vec3 v =
                    5.0 * Vec3{2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0};
                const Vec3 w = (1.0 / kRadius) * Vec3{2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0, 0.0};
                c.particles.records.push_back(
                    rig::particle(++id, "NiAl", x, kRadius * (0.96 + 0.08 * unit(rng)), v, w));
            }
    return c;
}

// Every particle's force is the sum of its pair forces (+F where it is i, -F where it is j), however
// the force pass adds them up: checked against that sum taken afresh from the pair slots.
void expect_particle_forces_are_pair_sums(const sdem::Simulation& sim) {
    const auto& p = sim.particles();
    const auto& pl = sim.pairs();
    const auto& pc = sim.pair_contacts();
    std::vector<Vec3> ref(p.size());
    std::vector<double> scale(p.size(), 0.0);
    for (std::size_t k = 0; k < pl.size(); ++k) {
        if (!pc.touching[k]) continue;
        ref[pl.owner[k]] += pc.force[k];
        ref[pl.partner[k]] -= pc.force[k];
        scale[pl.owner[k]] += sdem::norm(pc.force[k]);
        scale[pl.partner[k]] += sdem::norm(pc.force[k]);
    }
    double worst = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (scale[i] > 0.0) worst = std::max(worst, sdem::norm(p.f[i] - ref[i]) / scale[i]);
    std::printf("    max |F_i - sum of its pair forces| / sum |F| = %.3e\n", worst);
    EXPECT_LE(worst, 1e-14);
}

TEST(ForcePass, ParticleForcesAreTheirPairSumsAcrossPeriodicBoundaries) {
    for (const int m : {14, 15}) {
        sdem::Simulation sim(periodic_lattice_case(m));
        shake(sim, 10);
        const auto& pl = sim.pairs();
        // Pairs whose partner is a periodic image (across a boundary; image 0 is no shift).
        std::size_t across = 0;
        for (std::size_t k = 0; k < pl.size(); ++k)
            across += pl.image[k] != 0 && sim.pair_contacts().touching[k];
        std::printf("    %d^3 particles, %zu touching pairs across a periodic boundary, %d touching pairs\n",
                    m, across, touching_pairs(sim));
        ASSERT_GT(across, 20u);
        expect_particle_forces_are_pair_sums(sim);
        expect_forces_balance(sim);
    }
}

// Two spheres touching across the periodic z boundary, then flying apart: once the pair lets go
// neither sphere may keep any of its last force until the next rebuild, so momentum stays what it
// was.
TEST(ForcePass, APeriodicPairThatLetsGoLeavesNoForceBehind) {
    // Elastic (e = 1): with damping the force is clipped to exactly zero before the spheres part.
    sdem::Case c = die_case(0.4, 0.3, 0.0, 1.0);
    const double len = 12 * kRadius;
    c.simulation.neighbor_skin = 0.5 * kRadius;  // no rebuild while they separate
    c.domain.present = true;
    c.domain.min = {0, 0, 0};
    c.domain.max = {len, len, len};
    c.domain.periodic = {true, true, true};
    const double gap = 0.99 * kRadius, v0 = 0.5;
    c.particles.records.push_back(
        rig::particle(1, "NiAl", {0.5 * len, 0.5 * len, gap}, kRadius, {0.1, 0, v0}, {}));
    c.particles.records.push_back(
        rig::particle(2, "NiAl", {0.5 * len, 0.5 * len, len - gap}, kRadius, {0, 0.2, -v0}, {}));
    sdem::Simulation sim(c);
    const double dt = 0.02 * sim.critical_time_step();
    sim.advance(dt);
    ASSERT_EQ(sim.pairs().size(), 1u);
    ASSERT_NE(sim.pairs().image[0], 0u);
    ASSERT_EQ(touching_pairs(sim), 1);
    const auto momentum = [&] {
        const auto& p = sim.particles();
        return p.mass[0] * p.v[0] + p.mass[1] * p.v[1];
    };
    const Vec3 p0 = momentum();
    const std::uint64_t builds = sim.neighbor_builds();
    int steps = 0;
    while (touching_pairs(sim) == 1 && steps < 100000) {
        sim.advance(dt);
        ++steps;
    }
    ASSERT_EQ(touching_pairs(sim), 0) << "still touching after " << steps << " steps";
    for (int k = 0; k < 10; ++k) sim.advance(dt);
    ASSERT_EQ(sim.neighbor_builds(), builds);
    ASSERT_EQ(sim.pairs().size(), 1u);
    const auto& p = sim.particles();
    EXPECT_EQ(sdem::norm(p.f[0]), 0.0);
    EXPECT_EQ(sdem::norm(p.f[1]), 0.0);
    EXPECT_EQ(sdem::norm(p.t[0]), 0.0);
    EXPECT_EQ(sdem::norm(p.t[1]), 0.0);
    const double scale = p.mass[0] * v0;
    EXPECT_LE(sdem::norm(momentum() - p0), 1e-12 * scale);
}

Snapshot run_lattice_case(int m, int threads, int steps) {
    omp_set_num_threads(threads);
    sdem::Simulation sim(periodic_lattice_case(m));
    const double dt = sim.critical_time_step();
    for (int k = 0; k < steps; ++k) sim.advance(dt);
    return snapshot_of(sim);
}

// The parallel force pass (layers shared among the threads, odd layers waiting for the even ones)
// gives the same bits as one thread, for an odd and an even number of layers.
TEST(Determinism, LayerSweepIsBitIdenticalForOneTwoAndThreeThreads) {
    const int saved = omp_get_max_threads();
    for (const int m : {14, 15}) {
        const Snapshot one = run_lattice_case(m, 1, 100);
        ASSERT_GE(one.id.size(), sdem::kParallelMin);
        std::printf("    %d^3 particles, 100 steps, %llu neighbour builds\n", m,
                    static_cast<unsigned long long>(one.builds));
        ASSERT_GT(one.builds, 1u) << "no rebuild: the test would not exercise the re-ordering";
        for (const int threads : {2, 3}) {
            const Snapshot other = run_lattice_case(m, threads, 100);
            ASSERT_EQ(one.id, other.id);
            EXPECT_EQ(one.builds, other.builds);
            EXPECT_EQ(one.contacts, other.contacts);
            int differing = 0;
            for (std::size_t k = 0; k < one.id.size(); ++k)
                if (!(bit_equal(one.x[k], other.x[k]) && bit_equal(one.v[k], other.v[k]) &&
                      bit_equal(one.w[k], other.w[k]) && bit_equal(one.f[k], other.f[k]) &&
                      bit_equal(one.t[k], other.t[k])))
                    ++differing;
            EXPECT_EQ(differing, 0) << m << "^3 particles, " << threads << " threads";
        }
    }
    omp_set_num_threads(saved);
}

// The force pass and pair-list build of each wider instruction set (simd/isa.hpp) against the base
// path every processor has: for AVX-512 the vector sweep of frictional layers
// (frictional_sweep.hpp), the AVX-512 batched law and candidate test; for AVX2 the pair-by-pair
// path with the AVX2 batched law. The same bits after 300 steps with rebuilds, on one and two
// threads, for a periodic lattice of one material (the batch's parameters filled once) and of two
// (filled per contact), and for spheres thrown about between walls under gravity, whose pairs
// part and touch again between builds (a history that should have been dropped would show). The
// pair contacts are compared too: touching flags, forces, histories and elastic forces.
using ForcePassOnEveryIsa = EveryIsa;
TEST_P(ForcePassOnEveryIsa, EqualsTheBasePathToTheBit) {
    EXPECT_EQ(sdem::frictional_sweep_available(), GetParam() == sdem::simd::Isa::avx512);
    struct Run {
        Snapshot state;
        std::vector<std::uint8_t> touching;
        std::vector<Vec3> force, tangential;
        std::vector<double> elastic;
    };
    const auto run = [](const sdem::Case& c, sdem::simd::Isa isa) {
        const sdem::simd::ScopedIsa use(isa);
        sdem::Simulation sim(c);
        const double dt = sim.critical_time_step();
        for (int k = 0; k < 300; ++k) sim.advance(dt);
        const auto& pc = sim.pair_contacts();
        Run r{snapshot_of(sim), pc.touching, {}, {}, {}};
        for (std::size_t k = 0; k < pc.touching.size(); ++k) {
            if (!pc.touching[k]) continue;
            r.force.push_back(pc.force[k]);
            r.tangential.push_back(pc.tangential[k]);
            r.elastic.push_back(pc.normal_elastic[k]);
        }
        return r;
    };
    const int saved = omp_get_max_threads();
    for (const char* name : {"lattice, one material", "lattice, two materials", "thrown between walls"}) {
        sdem::Case c = name[0] == 't' ? determinism_case() : periodic_lattice_case(14);
        c.simulation.neighbor_skin = 0.05 * kRadius;  // fewer builds: more partings between them
        if (std::string(name).find("two") != std::string::npos) {
            c.materials.push_back(rig::material("Al2O3", 3950.0, 380e9, 0.25));
            for (const char* other : {"NiAl", "Al2O3", "punch", "die"})
                c.interactions.push_back(rig::restitution("Al2O3", other, 0.3, 0.2));
            for (std::size_t k = 0; k < c.particles.records.size(); k += 3)
                c.particles.records[k].material = "Al2O3";
        }
        for (const int threads : {1, 2}) {
            omp_set_num_threads(threads);
            const Run vec = run(c, GetParam()), ref = run(c, sdem::simd::Isa::base);
            ASSERT_GT(ref.state.builds, 1u);
            ASSERT_GT(ref.force.size(), 50u);
            std::printf("    %s, %d thread(s): %zu touching pairs, %llu builds\n", name, threads,
                        ref.force.size(), static_cast<unsigned long long>(ref.state.builds));
            EXPECT_EQ(vec.state.builds, ref.state.builds);
            ASSERT_EQ(vec.touching, ref.touching);
            int differing = 0;
            for (std::size_t k = 0; k < ref.state.id.size(); ++k)
                if (!(bit_equal(vec.state.x[k], ref.state.x[k]) &&
                      bit_equal(vec.state.v[k], ref.state.v[k]) &&
                      bit_equal(vec.state.w[k], ref.state.w[k]) &&
                      bit_equal(vec.state.f[k], ref.state.f[k]) && bit_equal(vec.state.t[k], ref.state.t[k])))
                    ++differing;
            EXPECT_EQ(differing, 0) << name << ": particles";
            differing = 0;
            for (std::size_t k = 0; k < ref.force.size(); ++k)
                if (!(bit_equal(vec.force[k], ref.force[k]) &&
                      bit_equal(vec.tangential[k], ref.tangential[k]) &&
                      std::bit_cast<std::uint64_t>(vec.elastic[k]) ==
                          std::bit_cast<std::uint64_t>(ref.elastic[k])))
                    ++differing;
            EXPECT_EQ(differing, 0) << name << ": pair contacts";
        }
    }
    omp_set_num_threads(saved);
}
INSTANTIATE_TEST_SUITE_P(Isa, ForcePassOnEveryIsa,
                         ::testing::Values(sdem::simd::Isa::avx2, sdem::simd::Isa::avx512), isa_test_name);

}  // namespace
