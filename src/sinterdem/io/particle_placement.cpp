#include "sinterdem/io/particle_placement.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>

#include "sinterdem/core/box.hpp"
#include "sinterdem/core/error.hpp"

namespace sdem {

namespace {

struct CellKey {
    std::int64_t x = 0, y = 0, z = 0;
    bool operator==(const CellKey&) const = default;
    auto operator<=>(const CellKey&) const = default;
};

struct CellHash {
    std::size_t operator()(const CellKey& k) const {
        std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ull;
        h ^= static_cast<std::uint64_t>(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
        h ^= static_cast<std::uint64_t>(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
        return static_cast<std::size_t>(h);
    }
};

// Cell coordinate of an offset measured in cells. Far-away particles are clamped into the edge
// cells: the search then only costs more, distances are still exact.
std::int64_t cell_coord(double cells) {
    constexpr double kLimit = 1e15;
    const double f = std::floor(cells);
    if (!(f > -kLimit)) return static_cast<std::int64_t>(-kLimit);
    if (!(f < kLimit)) return static_cast<std::int64_t>(kLimit);
    return static_cast<std::int64_t>(f);
}

std::string vec_text(const Vec3& v) {
    return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", v.x, v.y, v.z);
}

class Placement {
  public:
    explicit Placement(const Case& c) : c_(c), r_(c.particles.records) {
        if (c.domain.present) {
            box_.lo = c.domain.min;
            box_.hi = c.domain.max;
            box_.periodic = c.domain.periodic;
        }
    }

    void check() {
        if (r_.empty()) return;
        periodic_lengths();
        walls();
        overlaps();
    }

  private:
    [[noreturn]] void fail_at(std::size_t i, const std::string& message) const {
        throw InputError(input_error_message(c_.particles.file, r_[i].line, "", message));
    }

    std::string wall_where(std::size_t w) const {
        const int line = c_.line_of(fmt::format("wall[{}]", w));
        return line > 0 ? fmt::format("{}:{}", c_.path, line) : c_.path;
    }

    // A pair closer than twice the largest diameter along a periodic axis could touch in two
    // images at once, which the minimum-image pair list cannot represent.
    void periodic_lengths() const {
        if (!c_.domain.present) return;
        double r_max = 0.0;
        for (const ParticleRecord& p : r_) r_max = std::max(r_max, p.radius);
        for (int k = 0; k < 3; ++k) {
            if (!box_.periodic[k]) continue;
            const double length = box_.length(k);
            if (!(length > 4.0 * r_max))
                throw InputError(input_error_message(
                    c_.path, c_.line_of("domain.max"), "domain.max",
                    fmt::format(
                        "the periodic length along {} is {:.6g} m, but the largest particle of '{}' has a "
                        "diameter of {:.6g} m; expected a periodic length greater than twice the largest "
                        "diameter",
                        "xyz"[k], length, c_.particles.file, 2.0 * r_max)));
        }
    }

    void walls() const {
        for (std::size_t i = 0; i < r_.size(); ++i) {
            const ParticleRecord& p = r_[i];
            for (std::size_t w = 0; w < c_.walls.size(); ++w) {
                const WallConfig& wall = c_.walls[w];
                const Vec3 rel = p.position - wall.point;
                double gap = 0.0;  // centre to wall surface, positive inside
                if (wall.type == WallConfig::Type::Plane) {
                    gap = dot(rel, wall.normal);
                    if (!(gap >= 0.0))
                        fail_at(i,
                                fmt::format(
                                    "particle {} at {} lies outside the plane wall '{}' ({}): its centre is "
                                    "{:.6g} m behind the plane through {} with normal {}; expected every "
                                    "particle on the side the normal points to",
                                    p.id, vec_text(p.position), wall.name, wall_where(w), -gap,
                                    vec_text(wall.point), vec_text(wall.normal)));
                } else {
                    const double rho = norm(rel - dot(rel, wall.axis) * wall.axis);
                    gap = wall.radius - rho;
                    if (!(gap >= 0.0))
                        fail_at(i,
                                fmt::format(
                                    "particle {} at {} lies outside the cylinder wall '{}' ({}): its centre "
                                    "is {:.6g} m from the axis, beyond the radius {:.6g} m; expected every "
                                    "particle inside the cylinder",
                                    p.id, vec_text(p.position), wall.name, wall_where(w), rho, wall.radius));
                }
                if (!(gap >= (1.0 - kMaxInitialOverlap) * p.radius))
                    fail_at(i,
                            fmt::format(
                                "particle {} overlaps the wall '{}' ({}) by {:.6g} m, {:.3g} of its radius "
                                "{:.6g} m; expected an initial overlap of at most {} of the radius",
                                p.id, wall.name, wall_where(w), p.radius - gap, (p.radius - gap) / p.radius,
                                p.radius, kMaxInitialOverlap));
            }
        }
    }

    // Pairs with an overlap above kMaxInitialOverlap times the smaller radius. Such a pair has
    // its centres closer than r_big + kMaxInitialOverlap r_small <= 1.5 r_big, so each particle
    // looks for smaller (or equal, earlier) partners within 1.5 times its own radius, in a grid of
    // cells twice the median radius: most particles search 27 cells, the few large ones more.
    void overlaps() const {
        const std::size_t n = r_.size();
        std::vector<double> radii(n);
        for (std::size_t i = 0; i < n; ++i) radii[i] = r_[i].radius;
        std::nth_element(radii.begin(), radii.begin() + static_cast<std::ptrdiff_t>(n / 2), radii.end());
        const double h = 2.0 * radii[n / 2];

        std::vector<Vec3> x(n);
        Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                std::numeric_limits<double>::max()};
        for (std::size_t i = 0; i < n; ++i) {
            x[i] = r_[i].position;
            box_.wrap(x[i]);
            for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], x[i][k]);
        }
        std::array<double, 3> cell{h, h, h};
        std::array<std::int64_t, 3> cells{0, 0, 0};  // along periodic axes: how many (they wrap)
        for (int k = 0; k < 3; ++k)
            if (box_.periodic[k]) {
                lo[k] = box_.lo[k];
                cells[k] = std::max<std::int64_t>(1, cell_coord(box_.length(k) / h));
                cell[k] = box_.length(k) / static_cast<double>(cells[k]);
            }
        auto key_of = [&](const Vec3& p) {
            std::array<std::int64_t, 3> c{};
            for (int k = 0; k < 3; ++k) {
                c[k] = cell_coord((p[k] - lo[k]) / cell[k]);
                if (cells[k] > 0) c[k] = std::clamp<std::int64_t>(c[k], 0, cells[k] - 1);
            }
            return CellKey{c[0], c[1], c[2]};
        };

        std::vector<CellKey> key(n);
        for (std::size_t i = 0; i < n; ++i) key[i] = key_of(x[i]);
        std::vector<std::uint32_t> order(n);
        std::iota(order.begin(), order.end(), 0u);
        std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
            return std::tie(key[a], a) < std::tie(key[b], b);
        });
        std::unordered_map<CellKey, std::pair<std::size_t, std::size_t>, CellHash> range;  // into order
        for (std::size_t s = 0; s < n;) {
            std::size_t e = s;
            while (e < n && key[order[e]] == key[order[s]]) ++e;
            range.emplace(key[order[s]], std::pair{s, e});
            s = e;
        }

        // The worst pair: the one whose later line comes first, then the earlier line.
        std::size_t bad_late = n, bad_early = n;
        auto test = [&](std::size_t i, std::size_t j) {
            if (j == i) return;
            const double ri = r_[i].radius, rj = r_[j].radius;
            if (rj > ri || (rj == ri && j > i)) return;  // the pair is i's partner's to test
            Vec3 d = x[j] - x[i];
            for (int k = 0; k < 3; ++k)
                if (box_.periodic[k]) d[k] -= box_.length(k) * std::round(d[k] / box_.length(k));
            const double overlap = ri + rj - norm(d);
            if (!(overlap > kMaxInitialOverlap * rj)) return;
            const std::size_t late = std::max(i, j), early = std::min(i, j);
            if (std::tie(late, early) < std::tie(bad_late, bad_early)) {
                bad_late = late;
                bad_early = early;
            }
        };

        for (std::size_t i = 0; i < n; ++i) {
            const CellKey c = key[i];
            std::array<std::int64_t, 3> from{}, to{};
            double lookups = 1.0;
            for (int k = 0; k < 3; ++k) {
                const double reach = std::ceil(1.5 * r_[i].radius / cell[k]);
                const std::int64_t s = reach < 1e15 ? static_cast<std::int64_t>(reach) : std::int64_t(1e15);
                const std::int64_t ck = k == 0 ? c.x : (k == 1 ? c.y : c.z);
                if (cells[k] > 0 && 2 * s + 1 >= cells[k]) {
                    from[k] = 0;
                    to[k] = cells[k] - 1;
                } else {
                    from[k] = ck - s;
                    to[k] = ck + s;
                }
                lookups *= static_cast<double>(to[k] - from[k] + 1);
            }
            if (lookups > static_cast<double>(range.size())) {
                for (std::size_t j = 0; j < n; ++j) test(i, j);
                continue;
            }
            for (std::int64_t a = from[0]; a <= to[0]; ++a)
                for (std::int64_t b = from[1]; b <= to[1]; ++b)
                    for (std::int64_t e = from[2]; e <= to[2]; ++e) {
                        CellKey q{a, b, e};
                        if (cells[0] > 0) q.x = ((q.x % cells[0]) + cells[0]) % cells[0];
                        if (cells[1] > 0) q.y = ((q.y % cells[1]) + cells[1]) % cells[1];
                        if (cells[2] > 0) q.z = ((q.z % cells[2]) + cells[2]) % cells[2];
                        auto it = range.find(q);
                        if (it == range.end()) continue;
                        for (std::size_t s = it->second.first; s < it->second.second; ++s) test(i, order[s]);
                    }
        }
        if (bad_late == n) return;
        const ParticleRecord &p = r_[bad_late], &q = r_[bad_early];
        Vec3 d = x[bad_early] - x[bad_late];
        for (int k = 0; k < 3; ++k)
            if (box_.periodic[k]) d[k] -= box_.length(k) * std::round(d[k] / box_.length(k));
        const double overlap = p.radius + q.radius - norm(d), smaller = std::min(p.radius, q.radius);
        fail_at(bad_late,
                fmt::format(
                    "particle {} overlaps particle {} (line {}) by {:.6g} m, {:.3g} of the smaller radius "
                    "{:.6g} m; expected an initial overlap of at most {} of the smaller radius (is a row "
                    "repeated, or a diameter given as the radius?)",
                    p.id, q.id, q.line, overlap, overlap / smaller, smaller, kMaxInitialOverlap));
    }

    const Case& c_;
    const std::vector<ParticleRecord>& r_;
    PeriodicBox box_;
};

}  // namespace

void check_particle_placement(const Case& c) {
    Placement(c).check();
}

}  // namespace sdem
