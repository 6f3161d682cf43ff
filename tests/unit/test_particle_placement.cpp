// Particles of a particle file against the walls, each other and the periodic box
// (io/particle_placement.hpp): the grid search finds exactly the pairs a brute-force search finds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "sinterdem/core/error.hpp"
#include "sinterdem/io/particle_placement.hpp"

namespace sdem {
namespace {

ParticleRecord particle(std::int64_t id, Vec3 x, double r) {
    ParticleRecord p;
    p.id = id;
    p.material = std::string("m");  // assigning the literal trips a false -Wrestrict of GCC 12
    p.position = x;
    p.radius = r;
    p.line = static_cast<int>(id) + 2;  // a header row, then one row per particle
    return p;
}

Case particles_case(std::vector<ParticleRecord> records) {
    Case c;
    c.path = "case.toml";
    c.particles.file = "p.csv";
    c.particles.records = std::move(records);
    return c;
}

// The message of the InputError, or "" when the placement is accepted.
std::string placement_error(const Case& c) {
    try {
        check_particle_placement(c);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

Vec3 min_image(Vec3 d, const Case& c) {
    for (int k = 0; k < 3; ++k)
        if (c.domain.present && c.domain.periodic[k]) {
            const double len = c.domain.max[k] - c.domain.min[k];
            d[k] -= len * std::round(d[k] / len);
        }
    return d;
}

// The pair the check must name, by brute force: overlap above kMaxInitialOverlap of the smaller
// radius; the pair whose later row comes first, then the earlier row. {-1, -1}: none.
std::pair<int, int> worst_pair(const Case& c) {
    const auto& r = c.particles.records;
    std::pair<int, int> best{-1, -1};
    for (std::size_t j = 0; j < r.size(); ++j)
        for (std::size_t i = 0; i < j; ++i) {
            const double overlap =
                r[i].radius + r[j].radius - norm(min_image(r[j].position - r[i].position, c));
            if (overlap > kMaxInitialOverlap * std::min(r[i].radius, r[j].radius)) {
                if (best.first < 0) best = {static_cast<int>(j), static_cast<int>(i)};
                break;  // later j cannot come first; smaller i already found
            }
        }
    return best;
}

TEST(ParticlePlacement, PairOverlapThreshold) {
    // Two spheres of 1e-5 m: overlap 0.4 r is accepted, 0.6 r is not.
    EXPECT_EQ(
        placement_error(particles_case({particle(0, {0, 0, 0}, 1e-5), particle(1, {1.6e-5, 0, 0}, 1e-5)})),
        "");
    const std::string e =
        placement_error(particles_case({particle(0, {0, 0, 0}, 1e-5), particle(1, {1.4e-5, 0, 0}, 1e-5)}));
    EXPECT_EQ(
        e.rfind("p.csv:3: particle 1 overlaps particle 0 (line 2) by 6e-06 m, 0.6 of the smaller radius", 0),
        0u)
        << e;
    EXPECT_NE(e.find("at most 0.5 of the smaller radius"), std::string::npos) << e;
    // A small sphere against a large one: measured against the smaller radius.
    EXPECT_EQ(
        placement_error(particles_case({particle(0, {0, 0, 0}, 1e-4), particle(1, {1.06e-4, 0, 0}, 1e-5)})),
        "");
    EXPECT_NE(
        placement_error(particles_case({particle(0, {0, 0, 0}, 1e-4), particle(1, {1.04e-4, 0, 0}, 1e-5)})),
        "");
    // A repeated row under another id.
    EXPECT_NE(placement_error(particles_case({particle(0, {1, 2, 3}, 1e-5), particle(1, {1, 2, 3}, 1e-5)}))
                  .find("particle 1 overlaps particle 0"),
              std::string::npos);
}

TEST(ParticlePlacement, Walls) {
    Case c = particles_case({particle(0, {0, 0, 2e-5}, 1e-5), particle(1, {5e-5, 0, 2e-5}, 1e-5)});
    WallConfig floor;
    floor.name = "floor";
    floor.normal = {0, 0, 1};
    WallConfig die;
    die.name = "die";
    die.type = WallConfig::Type::Cylinder;
    die.axis = {0, 0, 1};
    die.radius = 1e-4;
    c.walls = {floor, die};
    c.key_lines["wall[0]"] = 30;
    EXPECT_EQ(placement_error(c), "");

    Case behind = c;
    behind.particles.records[1].position.z = -1e-6;
    std::string e = placement_error(behind);
    EXPECT_EQ(
        e.rfind(
            "p.csv:3: particle 1 at [5e-05, 0, -1e-06] lies outside the plane wall 'floor' (case.toml:30)",
            0),
        0u)
        << e;
    Case outside = c;
    outside.particles.records[0].position.y = 1.01e-4;
    e = placement_error(outside);
    EXPECT_EQ(e.rfind("p.csv:2: particle 0", 0), 0u) << e;
    EXPECT_NE(e.find("outside the cylinder wall 'die' (case.toml)"), std::string::npos) << e;

    Case deep = c;
    deep.particles.records[0].position.z = 4e-6;  // 0.6 r into the floor
    e = placement_error(deep);
    EXPECT_NE(e.find("particle 0 overlaps the wall 'floor' (case.toml:30) by 6e-06 m, 0.6 of its radius"),
              std::string::npos)
        << e;
    deep.particles.records[0].position.z = 5e-6;  // 0.5 r: accepted
    EXPECT_EQ(placement_error(deep), "");
    deep.particles.records[1].position.x = 9.4e-5;  // 0.4 r into the die: accepted
    EXPECT_EQ(placement_error(deep), "");
    deep.particles.records[1].position.x = 9.6e-5;
    EXPECT_NE(placement_error(deep).find("overlaps the wall 'die'"), std::string::npos);
}

TEST(ParticlePlacement, PeriodicBox) {
    Case c = particles_case(
        {particle(0, {0.5e-5, 5e-4, 5e-4}, 1e-5), particle(1, {1e-3 - 0.5e-5, 5e-4, 5e-4}, 1e-5)});
    c.domain.present = true;
    c.domain.min = {0, 0, 0};
    c.domain.max = {1e-3, 1e-3, 1e-3};
    c.key_lines["domain.max"] = 12;
    EXPECT_EQ(placement_error(c), "");  // not periodic: 1e-3 m apart
    c.domain.periodic = {true, false, false};
    EXPECT_NE(placement_error(c).find("particle 1 overlaps particle 0 (line 2) by 1e-05 m"),
              std::string::npos);
    // Positions outside the box are wrapped first.
    c.particles.records[1].position.x = -0.5e-5 - 2e-3;
    EXPECT_NE(placement_error(c).find("particle 1 overlaps particle 0"), std::string::npos);
    // A box no longer than twice the largest diameter.
    c.particles.records = {particle(0, {1e-4, 5e-4, 5e-4}, 2.5e-4)};
    const std::string e = placement_error(c);
    EXPECT_EQ(e.rfind("case.toml:12: key 'domain.max': the periodic length along x is 0.001 m", 0), 0u) << e;
    c.particles.records[0].radius = 2.4e-4;
    EXPECT_EQ(placement_error(c), "");
}

// Random polydisperse packings (radius ratio 20) with one particle moved onto another by a chosen
// overlap: the grid search names the pair brute force names, in free space and periodic boxes.
TEST(ParticlePlacement, GridAgreesWithBruteForce) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int rejected = 0, accepted = 0;
    for (int trial = 0; trial < 40; ++trial) {
        Case c = particles_case({});
        const double edge = 1e-3;
        if (trial % 2 == 1) {
            c.domain.present = true;
            c.domain.max = {edge, edge, edge};
            c.domain.periodic = {trial % 4 == 1, true, trial % 8 == 3};
        }
        std::vector<ParticleRecord>& r = c.particles.records;
        while (r.size() < 300) {
            const double radius = 2e-6 * std::pow(20.0, std::pow(u(rng), 3.0));  // mostly small
            const Vec3 x{edge * u(rng), edge * u(rng), edge * u(rng)};
            bool clear = true;
            for (const auto& p : r) clear = clear && norm(min_image(x - p.position, c)) > p.radius + radius;
            if (clear) r.push_back(particle(static_cast<std::int64_t>(r.size()), x, radius));
        }
        // Move a random particle next to another with overlap f of the smaller radius.
        const double f = std::vector<double>{0.2, 0.45, 0.55, 0.9, 1.7}[static_cast<std::size_t>(trial) % 5];
        const std::size_t a = static_cast<std::size_t>(u(rng) * 300),
                          b = (a + 1 + static_cast<std::size_t>(u(rng) * 299)) % 300;
        const double gap = r[a].radius + r[b].radius - f * std::min(r[a].radius, r[b].radius);
        const double phi = 2 * 3.14159265358979 * u(rng), ct = 2 * u(rng) - 1, st = std::sqrt(1 - ct * ct);
        r[b].position = r[a].position + gap * Vec3{st * std::cos(phi), st * std::sin(phi), ct};

        const auto [late, early] = worst_pair(c);
        const std::string e = placement_error(c);
        SCOPED_TRACE(fmt::format("trial {}, f = {}", trial, f));
        if (late < 0) {
            EXPECT_EQ(e, "");
            ++accepted;
        } else {
            EXPECT_EQ(e.rfind(fmt::format("p.csv:{}: particle {} overlaps particle {} (line {})", late + 2,
                                          late, early, early + 2),
                              0),
                      0u)
                << e;
            ++rejected;
        }
    }
    EXPECT_GT(accepted, 5);
    EXPECT_GT(rejected, 5);
}

}  // namespace
}  // namespace sdem
