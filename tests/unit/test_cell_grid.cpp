// Linked-cell grid and Verlet pair list (neighbor/cell_grid.hpp) against a brute-force O(N^2)
// search over all periodic images: the list must hold exactly the pairs (i < j, image) with
// |x_j + shift - x_i| < r_i + r_j + skin, for open boxes, periodic boxes on 1–3 axes, and periodic
// axes only one or two cells long (where several offsets reach the same cell).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "sinterdem/core/box.hpp"
#include "sinterdem/neighbor/cell_grid.hpp"

namespace {

using sdem::Vec3;

struct Specimen {
    sdem::PeriodicBox box;
    std::vector<Vec3> x;
    std::vector<double> radius;
};

// Polydisperse radii in [0.5, 1.5] r0; positions uniform in [lo, hi) on every axis (wrapped into
// the box on periodic axes, left as drawn on open ones).
Specimen random_specimen(std::uint64_t seed, std::size_t n, const Vec3& lo, const Vec3& hi,
                         std::array<bool, 3> periodic, double r0) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Specimen s;
    s.box.lo = lo;
    s.box.hi = hi;
    s.box.periodic = periodic;
    for (std::size_t i = 0; i < n; ++i) {
        Vec3 p;
        for (int k = 0; k < 3; ++k) p[k] = lo[k] + unit(rng) * (hi[k] - lo[k]);
        s.box.wrap(p);
        s.x.push_back(p);
        s.radius.push_back(r0 * (0.5 + unit(rng)));
    }
    return s;
}

template <class T>
std::vector<T> permuted(const std::vector<T>& a, const std::vector<std::uint32_t>& order) {
    std::vector<T> b(a.size());
    for (std::size_t k = 0; k < order.size(); ++k) b[k] = a[order[k]];
    return b;
}

using PairKey = std::tuple<std::uint32_t, std::uint32_t, std::uint8_t>;

// Every (i < j, image) with the same distance test as the library (same expression, so the
// comparison is exact even for pairs right at the cut-off).
std::set<PairKey> brute_force_pairs(const sdem::PeriodicBox& box, const std::vector<Vec3>& x,
                                    const std::vector<double>& r, double skin) {
    const auto shifts = box.shifts();
    std::set<PairKey> out;
    const int ax = box.periodic[0] ? 1 : 0, ay = box.periodic[1] ? 1 : 0, az = box.periodic[2] ? 1 : 0;
    for (std::uint32_t i = 0; i < x.size(); ++i)
        for (std::uint32_t j = i + 1; j < x.size(); ++j) {
            const double cut = r[i] + r[j] + skin, cut2 = cut * cut;
            // An image whose x (or y) distance alone reaches the cut is skipped: |d|^2 >= d_x^2.
            for (int sx = -ax; sx <= ax; ++sx) {
                const double dx = x[j].x + shifts[sdem::image_code(sx, 0, 0)].x - x[i].x;
                if (dx * dx >= cut2) continue;
                for (int sy = -ay; sy <= ay; ++sy) {
                    const double dy = x[j].y + shifts[sdem::image_code(0, sy, 0)].y - x[i].y;
                    if (dy * dy >= cut2) continue;
                    for (int sz = -az; sz <= az; ++sz) {
                        const std::uint8_t image = sdem::image_code(sx, sy, sz);
                        const Vec3 d = x[j] + shifts[image] - x[i];
                        if (sdem::norm2(d) < cut2) out.insert({i, j, image});
                    }
                }
            }
        }
    return out;
}

struct Scenario {
    std::string name;
    std::size_t n;
    Vec3 lo, hi;
    std::array<bool, 3> periodic;
    double r0, skin;
    // Expected number of cells along each periodic axis (0: not checked).
    std::array<int, 3> periodic_dims{0, 0, 0};
};

// The whole pipeline as the engine uses it: make_grid, sort_by_cell, permute, build_pair_list.
void check_scenario(const Scenario& sc, std::uint64_t seed) {
    SCOPED_TRACE(sc.name);
    Specimen s = random_specimen(seed, sc.n, sc.lo, sc.hi, sc.periodic, sc.r0);
    const double max_r = *std::max_element(s.radius.begin(), s.radius.end());
    sdem::CellGrid grid = sdem::make_grid(s.box, s.x, 2.0 * max_r + sc.skin);
    for (int k = 0; k < 3; ++k)
        if (sc.periodic_dims[k] > 0) {
            ASSERT_EQ(grid.dims[k], sc.periodic_dims[k]) << "axis " << k;
        }

    const std::vector<std::uint32_t> order = sdem::sort_by_cell(grid, s.x);

    // order is a permutation of 0..n-1.
    ASSERT_EQ(order.size(), sc.n);
    std::vector<std::uint32_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (std::uint32_t k = 0; k < sc.n; ++k) ASSERT_EQ(sorted[k], k);

    const std::vector<Vec3> x = permuted(s.x, order);
    const std::vector<double> r = permuted(s.radius, order);

    // Every cell is a contiguous range of the sorted order, and the sort is stable.
    ASSERT_EQ(grid.cell_start.size(), grid.cell_count() + 1);
    EXPECT_EQ(grid.cell_start.front(), 0u);
    EXPECT_EQ(grid.cell_start.back(), sc.n);
    for (std::size_t c = 0; c < grid.cell_count(); ++c) {
        ASSERT_LE(grid.cell_start[c], grid.cell_start[c + 1]);
        for (std::uint32_t k = grid.cell_start[c]; k < grid.cell_start[c + 1]; ++k) {
            EXPECT_EQ(grid.index(grid.coords(x[k])), c) << "sorted particle " << k;
            if (k > grid.cell_start[c]) {
                EXPECT_LT(order[k - 1], order[k]) << "stability in cell " << c;
            }
        }
    }

    sdem::PairList pl;
    sdem::build_pair_list(grid, s.box, x, r, sc.skin, pl);

    // Layout of the half list: begin is a prefix sum, the owner of every pair is its i, j > i.
    ASSERT_EQ(pl.begin.size(), sc.n + 1);
    EXPECT_EQ(pl.begin.front(), 0u);
    EXPECT_EQ(pl.begin.back(), pl.size());
    ASSERT_EQ(pl.owner.size(), pl.size());
    ASSERT_EQ(pl.image.size(), pl.size());
    std::set<PairKey> listed;
    for (std::uint32_t i = 0; i < sc.n; ++i) {
        ASSERT_LE(pl.begin[i], pl.begin[i + 1]);
        for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
            EXPECT_EQ(pl.owner[k], i);
            EXPECT_GT(pl.partner[k], i);
            EXPECT_LT(pl.partner[k], sc.n);
            const bool fresh = listed.insert({i, pl.partner[k], pl.image[k]}).second;
            EXPECT_TRUE(fresh) << "pair (" << i << ", " << pl.partner[k] << ", image " << int(pl.image[k])
                               << ") listed twice";
        }
    }

    const std::set<PairKey> expected = brute_force_pairs(s.box, x, r, sc.skin);
    EXPECT_GT(expected.size(), sc.n / 40) << "too few pairs to be a meaningful test";
    std::vector<PairKey> missing, extra;
    std::set_difference(expected.begin(), expected.end(), listed.begin(), listed.end(),
                        std::back_inserter(missing));
    std::set_difference(listed.begin(), listed.end(), expected.begin(), expected.end(),
                        std::back_inserter(extra));
    EXPECT_TRUE(missing.empty()) << missing.size() << " pairs missing, e.g. (" << std::get<0>(missing.front())
                                 << ", " << std::get<1>(missing.front()) << ", image "
                                 << int(std::get<2>(missing.front())) << ")";
    EXPECT_TRUE(extra.empty()) << extra.size() << " pairs too many";
    EXPECT_EQ(listed.size(), pl.size());

    // Transpose: for every particle, the pairs where it is the partner, each pair exactly once,
    // in increasing pair order.
    EXPECT_TRUE(pl.as_partner.empty()) << "the transpose is made on demand";
    sdem::transpose_pair_list(pl);
    ASSERT_EQ(pl.as_partner_begin.size(), sc.n + 1);
    ASSERT_EQ(pl.as_partner.size(), pl.size());
    EXPECT_EQ(pl.as_partner_begin.front(), 0u);
    EXPECT_EQ(pl.as_partner_begin.back(), pl.size());
    std::vector<int> seen(pl.size(), 0);
    for (std::uint32_t p = 0; p < sc.n; ++p) {
        ASSERT_LE(pl.as_partner_begin[p], pl.as_partner_begin[p + 1]);
        for (std::uint32_t s2 = pl.as_partner_begin[p]; s2 < pl.as_partner_begin[p + 1]; ++s2) {
            const std::uint32_t k = pl.as_partner[s2];
            ASSERT_LT(k, pl.size());
            EXPECT_EQ(pl.partner[k], p);
            ++seen[k];
            if (s2 > pl.as_partner_begin[p]) {
                EXPECT_LT(pl.as_partner[s2 - 1], k);
            }
        }
    }
    for (std::size_t k = 0; k < pl.size(); ++k) EXPECT_EQ(seen[k], 1) << "pair " << k;

    // Contribution lists (the force pass adds a particle's contacts in their order): each pair once
    // at its owner (side 0) and once at its partner (side 1), every list in increasing order of the
    // other particle's id (here its index), then image.
    const std::vector<std::int64_t> ids = [&] {
        std::vector<std::int64_t> id(sc.n);
        for (std::size_t i = 0; i < sc.n; ++i) id[i] = static_cast<std::int64_t>(i);
        return id;
    }();
    sdem::list_contributions(pl, ids);
    ASSERT_EQ(pl.contribution_begin.size(), sc.n + 1);
    EXPECT_EQ(pl.contribution_begin.back(), 2 * pl.size());
    std::vector<int> entries(2 * pl.size(), 0);
    for (std::uint32_t p = 0; p < sc.n; ++p)
        for (std::uint32_t e = pl.contribution_begin[p]; e < pl.contribution_begin[p + 1]; ++e) {
            const std::uint32_t c = pl.contribution[e], k = c >> 1;
            ASSERT_LT(k, pl.size());
            EXPECT_EQ((c & 1u) ? pl.partner[k] : pl.owner[k], p);
            ++entries[c];
            if (e > pl.contribution_begin[p]) {
                const std::uint32_t b = pl.contribution[e - 1];
                const auto other = [&](std::uint32_t q) {
                    return (q & 1u) ? pl.owner[q >> 1] : pl.partner[q >> 1];
                };
                EXPECT_TRUE(other(b) < other(c) || (other(b) == other(c) && pl.image[b >> 1] <= pl.image[k]))
                    << "particle " << p;
            }
        }
    for (std::size_t c = 0; c < entries.size(); ++c) EXPECT_EQ(entries[c], 1) << "entry " << c;
}

const double kR0 = 1e-4;  // 100 um mean-ish radius; max radius 1.5 r0, cut-off 3 r0 + skin

TEST(CellGrid, PairListEqualsBruteForceOpenBox) {
    check_scenario({"open", 800, {0, 0, 0}, {3e-3, 2e-3, 2.5e-3}, {false, false, false}, kR0, 0.3 * kR0}, 1);
}

TEST(CellGrid, PairListEqualsBruteForcePeriodicOneAxis) {
    check_scenario(
        {"periodic x", 800, {-1e-3, 0, 0}, {2e-3, 2e-3, 2e-3}, {true, false, false}, kR0, 0.2 * kR0}, 2);
    check_scenario({"periodic z", 800, {0, 0, 0}, {2e-3, 2e-3, 3e-3}, {false, false, true}, kR0, 0.2 * kR0},
                   3);
}

TEST(CellGrid, PairListEqualsBruteForcePeriodicTwoAxes) {
    check_scenario({"periodic xy", 800, {0, 0, 0}, {2.5e-3, 2e-3, 2e-3}, {true, true, false}, kR0, 0.2 * kR0},
                   4);
}

TEST(CellGrid, PairListEqualsBruteForcePeriodicThreeAxes) {
    check_scenario(
        {"periodic xyz", 1000, {0, 0, 0}, {2e-3, 2.2e-3, 2.4e-3}, {true, true, true}, kR0, 0.2 * kR0}, 5);
}

// Cut-off c = 3 r0 + skin = 3.2 r0 max: an axis of length 1.5 c has one cell, 2.5 c two cells.
// Then the neighbour offsets -1, 0, +1 wrap onto the same cell through different images.
TEST(CellGrid, PairListEqualsBruteForceOneAndTwoCellPeriodicAxes) {
    // Worst case of the cut-off: 2 * max radius + skin; max radius < 1.5 r0. Lengths are chosen well
    // inside the ranges so the cell counts do not depend on the drawn radii.
    const double skin = 0.2 * kR0;
    const double c = 3.0 * kR0 + skin;
    check_scenario(
        {"x one cell", 300, {0, 0, 0}, {1.3 * c, 2e-3, 2e-3}, {true, false, false}, kR0, skin, {1, 0, 0}}, 6);
    check_scenario(
        {"y two cells", 400, {0, 0, 0}, {2e-3, 2.3 * c, 2e-3}, {false, true, false}, kR0, skin, {0, 2, 0}},
        7);
    check_scenario({"xyz 1 x 2 x many",
                    400,
                    {0, 0, 0},
                    {1.3 * c, 2.3 * c, 3e-3},
                    {true, true, true},
                    kR0,
                    skin,
                    {1, 2, 0}},
                   8);
    check_scenario({"xyz 1 x 1 x 1",
                    60,
                    {0, 0, 0},
                    {1.2 * c, 1.4 * c, 1.3 * c},
                    {true, true, true},
                    kR0,
                    skin,
                    {1, 1, 1}},
                   9);
    check_scenario({"xyz 2 x 2 x 2",
                    150,
                    {0, 0, 0},
                    {2.2 * c, 2.4 * c, 2.1 * c},
                    {true, true, true},
                    kR0,
                    skin,
                    {2, 2, 2}},
                   10);
}

// A few particles spread over a large open region: make_grid grows its cells to bound the cell
// count; the list must still be complete.
TEST(CellGrid, PairListEqualsBruteForceSparseSystem) {
    // About 30 cut-offs per axis, 27000 cells of the minimum size for 2000 particles: above the cap.
    Scenario sc{"sparse", 2000, {0, 0, 0}, {1e-2, 1e-2, 1e-2}, {false, false, false}, kR0, 0.2 * kR0};
    const Specimen s = random_specimen(12, sc.n, sc.lo, sc.hi, sc.periodic, sc.r0);
    const double max_r = *std::max_element(s.radius.begin(), s.radius.end());
    const sdem::CellGrid grid = sdem::make_grid(s.box, s.x, 2.0 * max_r + sc.skin);
    EXPECT_GT(grid.cell_size[0], 2.0 * max_r + sc.skin);  // the cells did grow
    EXPECT_LE(grid.cell_count(), 4 * sc.n * 2);
    check_scenario(sc, 12);
}

// Dense, overlapping specimen (as during compaction): many pairs per particle.
TEST(CellGrid, PairListEqualsBruteForceDenseOverlapping) {
    check_scenario({"dense periodic x",
                    1500,
                    {0, 0, 0},
                    {1.2e-3, 1.2e-3, 1.2e-3},
                    {true, false, false},
                    kR0,
                    0.15 * kR0},
                   13);
}

// The rebuild test (pair_list_may_miss_contact) against brute force: after random motions (most
// particles slow, a few fast, all radii grown), whenever it says the list still holds, every pair
// that touches now must be in it. It must also keep the list in cases where the usual test (the
// largest displacement + growth beyond half the skin) would have rebuilt, or it gains nothing.
void check_rebuild_test(const Scenario& sc, std::uint64_t seed) {
    SCOPED_TRACE(sc.name);
    Specimen s = random_specimen(seed, sc.n, sc.lo, sc.hi, sc.periodic, sc.r0);
    const double max_r = *std::max_element(s.radius.begin(), s.radius.end());
    sdem::CellGrid grid = sdem::make_grid(s.box, s.x, 2.0 * max_r + sc.skin);
    const std::vector<std::uint32_t> order = sdem::sort_by_cell(grid, s.x);
    const std::vector<Vec3> x = permuted(s.x, order);
    const std::vector<double> r = permuted(s.radius, order);
    sdem::PairList pl;
    sdem::build_pair_list(grid, s.box, x, r, sc.skin, pl);
    std::set<PairKey> listed;
    for (std::uint32_t i = 0; i < sc.n; ++i)
        for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k)
            listed.insert({i, pl.partner[k], pl.image[k]});

    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto direction = [&] {
        Vec3 d{2 * unit(rng) - 1, 2 * unit(rng) - 1, 2 * unit(rng) - 1};
        return (1.0 / sdem::norm(d)) * d;
    };
    std::vector<double> scratch;
    // Pairs left out of the list with the smallest gaps: moving one of them shut must be noticed.
    const auto shifts = s.box.shifts();
    std::vector<std::tuple<double, std::uint32_t, std::uint32_t, std::uint8_t>> near_misses;
    for (const PairKey& key : brute_force_pairs(s.box, x, r, 1.5 * sc.skin))
        if (!listed.count(key)) {
            const auto [i, j, image] = key;
            near_misses.emplace_back(sdem::norm(x[j] + shifts[image] - x[i]) - r[i] - r[j], i, j, image);
        }
    std::sort(near_misses.begin(), near_misses.end());
    ASSERT_GE(near_misses.size(), 20u);
    int kept_beyond_usual = 0, rebuilt = 0, missed_when_kept = 0, closed_noticed = 0;
    const int trials = 40;
    for (int trial = 0; trial < trials; ++trial) {
        const double growth = 0.05 * sc.skin * unit(rng);
        std::vector<Vec3> now = x;
        for (auto& p : now) p += (0.1 * sc.skin * unit(rng)) * direction();
        // A few fast particles, some of them next to each other (the trial's first pick and its
        // nearest listed partners), moving up to 0.9 of the skin.
        const int fast = 1 + static_cast<int>(6 * unit(rng));
        double d_max = 0.0;
        for (int f = 0; f < fast; ++f) {
            const auto i = static_cast<std::uint32_t>(unit(rng) * static_cast<double>(sc.n)) %
                           static_cast<std::uint32_t>(sc.n);
            now[i] = x[i] + (0.9 * sc.skin * unit(rng)) * direction();
            if (f == 0 && pl.begin[i + 1] > pl.begin[i]) {
                const std::uint32_t j = pl.partner[pl.begin[i]];
                now[j] = x[j] + (0.6 * sc.skin * unit(rng)) * direction();
            }
        }
        // Every other trial shuts the gap of a left-out pair: particle i moves onto j.
        const bool shut = trial % 2 == 1;
        if (shut) {
            const auto [gap, i, j, image] = near_misses[static_cast<std::size_t>(trial / 2) % 20];
            const Vec3 toward = x[j] + shifts[image] - x[i];
            now[i] = x[i] + ((gap + 0.01 * sc.skin) / sdem::norm(toward)) * toward;
            now[j] = x[j];
        }
        for (std::size_t i = 0; i < sc.n; ++i) d_max = std::max(d_max, sdem::norm(now[i] - x[i]));
        const bool may_miss =
            sdem::pair_list_may_miss_contact(grid, s.box, x, r, now, growth, sc.skin, scratch);
        // Pairs touching now, with every radius grown by `growth`.
        const std::set<PairKey> touching = brute_force_pairs(s.box, now, r, 2.0 * growth);
        int missed = 0;
        for (const PairKey& key : touching) missed += listed.count(key) == 0;
        if (shut) {
            EXPECT_GT(missed, 0) << "trial " << trial << ": the shut pair does not touch";
            closed_noticed += may_miss;
        }
        if (may_miss) {
            ++rebuilt;
        } else {
            missed_when_kept += missed;
            kept_beyond_usual += d_max + growth > 0.5 * sc.skin;
        }
    }
    std::printf("    %s: rebuilt %d of %d (%d of %d shut gaps), kept %d beyond the usual test\n",
                sc.name.c_str(), rebuilt, trials, closed_noticed, trials / 2, kept_beyond_usual);
    EXPECT_EQ(missed_when_kept, 0) << "a touching pair is missing from a list the test kept";
    EXPECT_EQ(closed_noticed, trials / 2);
    EXPECT_GT(kept_beyond_usual, 0);
}

TEST(CellGrid, RebuildTestNeverKeepsAListThatMissesAContact) {
    check_rebuild_test(
        {"open", 900, {0, 0, 0}, {2.5e-3, 2.5e-3, 2.5e-3}, {false, false, false}, kR0, 0.3 * kR0}, 11);
    check_rebuild_test(
        {"periodic xyz", 900, {0, 0, 0}, {2.2e-3, 2.2e-3, 2.5e-3}, {true, true, true}, kR0, 0.3 * kR0}, 12);
    check_rebuild_test(
        {"periodic xy", 900, {0, 0, 0}, {2.2e-3, 2.2e-3, 2.5e-3}, {true, true, false}, kR0, 0.2 * kR0}, 13);
    // Enough particles for the test's threads (sdem::kParallelMin), at the same density.
    check_rebuild_test({"periodic xyz, threaded",
                        2500,
                        {0, 0, 0},
                        {3.1e-3, 3.1e-3, 3.5e-3},
                        {true, true, true},
                        kR0,
                        0.3 * kR0},
                       14);
}

}  // namespace
