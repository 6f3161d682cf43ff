#include "sinterdem/generate/specimen.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <optional>
#include <random>

#include <fmt/format.h>

#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/generate/size_distribution.hpp"
#include "sinterdem/neighbor/cell_grid.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/output/csv.hpp"
#include "sinterdem/output/run_folder.hpp"
#include "sinterdem/output/vtu.hpp"

namespace sdem {

namespace {

using Clock = std::chrono::steady_clock;

// Relative density of the random insertion: low enough that sequential insertion of a
// polydisperse mix, largest first, never jams (its limit is near 0.38 for equal spheres).
constexpr double kInsertionDensity = 0.30;
// Normal damping ratio of the compaction: strongly damped, so collisions are nearly perfectly
// inelastic. The relaxation that follows is inertial with quenches (FIRE-like: the velocities
// are zeroed whenever the packing starts to climb, F . v < 0), which dissipates more than any
// dashpot; a light damping there lets the packing rearrange several times faster.
constexpr double kDampingRatio = 0.8;
constexpr double kRelaxDampingRatio = 0.3;
// Size classes that get their own (scaled) density, so that every particle has about the same
// contact period: see internal_case().
constexpr int kSizeClasses = 8;
constexpr double kTimeStepSafety = 0.3;
// Radius growth per step, relative; it slows down (to kGrowthRateMin) while the mean overlap,
// relative to the smaller radius, exceeds kOverlapTolerance: the fine grains squeezed between
// coarse ones need time to get out of the way.
constexpr double kGrowthRateMax = 1e-3;
constexpr double kGrowthRateMin = 1e-5;
constexpr double kOverlapTolerance = 3e-2;
// ... or the largest exceeds this: a fine grain must never be pushed into a coarse one.
constexpr double kMaxOverlapTolerance = 0.15;
// Frictionless sliding is not damped at all, so the compaction restarts from rest this often.
constexpr std::uint64_t kQuenchEvery = 500;
constexpr std::uint64_t kQuenchMinInterval = 10;
// Relaxation ends when no overlap exceeds this fraction of the smaller radius (a packing below
// its jamming density has no force network: it is done when the particles no longer push each
// other; 1e-4 of a 1.5 um grain is 0.1 nm) ...
constexpr double kNegligibleOverlap = 1e-4;
// ... or, in a jammed packing, when the mean unbalanced force is below this fraction of the mean
// contact force and no particle moves more than kStillness of its radius per step.
constexpr double kForceBalance = 1e-3;
constexpr double kStillness = 1e-7;
constexpr std::uint64_t kMaxRelaxSteps = 200000;
constexpr int kMonitorEvery = 25;
constexpr int kPowerEvery = 5;
// Gap, relative to the smaller radius, below which two particles count as in contact for the
// coordination number and the fabric.
constexpr double kNearGap = 1e-2;

double sphere_volume(double r) {
    return 4.0 / 3.0 * kPi * r * r * r;
}

double unit_double(std::mt19937_64& rng) {
    return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

[[noreturn]] void fail(const Case& c, const std::string& key, const std::string& message) {
    throw InputError(input_error_message(c.path, c.line_of(key), key, message));
}

// --- Container ------------------------------------------------------------------------------

// The container in a local frame: a die has e[2] along the cylinder axis, the origin on the
// axis in the lower plane, local coordinates (u, v, s) with s in [0, height]; a box has the
// global axes and the origin at domain.min.
struct Container {
    bool die = true;
    Vec3 origin{};
    std::array<Vec3, 3> e{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
    double radius = 0.0, height = 0.0;
    Vec3 length{};  // box edge lengths
    int cylinder = -1, lower = -1, upper = -1;

    Vec3 to_local(const Vec3& x) const {
        const Vec3 d = x - origin;
        return {dot(d, e[0]), dot(d, e[1]), dot(d, e[2])};
    }
    Vec3 to_global(const Vec3& l) const { return origin + l.x * e[0] + l.y * e[1] + l.z * e[2]; }
    Vec3 lo() const { return die ? Vec3{-radius, -radius, 0.0} : Vec3{}; }
    Vec3 hi() const { return die ? Vec3{radius, radius, height} : length; }
    double volume() const { return die ? kPi * radius * radius * height : length.x * length.y * length.z; }
    // Whether a sphere of radius r centred at local l lies inside.
    bool holds(const Vec3& l, double r) const {
        if (!die) return true;
        const double rho = radius - r;
        return rho > 0.0 && l.x * l.x + l.y * l.y <= rho * rho && l.z >= r && l.z <= height - r;
    }
};

// The die of a case: its first cylinder, the plane whose normal points along the axis (lower)
// and the one whose normal points against it (upper). Empty optional when there is none.
std::optional<Container> find_die(const Case& c) {
    Container k;
    for (std::size_t w = 0; w < c.walls.size(); ++w)
        if (c.walls[w].type == WallConfig::Type::Cylinder) {
            k.cylinder = static_cast<int>(w);
            break;
        }
    if (k.cylinder < 0) return std::nullopt;
    const WallConfig& cyl = c.walls[k.cylinder];
    const Vec3 a = cyl.axis;
    for (std::size_t w = 0; w < c.walls.size(); ++w) {
        const WallConfig& p = c.walls[w];
        if (p.type != WallConfig::Type::Plane) continue;
        const double cs = dot(p.normal, a);
        if (cs > 1.0 - 1e-9 && k.lower < 0) k.lower = static_cast<int>(w);
        if (cs < -1.0 + 1e-9 && k.upper < 0) k.upper = static_cast<int>(w);
    }
    if (k.lower < 0 || k.upper < 0) return std::nullopt;
    k.die = true;
    k.radius = cyl.radius;
    k.origin = cyl.point + dot(c.walls[k.lower].point - cyl.point, a) * a;
    // e[0]: the global axis least aligned with the die axis, made perpendicular to it.
    const double ax[3] = {std::abs(a.x), std::abs(a.y), std::abs(a.z)};
    const int m = ax[0] <= ax[1] && ax[0] <= ax[2] ? 0 : (ax[1] <= ax[2] ? 1 : 2);
    Vec3 ref{};
    ref[m] = 1.0;
    Vec3 e0 = ref - dot(ref, a) * a;
    e0 = (1.0 / norm(e0)) * e0;
    k.e = {e0, cross(a, e0), a};
    k.height = dot(c.walls[k.upper].point - k.origin, a);
    return k;
}

Container box_container(const Case& c) {
    Container k;
    k.die = false;
    k.origin = c.domain.min;
    k.length = c.domain.max - c.domain.min;
    return k;
}

// Volume of the part of a sphere (centre t0 along an axis, radius r) between t = a and t = b.
double sphere_slice_volume(double t0, double r, double a, double b) {
    const double lo = std::clamp(a - t0, -r, r), hi = std::clamp(b - t0, -r, r);
    if (hi <= lo) return 0.0;
    auto f = [r](double h) { return kPi * (r * r * h - h * h * h / 3.0); };
    return f(hi) - f(lo);
}

// Eigenvalues of a symmetric 3x3 matrix, descending (cyclic Jacobi).
std::array<double, 3> symmetric_eigenvalues(Mat3 a) {
    for (int sweep = 0; sweep < 50; ++sweep) {
        const double off = a.m[0][1] * a.m[0][1] + a.m[0][2] * a.m[0][2] + a.m[1][2] * a.m[1][2];
        if (off < 1e-30 * (a.trace() * a.trace() + 1e-300)) break;
        for (int p = 0; p < 2; ++p)
            for (int q = p + 1; q < 3; ++q) {
                if (a.m[p][q] == 0.0) continue;
                const double theta = (a.m[q][q] - a.m[p][p]) / (2.0 * a.m[p][q]);
                const double t =
                    (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
                const double cs = 1.0 / std::sqrt(t * t + 1.0), sn = t * cs;
                Mat3 b = a;
                for (int k = 0; k < 3; ++k) {
                    b.m[k][p] = cs * a.m[k][p] - sn * a.m[k][q];
                    b.m[k][q] = sn * a.m[k][p] + cs * a.m[k][q];
                }
                a = b;
                for (int k = 0; k < 3; ++k) {
                    b.m[p][k] = cs * a.m[p][k] - sn * a.m[q][k];
                    b.m[q][k] = sn * a.m[p][k] + cs * a.m[q][k];
                }
                a = b;
            }
    }
    std::array<double, 3> ev{a.m[0][0], a.m[1][1], a.m[2][2]};
    std::sort(ev.begin(), ev.end(), std::greater<>());
    return ev;
}

// Slabs per axis for the uniformity metric (and the voxels of the balanced insertion): about 40
// particles per slab cell, between 2 and 5 slabs.
int slab_count(std::size_t n) {
    return std::clamp(static_cast<int>(std::lround(std::cbrt(static_cast<double>(n) / 40.0))), 2, 5);
}

// --- Random sequential insertion -----------------------------------------------------------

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

struct Grain {
    int phase = 0;
    double radius = 0.0;  // final radius
    Vec3 local{};         // centre in the container's local frame
};

// Inserts the grains (radii scaled by g) at random without overlap. The phases are balanced over
// a voxel grid: each grain goes to a voxel drawn with a weight equal to how much volume of its
// phase the voxel still lacks (its share of the container, times the phase's total), so the
// mixture is random at the particle scale but uniform at the voxel scale. Returns false if a
// grain found no place.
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

// --- Compaction --------------------------------------------------------------------------------

// The case of the compaction run: frictionless, strongly damped copies of the interactions, no
// gravity, no thermal expansion, only the container's walls. Masses do not matter for the final
// geometry, so each material is split into size classes whose density scales as 1/r^2: then
// m ∝ r and the contact stiffness at a given relative overlap ∝ r, so every particle has the same
// contact period and the whole size range settles in the same number of steps (with real
// masses the coarse grains, 17 times larger than the finest, would need 17 times more of the
// steps that the finest set).
Case internal_case(const Case& c, const Container& k, const std::vector<Grain>& grains, double g0,
                   const std::vector<std::string>& phase_material) {
    Case ic;
    ic.path = c.path;
    ic.directory = c.directory;
    ic.simulation.time_step_safety = kTimeStepSafety;
    ic.simulation.mass_scaling = 1.0;
    ic.simulation.threads = c.simulation.threads;
    ic.simulation.seed = c.simulation.seed;
    ic.simulation.gravity = Vec3{};

    double r_lo = std::numeric_limits<double>::max(), r_hi = 0.0;
    for (const Grain& gr : grains) {
        r_lo = std::min(r_lo, gr.radius);
        r_hi = std::max(r_hi, gr.radius);
    }
    const double span = std::max(std::log(r_hi / r_lo), 1e-12);
    auto size_class = [&](double r) {
        return std::clamp(static_cast<int>(std::floor(std::log(r / r_lo) / span * kSizeClasses)), 0,
                          kSizeClasses - 1);
    };
    auto class_radius = [&](int s) { return r_lo * std::exp((s + 0.5) / kSizeClasses * span); };
    auto class_name = [&](std::size_t p, int s) {
        return fmt::format("<generate:{}:{}>", phase_material[p], s);
    };

    // kappa makes the coarsest class of the softest-for-its-weight phase keep its real density.
    double kappa = 0.0;
    std::vector<double> shear(phase_material.size());
    for (std::size_t p = 0; p < phase_material.size(); ++p) {
        const MaterialConfig& m = c.materials[c.material_index(phase_material[p])];
        shear[p] = m.young_modulus / (2.0 * (1.0 + m.poisson_ratio));
        kappa = std::max(
            kappa, m.density / shear[p] * class_radius(kSizeClasses - 1) * class_radius(kSizeClasses - 1));
    }
    for (std::size_t p = 0; p < phase_material.size(); ++p)
        for (int s = 0; s < kSizeClasses; ++s) {
            MaterialConfig m = c.materials[c.material_index(phase_material[p])];
            m.name = class_name(p, s);
            m.density = kappa * shear[p] / (class_radius(s) * class_radius(s));
            m.thermal_expansion = 0.0;
            ic.materials.push_back(m);
        }
    auto interaction = [&](const std::string& a, const std::string& b) {
        for (const auto& x : c.interactions)
            if ((x.material_a == a && x.material_b == b) || (x.material_a == b && x.material_b == a))
                return x;
        fail(c, "particles.generate", fmt::format("no [[interaction]] covers materials '{}' and '{}'", a, b));
    };
    auto frictionless = [&](InteractionConfig x, std::string a, std::string b) {
        x.material_a = std::move(a);
        x.material_b = std::move(b);
        x.friction = 0.0;
        x.restitution.reset();
        x.damping_ratio = kDampingRatio;
        x.sintering.reset();
        return x;
    };
    const std::size_t np = phase_material.size();
    for (std::size_t p = 0; p < np; ++p)
        for (std::size_t q = p; q < np; ++q) {
            const InteractionConfig base = interaction(phase_material[p], phase_material[q]);
            for (int s = 0; s < kSizeClasses; ++s)
                for (int t = (p == q ? s : 0); t < kSizeClasses; ++t)
                    ic.interactions.push_back(frictionless(base, class_name(p, s), class_name(q, t)));
        }

    if (k.die) {
        for (int w : {k.cylinder, k.lower, k.upper}) {
            WallConfig wc = c.walls[w];
            wc.area.reset();
            wc.thermal_expansion.reset();
            if (w == k.upper) wc.point = wc.point + (k.height - dot(wc.point - k.origin, k.e[2])) * k.e[2];
            if (ic.material_index(wc.material) < 0) {
                MaterialConfig m = c.materials[c.material_index(wc.material)];
                m.thermal_expansion = 0.0;
                ic.materials.push_back(m);
                for (std::size_t p = 0; p < np; ++p) {
                    const InteractionConfig base = interaction(phase_material[p], wc.material);
                    for (int s = 0; s < kSizeClasses; ++s)
                        ic.interactions.push_back(frictionless(base, class_name(p, s), wc.material));
                }
            }
            ic.walls.push_back(wc);
        }
    } else {
        ic.domain.present = true;
        ic.domain.min = k.origin;
        ic.domain.max = k.origin + k.length;
        ic.domain.periodic = {true, true, true};
    }

    for (std::size_t i = 0; i < grains.size(); ++i) {
        ParticleRecord r;
        r.id = static_cast<std::int64_t>(i);
        r.material = class_name(grains[i].phase, size_class(grains[i].radius));
        r.position = k.to_global(grains[i].local);
        // The engine starts at these radii (its first forces are those of the inserted,
        // non-overlapping packing); the growth then goes from 1 to 1/g0.
        r.radius = g0 * grains[i].radius;
        ic.particles.records.push_back(r);
    }
    // The skin: a tenth of the coarsest radius. The engine's cells are sized by the coarsest
    // grains, so a neighbour rebuild is costly with a wide size range; a thick skin makes rebuilds
    // rare at little cost in pairs (the result does not depend on it).
    ic.simulation.neighbor_skin = 0.1 * g0 * r_hi;

    StageConfig st;
    st.name = "generate";
    st.duration = 1e300;
    ic.stages.push_back(st);
    ic.output.snapshots = false;
    return ic;
}

struct Monitor {
    double mean_overlap = 0.0, max_overlap = 0.0;  // relative to the smaller radius
    double unbalance = 0.0;                        // mean |F_i| / mean |f_contact|
    double max_motion = 0.0;                       // max |v| dt / r
    std::size_t contacts = 0;
};

Monitor monitor(const Simulation& sim, double dt) {
    const Particles& p = sim.particles();
    const PairList& pl = sim.pairs();
    const PairContacts& pc = sim.pair_contacts();
    const auto shifts = sim.image_shifts();
    struct Acc {
        double overlap = 0.0, force = 0.0, unbalanced = 0.0, max_overlap = 0.0, motion = 0.0;
        std::size_t contacts = 0;
        Acc& operator+=(const Acc& o) {
            overlap += o.overlap;
            force += o.force;
            unbalanced += o.unbalanced;
            max_overlap = std::max(max_overlap, o.max_overlap);
            motion = std::max(motion, o.motion);
            contacts += o.contacts;
            return *this;
        }
    };
    const Acc a = deterministic_sum<Acc>(p.size(), [&](std::size_t i) {
        Acc r;
        for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
            if (!pc.touching[k]) continue;
            const std::uint32_t j = pl.partner[k];
            const double u = p.radius[i] + p.radius[j] - norm(p.x[j] + shifts[pl.image[k]] - p.x[i]);
            const double rel = std::max(u, 0.0) / std::min(p.radius[i], p.radius[j]);
            r.overlap += rel;
            r.max_overlap = std::max(r.max_overlap, rel);
            r.force += norm(pc.force[k]);
            ++r.contacts;
        }
        r.unbalanced = norm(p.f[i]);
        r.motion = norm(p.v[i]) * dt / p.radius[i];
        return r;
    });
    Monitor m;
    m.contacts = a.contacts;
    m.mean_overlap = a.contacts ? a.overlap / static_cast<double>(a.contacts) : 0.0;
    m.max_overlap = a.max_overlap;
    m.unbalance = a.force > 0.0 ? (a.unbalanced / static_cast<double>(p.size())) /
                                      (a.force / static_cast<double>(a.contacts))
                                : 0.0;
    m.max_motion = a.motion;
    return m;
}

// Sum of F . v over the particles [W]: negative when the packing starts to climb uphill.
double power(const Simulation& sim) {
    const Particles& p = sim.particles();
    return deterministic_sum<double>(p.size(), [&](std::size_t i) { return dot(p.f[i], p.v[i]); });
}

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

nlohmann::json quantiles_json(const VolumeQuantiles& q) {
    return {{"d10", q.d10}, {"d50", q.d50}, {"d90", q.d90}};
}

}  // namespace

// --- Quality ---------------------------------------------------------------------------------

nlohmann::json specimen_quality(const std::vector<ParticleRecord>& particles, const Case& c,
                                const GenerateConfig* request) {
    if (!request && c.particles.generate) request = &*c.particles.generate;
    nlohmann::json q;
    const std::size_t n = particles.size();
    q["count"] = n;

    std::optional<Container> box;
    const bool want_die = request ? request->container == GenerateConfig::Container::Die : true;
    if (want_die) box = find_die(c);
    if (!box && c.domain.present) box = box_container(c);
    if (!box && !want_die) box = find_die(c);

    double solid = 0.0;
    for (const auto& p : particles) solid += sphere_volume(p.radius);
    q["solid_volume"] = solid;
    if (box) {
        q["container"] = box->die ? "die" : "box";
        q["container_volume"] = box->volume();
        q["relative_density"] = solid / box->volume();
        if (box->die)
            q["die"] = {{"radius", box->radius}, {"height", box->height}};
        else
            q["box"] = {{"min", {c.domain.min.x, c.domain.min.y, c.domain.min.z}},
                        {"max", {c.domain.max.x, c.domain.max.y, c.domain.max.z}}};
    }
    if (request) q["target_relative_density"] = request->relative_density;

    // Contacts through the engine's cell grid: pairs with a gap below zero (overlap > 0).
    PeriodicBox pbox;
    if (box && !box->die) {
        pbox.lo = c.domain.min;
        pbox.hi = c.domain.max;
        pbox.periodic = {true, true, true};
    }
    std::vector<Vec3> x(n);
    std::vector<double> r(n);
    std::vector<int> mat(n);
    double r_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = particles[i].position;
        pbox.wrap(x[i]);
        r[i] = particles[i].radius;
        mat[i] = c.material_index(particles[i].material);
        r_max = std::max(r_max, r[i]);
    }
    CellGrid grid = make_grid(pbox, x, 2.0 * r_max);
    const std::vector<std::uint32_t> order = sort_by_cell(grid, x);
    std::vector<Vec3> xs(n);
    std::vector<double> rs(n);
    for (std::size_t k = 0; k < n; ++k) {
        xs[k] = x[order[k]];
        rs[k] = r[order[k]];
    }
    // Contacts: overlapping pairs (those the engine sees at the start of a run) and, since a
    // relaxed packing below its jamming density leaves neighbours a hair apart rather than
    // pressed together, near contacts with a gap below kNearGap of the smaller radius.
    PairList pairs;
    build_pair_list(grid, pbox, xs, rs, kNearGap * r_max, pairs);
    const auto shifts = pbox.shifts();
    Mat3 fabric, near_fabric;
    std::size_t contacts = 0, near = 0;
    double overlap_sum = 0.0, overlap_max = 0.0;
    std::vector<int> touching(n, 0), near_touching(n, 0);
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t k = pairs.begin[i]; k < pairs.begin[i + 1]; ++k) {
            const std::uint32_t j = pairs.partner[k];
            const Vec3 d = xs[j] + shifts[pairs.image[k]] - xs[i];
            const double dist = norm(d);
            if (!(dist > 0.0)) continue;
            const Vec3 nrm = (1.0 / dist) * d;
            const double rel = (rs[i] + rs[j] - dist) / std::min(rs[i], rs[j]);
            if (rel > -kNearGap) {
                add_outer(near_fabric, nrm, nrm);
                ++near;
                ++near_touching[i];
                ++near_touching[j];
            }
            if (rel <= 0.0) continue;
            add_outer(fabric, nrm, nrm);
            overlap_sum += rel;
            overlap_max = std::max(overlap_max, rel);
            ++contacts;
            ++touching[i];
            ++touching[j];
        }
    std::size_t wall_contacts = 0, floating = 0, near_floating = 0;
    for (std::size_t i = 0; i < n; ++i) {
        int wc = 0;
        if (box && box->die) {
            const Vec3 l = box->to_local(xs[i]);
            wc += std::hypot(l.x, l.y) + rs[i] > box->radius;
            wc += l.z < rs[i];
            wc += l.z > box->height - rs[i];
        }
        wall_contacts += static_cast<std::size_t>(wc);
        floating += touching[i] + wc == 0;
        near_floating += near_touching[i] + wc == 0;
    }
    auto fabric_json = [](Mat3 f, std::size_t count) {
        nlohmann::json fj;
        f *= 1.0 / static_cast<double>(count);
        const auto ev = symmetric_eigenvalues(f);
        double dev = 0.0;
        for (double v : ev) dev = std::max(dev, std::abs(v - 1.0 / 3.0));
        fj["contacts"] = count;
        fj["eigenvalues"] = {ev[0], ev[1], ev[2]};
        fj["max_deviation"] = dev;
        fj["tensor"] = nlohmann::json::array();
        for (int a = 0; a < 3; ++a) fj["tensor"].push_back({f.m[a][0], f.m[a][1], f.m[a][2]});
        return fj;
    };
    const double nd = std::max<double>(1.0, static_cast<double>(n));
    q["near_contact_gap"] = kNearGap;
    q["near_contacts"] = near;
    q["coordination_number"] = 2.0 * static_cast<double>(near) / nd;
    q["coordination_number_touching"] = 2.0 * static_cast<double>(contacts) / nd;
    q["floating_fraction"] = static_cast<double>(near_floating) / nd;
    q["floating_fraction_touching"] = static_cast<double>(floating) / nd;
    if (near) q["fabric"] = fabric_json(near_fabric, near);
    if (contacts) q["fabric_touching"] = fabric_json(fabric, contacts);
    q["contacts"] = contacts;
    q["wall_contacts"] = wall_contacts;
    q["overlap"] = {{"mean", contacts ? overlap_sum / static_cast<double>(contacts) : 0.0},
                    {"max", overlap_max}};

    // Materials present, in the case's order.
    std::vector<int> present;
    for (int m : mat)
        if (m >= 0 && std::find(present.begin(), present.end(), m) == present.end()) present.push_back(m);
    std::sort(present.begin(), present.end());
    std::vector<double> mat_volume(c.materials.size(), 0.0);
    for (std::size_t i = 0; i < n; ++i)
        if (mat[i] >= 0) mat_volume[mat[i]] += sphere_volume(r[i]);
    auto target_fraction = [&](int m) {
        if (request)
            for (const auto& ph : request->phases)
                if (ph.material == c.materials[m].name) return ph.volume_fraction;
        return solid > 0.0 ? mat_volume[m] / solid : 0.0;
    };

    // Phase volume fraction in slabs along the container's axes (exact sphere-slab volumes).
    if (box && present.size() > 0) {
        const int ns = slab_count(n);
        const Vec3 lo = box->lo(), hi = box->hi();
        nlohmann::json slabs;
        slabs["count"] = ns;
        slabs["axes"] =
            box->die ? nlohmann::json{"die e1", "die e2", "die axis"} : nlohmann::json{"x", "y", "z"};
        double max_dev = 0.0;
        const char* names[3] = {"axis0", "axis1", "axis2"};
        for (int a = 0; a < 3; ++a) {
            const double w = (hi[a] - lo[a]) / ns;
            std::vector<double> total(ns, 0.0), by(std::size_t(ns) * c.materials.size(), 0.0);
            for (std::size_t i = 0; i < n; ++i) {
                if (mat[i] < 0) continue;
                const double t0 = box->to_local(x[i])[a];
                for (int s = 0; s < ns; ++s) {
                    double v = 0.0;
                    for (int img = (box->die ? 0 : -1); img <= (box->die ? 0 : 1); ++img)
                        v += sphere_slice_volume(t0 + img * (hi[a] - lo[a]), r[i], lo[a] + s * w,
                                                 lo[a] + (s + 1) * w);
                    total[s] += v;
                    by[std::size_t(mat[i]) * ns + s] += v;
                }
            }
            nlohmann::json axis;
            for (int m : present) {
                nlohmann::json fr = nlohmann::json::array();
                for (int s = 0; s < ns; ++s) {
                    const double f = total[s] > 0.0 ? by[std::size_t(m) * ns + s] / total[s] : 0.0;
                    fr.push_back(f);
                    if (present.size() > 1) max_dev = std::max(max_dev, std::abs(f - target_fraction(m)));
                }
                axis[c.materials[m].name] = fr;
            }
            slabs[names[a]] = axis;
        }
        slabs["max_deviation"] = max_dev;
        q["phase_slabs"] = slabs;
    }

    // Size distributions.
    nlohmann::json phases = nlohmann::json::object();
    for (int m : present) {
        std::vector<double> d;
        for (std::size_t i = 0; i < n; ++i)
            if (mat[i] == m) d.push_back(2.0 * r[i]);
        nlohmann::json pj;
        pj["count"] = d.size();
        pj["volume_fraction"] = solid > 0.0 ? mat_volume[m] / solid : 0.0;
        const VolumeQuantiles got = sample_volume_quantiles(d);
        pj["achieved"] = quantiles_json(got);
        if (request)
            for (const auto& ph : request->phases)
                if (ph.material == c.materials[m].name) {
                    pj["target_volume_fraction"] = ph.volume_fraction;
                    const VolumeQuantiles want = SizeDistribution(ph.size).volume_quantiles();
                    pj["requested"] = quantiles_json(want);
                    pj["d50_relative_error"] = got.d50 / want.d50 - 1.0;
                }
        phases[c.materials[m].name] = pj;
    }
    q["phases"] = phases;
    return q;
}

std::string quality_summary(const nlohmann::json& q) {
    std::string s;
    auto num = [&](const char* key) { return q.contains(key) ? q[key].get<double>() : std::nan(""); };
    s += fmt::format("specimen: {} particles, relative density {:.4f}", q["count"].get<std::size_t>(),
                     num("relative_density"));
    if (q.contains("target_relative_density"))
        s += fmt::format(" (target {:.4f})", num("target_relative_density"));
    s += fmt::format(", overlap mean {:.2e} max {:.2e} (of the smaller radius)\n",
                     q["overlap"]["mean"].get<double>(), q["overlap"]["max"].get<double>());
    s += fmt::format(
        "specimen: coordination number {:.3f} (gap < {:g} of the smaller radius; {:.3f} overlapping), "
        "{:.1f} % without contact\n",
        num("coordination_number"), num("near_contact_gap"), num("coordination_number_touching"),
        100.0 * num("floating_fraction"));
    if (q.contains("fabric")) {
        const auto& ev = q["fabric"]["eigenvalues"];
        s += fmt::format(
            "specimen: fabric eigenvalues {:.4f} {:.4f} {:.4f} (max deviation from 1/3: {:.4f})\n",
            ev[0].get<double>(), ev[1].get<double>(), ev[2].get<double>(),
            q["fabric"]["max_deviation"].get<double>());
    }
    if (q.contains("phase_slabs"))
        s += fmt::format("specimen: phase volume fraction in {} slabs per axis: max deviation {:.4f}\n",
                         q["phase_slabs"]["count"].get<int>(),
                         q["phase_slabs"]["max_deviation"].get<double>());
    for (auto& [name, p] : q["phases"].items()) {
        s += fmt::format("specimen: {}: {} particles, {:.4f} of the solid", name,
                         p["count"].get<std::size_t>(), p["volume_fraction"].get<double>());
        if (p.contains("target_volume_fraction"))
            s += fmt::format(" (target {:.4f})", p["target_volume_fraction"].get<double>());
        const auto& a = p["achieved"];
        s += fmt::format("; d10/d50/d90 by volume {:.3g}/{:.3g}/{:.3g} um", 1e6 * a["d10"].get<double>(),
                         1e6 * a["d50"].get<double>(), 1e6 * a["d90"].get<double>());
        if (p.contains("requested")) {
            const auto& w = p["requested"];
            s += fmt::format(" (requested {:.3g}/{:.3g}/{:.3g})", 1e6 * w["d10"].get<double>(),
                             1e6 * w["d50"].get<double>(), 1e6 * w["d90"].get<double>());
        }
        s += "\n";
    }
    return s;
}

// --- Files -----------------------------------------------------------------------------------

std::string specimen_csv(const std::vector<ParticleRecord>& particles) {
    std::string s = "id,material,x,y,z,radius\n";
    for (const auto& p : particles) {
        csv_append(s, p.id);
        csv_append(s, std::string_view(p.material));
        csv_append(s, p.position);
        csv_append(s, p.radius);
        csv_end_row(s);
    }
    return s;
}

std::string specimen_vtu(const std::vector<ParticleRecord>& particles, const Case& c) {
    std::vector<Vec3> points;
    VtuField radius{"radius", 1, {}};
    VtuIntField material{"material", 1, {}}, id{"id", 1, {}};
    for (const auto& p : particles) {
        points.push_back(p.position);
        radius.values.push_back(p.radius);
        material.values.push_back(c.material_index(p.material));
        id.values.push_back(p.id);
    }
    return points_vtu(points, {radius}, {material, id});
}

void write_specimen_files(RunFolder& folder, const std::vector<ParticleRecord>& particles, const Case& c) {
    folder.record("specimen.csv");
    write_file_atomically(folder.path("specimen.csv"), specimen_csv(particles));
    folder.record("specimen.vtu");
    write_file_atomically(folder.path("specimen.vtu"), specimen_vtu(particles, c));
}

// --- Generation ------------------------------------------------------------------------------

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

    // 4-5. Compaction by growth, then relaxation. Frictionless sliding is undamped, so the run
    // is restarted at rest from the current positions every so often (a quench): that takes the
    // kinetic energy out of the motions the contact dashpots do not reach.
    Case ic = internal_case(c, k, grains, g0, phase_material);
    std::optional<Simulation> sim;
    sim.emplace(ic);
    double base = g0;  // radius of the engine's reference radii, relative to the final ones
    double g = 1.0;    // the engine's radius growth on top of them
    std::uint64_t grow_steps = 0, relax_steps = 0, quenches = 0, since_quench = 0;
    double dt = sim->critical_time_step();
    auto quench = [&] {
        const Particles& p = sim->particles();
        base = std::abs(base * g - 1.0) < 1e-12 ? 1.0 : base * g;
        for (std::size_t i = 0; i < p.size(); ++i) {
            ParticleRecord& r = ic.particles.records[static_cast<std::size_t>(p.id[i])];
            r.position = p.x[i];
            r.radius = base * grains[static_cast<std::size_t>(p.id[i])].radius;
        }
        g = 1.0;
        sim.emplace(ic);
        dt = sim->critical_time_step();
        ++quenches;
        since_quench = 0;
    };
    double rate = kGrowthRateMax;
    Monitor mon;
    double last_report = seconds();
    bool balanced = false;
    for (std::uint64_t step = 0;; ++step) {
        throw_if_interrupted("the specimen generation (compaction)");
        const bool growing = base * g < 1.0;
        if (step % kMonitorEvery == 0) {
            dt = sim->critical_time_step();
            mon = monitor(*sim, dt);
            if (growing)
                rate = mon.mean_overlap > kOverlapTolerance || mon.max_overlap > kMaxOverlapTolerance
                           ? std::max(kGrowthRateMin, 0.7 * rate)
                           : std::min(kGrowthRateMax, 1.1 * rate);
            if (!growing && relax_steps >= kMonitorEvery &&
                (mon.max_overlap < kNegligibleOverlap ||
                 (mon.unbalance < kForceBalance && mon.max_motion < kStillness))) {
                balanced = true;
                break;
            }
            if (!growing && relax_steps >= kMaxRelaxSteps) break;
            if (verbose && seconds() - last_report > 5.0) {
                last_report = seconds();
                fmt::print(
                    stderr,
                    "generate: {} step {}, size {:.4f}, overlap mean {:.2e} max {:.2e}, unbalance {:.2e}, "
                    "{} quenches, {:.0f} s\n",
                    growing ? "compaction" : "relaxation", grow_steps + relax_steps, g * base,
                    mon.mean_overlap, mon.max_overlap, mon.unbalance, quenches, seconds());
            }
        }
        if (growing) {
            g = std::min(1.0 / base, g * (1.0 + rate));
            sim->set_radius_growth(g);
            ++grow_steps;
        } else {
            ++relax_steps;
        }
        sim->advance(dt);
        ++since_quench;
        if (growing && base * g >= 1.0) {
            // Growth done: relax with lightly damped inertial dynamics and quenches.
            for (auto& x : ic.interactions) x.damping_ratio = kRelaxDampingRatio;
            quench();
        } else if (growing
                       ? since_quench >= kQuenchEvery
                       : since_quench >= kQuenchMinInterval && step % kPowerEvery == 0 && power(*sim) < 0.0) {
            quench();
        }
    }
    // A packing that relaxed to no overlap is below its jamming density; one that balanced
    // with overlaps left jammed on the way to the target and starts prestressed.
    const bool jammed = !(mon.max_overlap < kNegligibleOverlap);
    if (verbose) {
        fmt::print(stderr, "generate: compaction {} steps, relaxation {} steps, {} quenches{}, {:.1f} s\n",
                   grow_steps, relax_steps, quenches,
                   balanced ? "" : " (step limit reached before the forces balanced)", seconds() - t_insert);
        if (jammed)
            fmt::print(stderr,
                       "generate: warning: the packing jammed before reaching relative density {}: "
                       "overlaps of up to {:.2g} of the smaller radius remain and the specimen starts "
                       "prestressed; a lower relative_density (or a wider die) packs without them\n",
                       gen.relative_density, mon.max_overlap);
    }

    // Result: records by id, positions wrapped into a periodic box.
    GeneratedSpecimen out;
    const Particles& p = sim->particles();
    out.particles.resize(n);
    for (std::size_t i = 0; i < p.size(); ++i) {
        const auto id = static_cast<std::size_t>(p.id[i]);
        ParticleRecord& r = out.particles[id];
        r.id = p.id[i];
        r.material = phase_material[grains[id].phase];
        r.position = p.x[i];
        sim->box().wrap(r.position);
        r.radius = grains[id].radius;
    }
    updated.particles.records = out.particles;
    updated.particles.generate.reset();
    updated.particles.file.clear();
    out.updated_case = std::move(updated);

    out.quality = specimen_quality(out.particles, out.updated_case, &gen);
    out.quality["seed"] = seed;
    out.quality["generation"] = {{"seconds", seconds()},
                                 {"insertion_seconds", t_insert},
                                 {"insertion_relative_density", insertion_density},
                                 {"compaction_steps", grow_steps},
                                 {"relaxation_steps", relax_steps},
                                 {"forces_balanced", balanced},
                                 {"jammed", jammed},
                                 {"unbalanced_force_ratio", mon.unbalance},
                                 {"threads", omp_get_max_threads()}};
    if (verbose)
        fmt::print(stderr, "{}generate: done in {:.1f} s\n", quality_summary(out.quality), seconds());
    return out;
}

}  // namespace sdem
