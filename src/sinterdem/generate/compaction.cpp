#include "sinterdem/generate/compaction.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/engine/simulation.hpp"

namespace sdem::generation {

namespace {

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

}  // namespace

Compaction compact(const Case& c, const Container& k, const std::vector<Grain>& grains, double g0,
                   const std::vector<std::string>& phase_material, bool verbose,
                   const std::function<double()>& seconds) {
    // Growth, then relaxation. Frictionless sliding is undamped, so the run is restarted at rest
    // from the current positions every so often (a quench): that takes the kinetic energy out of
    // the motions the contact dashpots do not reach.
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
    Compaction out;
    out.grow_steps = grow_steps;
    out.relax_steps = relax_steps;
    out.quenches = quenches;
    out.balanced = balanced;
    out.jammed = !(mon.max_overlap < kNegligibleOverlap);
    out.max_overlap = mon.max_overlap;
    out.unbalance = mon.unbalance;
    const Particles& p = sim->particles();
    out.particles.resize(grains.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        const auto id = static_cast<std::size_t>(p.id[i]);
        ParticleRecord& r = out.particles[id];
        r.id = p.id[i];
        r.material = phase_material[grains[id].phase];
        r.position = p.x[i];
        sim->box().wrap(r.position);
        r.radius = grains[id].radius;
    }
    return out;
}

}  // namespace sdem::generation
