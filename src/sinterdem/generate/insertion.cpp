#include "sinterdem/generate/insertion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "sinterdem/core/interrupt.hpp"

namespace sdem::generation {

double unit_double(std::mt19937_64& rng) {
    return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

namespace {

// Uniform grid over the container in local coordinates; each sphere is listed in every cell its
// bounding box touches, so a query only looks at the cells of the candidate's own bounding box
// whatever the size ratio.
class InsertionGrid {
  public:
    InsertionGrid(const Container& k, double cell) : k_(k) {
        const Vec3 lo = k.lo(), hi = k.hi();
        std::size_t total = 1;
        for (int a = 0; a < 3; ++a) {
            const double len = hi[a] - lo[a];
            n_[a] = std::max(1, static_cast<int>(std::floor(len / cell)));
            h_[a] = len / n_[a];
            total *= static_cast<std::size_t>(n_[a]);
        }
        head_.assign(total, -1);
    }

    bool overlaps(const Vec3& l, double r) const {
        bool hit = false;
        for_cells(l, r, [&](std::size_t cell) {
            for (std::int64_t e = head_[cell]; e >= 0 && !hit; e = next_[e]) {
                const std::uint32_t j = who_[e];
                const double s = r + rad_[j];
                if (norm2(separation(pos_[j], l)) < s * s) hit = true;
            }
            return !hit;
        });
        return hit;
    }

    void add(const Vec3& l, double r) {
        const auto j = static_cast<std::uint32_t>(pos_.size());
        pos_.push_back(l);
        rad_.push_back(r);
        for_cells(l, r, [&](std::size_t cell) {
            next_.push_back(head_[cell]);
            who_.push_back(j);
            head_[cell] = static_cast<std::int64_t>(next_.size()) - 1;
            return true;
        });
    }

  private:
    Vec3 separation(const Vec3& a, const Vec3& b) const {
        Vec3 d = a - b;
        if (!k_.die)
            for (int k = 0; k < 3; ++k) d[k] -= k_.length[k] * std::round(d[k] / k_.length[k]);
        return d;
    }

    // Calls visit(cell) for the cells of the bounding box of (l, r) until it returns false.
    template <class Visit>
    void for_cells(const Vec3& l, double r, Visit&& visit) const {
        const Vec3 lo = k_.lo();
        std::array<int, 3> a{}, b{};
        for (int k = 0; k < 3; ++k) {
            a[k] = static_cast<int>(std::floor((l[k] - r - lo[k]) / h_[k]));
            b[k] = static_cast<int>(std::floor((l[k] + r - lo[k]) / h_[k]));
            if (k_.die) {
                a[k] = std::clamp(a[k], 0, n_[k] - 1);
                b[k] = std::clamp(b[k], 0, n_[k] - 1);
            } else if (b[k] - a[k] + 1 >= n_[k]) {
                a[k] = 0;
                b[k] = n_[k] - 1;
            }
        }
        auto wrap = [](int v, int n) { return ((v % n) + n) % n; };
        for (int z = a[2]; z <= b[2]; ++z)
            for (int y = a[1]; y <= b[1]; ++y)
                for (int x = a[0]; x <= b[0]; ++x) {
                    const std::size_t cell =
                        (std::size_t(wrap(z, n_[2])) * n_[1] + wrap(y, n_[1])) * n_[0] + wrap(x, n_[0]);
                    if (!visit(cell)) return;
                }
    }

    const Container& k_;
    std::array<int, 3> n_{};
    std::array<double, 3> h_{};
    std::vector<std::int64_t> head_, next_;
    std::vector<std::uint32_t> who_;
    std::vector<Vec3> pos_;
    std::vector<double> rad_;
};

}  // namespace

bool insert_grains(std::vector<Grain>& grains, const Container& k, double g, int voxels, std::size_t phases,
                   std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    const Vec3 lo = k.lo(), hi = k.hi();
    const double cell = std::cbrt(k.volume() / static_cast<double>(grains.size()));
    InsertionGrid grid(k, cell);

    // Voxel capacities: their volume inside the container.
    const int nv = voxels;
    const std::size_t nvox = std::size_t(nv) * nv * nv;
    Vec3 vs{};
    for (int a = 0; a < 3; ++a) vs[a] = (hi[a] - lo[a]) / nv;
    std::vector<double> capacity(nvox, vs.x * vs.y * vs.z);
    if (k.die) {
        constexpr int kSub = 48;
        for (int iy = 0; iy < nv; ++iy)
            for (int ix = 0; ix < nv; ++ix) {
                int inside = 0;
                for (int sy = 0; sy < kSub; ++sy)
                    for (int sx = 0; sx < kSub; ++sx) {
                        const double u = lo.x + (ix + (sx + 0.5) / kSub) * vs.x,
                                     v = lo.y + (iy + (sy + 0.5) / kSub) * vs.y;
                        inside += u * u + v * v <= k.radius * k.radius;
                    }
                for (int iz = 0; iz < nv; ++iz)
                    capacity[(std::size_t(iz) * nv + iy) * nv + ix] *=
                        static_cast<double>(inside) / (kSub * kSub);
            }
    }
    const double total_capacity = std::accumulate(capacity.begin(), capacity.end(), 0.0);
    std::vector<double> phase_volume(phases, 0.0);
    for (const Grain& gr : grains) phase_volume[gr.phase] += sphere_volume(gr.radius);
    std::vector<double> deficit(phases * nvox);
    for (std::size_t p = 0; p < phases; ++p)
        for (std::size_t v = 0; v < nvox; ++v)
            deficit[p * nvox + v] = phase_volume[p] * capacity[v] / total_capacity;

    std::vector<std::size_t> order(grains.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](auto a, auto b) { return grains[a].radius > grains[b].radius; });

    std::vector<double> weight(nvox);
    for (std::size_t idx : order) {
        throw_if_interrupted("the specimen generation (insertion)");
        Grain& gr = grains[idx];
        const double r = g * gr.radius;
        double* def = &deficit[gr.phase * nvox];
        bool placed = false;
        for (int attempt = 0; attempt < 40 && !placed; ++attempt) {
            double sum = 0.0;
            for (std::size_t v = 0; v < nvox; ++v) sum += (weight[v] = std::max(def[v], 0.0));
            if (!(sum > 0.0) || attempt >= 20) {
                // Balanced filling is done (or this grain fits nowhere it is wanted): anywhere.
                sum = 0.0;
                for (std::size_t v = 0; v < nvox; ++v) sum += (weight[v] = capacity[v]);
            }
            double pick = unit_double(rng) * sum;
            std::size_t v = 0;
            while (v + 1 < nvox && pick >= weight[v]) pick -= weight[v++];
            const int ix = static_cast<int>(v % nv), iy = static_cast<int>((v / nv) % nv),
                      iz = static_cast<int>(v / (std::size_t(nv) * nv));
            for (int t = 0; t < 60; ++t) {
                const Vec3 l{lo.x + (ix + unit_double(rng)) * vs.x, lo.y + (iy + unit_double(rng)) * vs.y,
                             lo.z + (iz + unit_double(rng)) * vs.z};
                if (!k.holds(l, r) || grid.overlaps(l, r)) continue;
                grid.add(l, r);
                gr.local = l;
                def[v] -= sphere_volume(gr.radius);
                placed = true;
                break;
            }
        }
        if (!placed) return false;
    }
    return true;
}

}  // namespace sdem::generation
