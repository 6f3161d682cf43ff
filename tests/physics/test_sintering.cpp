// Sintering through the engine, against closed forms (docs/sintering.md; design checks C.3, C.5,
// C.7, C.10): free sintering of two spheres, the a_max stop, thermal expansion, mass-scaling
// invariance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/generate/specimen.hpp"
#include "sinterdem/io/case_reader.hpp"
#include "support/rig.hpp"

namespace {

using sdem::Simulation;
using sdem::Vec3;

constexpr double kR = 5e-6;    // NiAl radius [m]
constexpr double kT = 1673.0;  // 1400 °C

sdem::SinteringConfig nial_sintering(double dihedral = 147.0) {
    sdem::SinteringConfig s = rig::table1_nial_nial();
    s.onset_temperature = 1273.0;
    s.dihedral_angle = dihedral;
    return s;
}

// Two NiAl spheres (radii kR and r2) overlapping so that a = a0 at activation, held at 1400 °C
// for `duration`.
sdem::Case two_spheres(double a0, double duration, std::optional<double> mass_scaling,
                       double dihedral = 147.0, double alpha = 0.0, double r2 = kR) {
    sdem::Case c = rig::base_case(duration);
    c.stages[0].temperature_start = c.stages[0].temperature_end = kT;
    c.materials.push_back(rig::material("NiAl", 5910.0, 183e9, 0.34));
    c.materials.back().thermal_expansion = alpha;
    auto ic = rig::restitution("NiAl", "NiAl", 0.5, 0.3);
    ic.sintering = nial_sintering(dihedral);
    c.interactions.push_back(ic);
    const double u0 = a0 * a0 / (4.0 * kR * r2 / (kR + r2));  // a^2 = 4 R* u
    c.particles.records.push_back(rig::particle(1, "NiAl", {0, 0, 0}, kR));
    c.particles.records.push_back(rig::particle(2, "NiAl", {kR + r2 - u0, 0, 0}, r2));
    c.simulation.mass_scaling = mass_scaling;  // nullopt: "auto"
    c.simulation.time_step = std::nullopt;
    return c;
}

double neck_radius(const Simulation& sim) {
    const auto& pc = sim.pair_contacts();
    const auto& p = sim.particles();
    for (std::size_t k = 0; k < sim.pairs().size(); ++k)
        if (pc.state[k] != sdem::kFrictional)
            return pc.neck_radius[k] * (p.radius[sim.pairs().owner[k]] + p.radius[sim.pairs().partner[k]]);
    return 0.0;
}

// Runs the case with its automatic time step; calls f(sim) after every step.
template <class F>
void run(Simulation& sim, double until, F&& f) {
    rig::ThreadScope one(1);  // two particles: threads would only wait for each other
    const auto& given = sim.config().simulation.time_step;
    if (given) {
        while (sim.time() < until) {
            sim.advance(std::min(*given, until - sim.time() + 1e-15));
            f(sim);
        }
        return;
    }
    double dt = sim.critical_time_step();
    std::uint64_t k = 0;
    while (sim.time() < until) {
        if (++k % 100 == 0) dt = sim.critical_time_step();
        sim.advance(std::min(dt, until - sim.time() + 1e-15));
        f(sim);
    }
}

// Inertia-free neck growth of two spheres, paper Eq. 4–7 with a^2 = 4 R* u and the Maxwell
// spring carrying the sintering force: eta du/dt = F_sint with du/dt = a (da/dt) / (2 R*), so
// da/dt = 16 R* D_eff F_sint(a) / (pi a^5) (equal spheres: 8 r D_eff F_sint / (pi a^5), design C.3).
// Time to grow from a1 to a2, by Simpson's rule on 2000 intervals.
// With an external compressive force F on the pair the spring carries F_sint + F (paper Eq. 3:
// F_M = F_sint + F in equilibrium), so the same integral holds with F_sint + F.
// r_bar: the radius in Eq. 7 (the default 2R* = r for equal spheres; R* = r/2 with
// driving_force_radius = "effective"); r_star: R* of the pair.
double closed_form_time(double a1, double a2, double dihedral = 147.0, double external_force = 0.0,
                        double r_bar = kR, double r_star = 0.5 * kR) {
    const sdem::SinteringConfig s = nial_sintering(dihedral);
    const double d = sdem::effective_diffusion(s, kT);
    auto rate_inv = [&](double a) {
        return sdem::kPi * std::pow(a, 5) /
               (16.0 * r_star * d * (sdem::sintering_force(s, r_bar, a) + external_force));
    };
    const int n = 2000;
    const double h = (a2 - a1) / n;
    double sum = rate_inv(a1) + rate_inv(a2);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * rate_inv(a1 + i * h);
    return sum * h / 3.0;
}

TEST(Sintering, FreeSinteringOfTwoSpheresFollowsTheInertiaFreeLaw) {
    // Times at which the DEM neck passes 0.15 r, 0.2 r, 0.25 r, 0.3 r against the closed form from
    // 0.15 r; neck radius within 1 % means time within ~6 % (a ~ t^{1/6}), checked as 1 % on a.
    Simulation sim(two_spheres(0.1 * kR, 400.0, std::nullopt));
    const double marks[] = {0.15, 0.2, 0.25, 0.3};
    double t_mark[4] = {-1, -1, -1, -1};
    run(sim, 400.0, [&](const Simulation& s) {
        const double a = neck_radius(s) / kR;
        for (int m = 0; m < 4; ++m)
            if (t_mark[m] < 0 && a >= marks[m]) t_mark[m] = s.time();
    });
    ASSERT_GT(t_mark[3], 0.0) << "the neck never reached 0.3 r";
    for (int m = 1; m < 4; ++m) {
        const double dt_dem = t_mark[m] - t_mark[0];
        const double dt_law = closed_form_time(0.15 * kR, marks[m] * kR);
        // Neck radius the law gives at the DEM time, by inverting t(a) with bisection.
        double lo = 0.15 * kR, hi = 0.5 * kR;
        for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (lo + hi);
            (closed_form_time(0.15 * kR, mid) < dt_dem ? lo : hi) = mid;
        }
        std::printf("a = %.2f r: DEM %.2f s, law %.2f s after 0.15 r; law's a at the DEM time %.4f r\n",
                    marks[m], dt_dem, dt_law, lo / kR);
        EXPECT_NEAR(lo / (marks[m] * kR), 1.0, 0.01);
    }
    // Growth exponent d ln a / d ln t near 1/6 (Coble-type grain-boundary law), with t counted
    // from the virtual origin a = 0 of the law.
    const double t1 = closed_form_time(1e-4 * kR, 0.2 * kR), t2 = closed_form_time(1e-4 * kR, 0.3 * kR);
    const double exponent = std::log(0.3 / 0.2) / std::log(t2 / t1);
    EXPECT_NEAR(exponent, 1.0 / 6.0, 0.01);
}

// Neck radius the inertia-free law gives `elapsed` seconds after a1 (bisection on t(a)).
double closed_form_radius(double a1, double elapsed, double external_force = 0.0) {
    double lo = a1, hi = 0.5 * kR;
    for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (closed_form_time(a1, mid, 147.0, external_force) < elapsed ? lo : hi) = mid;
    }
    return lo;
}

// Time the engine's neck takes to grow from 0.15 kR to 0.25 kR with the given r̄ choice; the
// run lasts a little longer than the law needs from the activation at 0.1 kR.
double engine_growth_time(sdem::SinteringConfig::DrivingForceRadius choice, double r2,
                          double law_from_activation) {
    const double duration = 1.1 * law_from_activation + 5.0;
    sdem::Case c = two_spheres(0.1 * kR, duration, std::nullopt, 147.0, 0.0, r2);
    c.interactions[0].sintering->driving_force_radius = choice;
    c.simulation.time_step = duration / 3e4;  // the automatic mass scaling follows the given step
    Simulation sim(c);
    double t1 = -1.0, t2 = -1.0;
    run(sim, duration, [&](const Simulation& s) {
        const double a = neck_radius(s) / kR;
        if (t1 < 0 && a >= 0.15) t1 = s.time();
        if (t2 < 0 && a >= 0.25) t2 = s.time();
    });
    EXPECT_GT(t2, 0.0) << "the neck never reached 0.25 r";
    return t2 - t1;
}

TEST(Sintering, DrivingForceRadiusOfEachChoiceFollowsItsLaw) {
    // Eq. 7's r̄ through the engine: neck growth from 0.15 kR to 0.25 kR against the inertia-free
    // law with that r̄, for equal spheres (r̄ = r for the default 2R*, r/2 for R*) and for spheres
    // of kR and kR/2 (2R* = 2kR/3, r_min = kR/2). The law with half the radius is far enough off
    // (the first term of Eq. 7 dominates) that a wrong radius fails.
    using R = sdem::SinteringConfig::DrivingForceRadius;
    struct Choice {
        R choice;
        double r2;
        const char* name;
    };
    for (const Choice& c : {Choice{R::Harmonic, kR, "harmonic"}, Choice{R::Effective, kR, "effective"},
                            Choice{R::Harmonic, 0.5 * kR, "harmonic"}, Choice{R::Min, 0.5 * kR, "min"}}) {
        const double r_star = kR * c.r2 / (kR + c.r2);
        const double r_bar = c.choice == R::Harmonic    ? 2.0 * r_star
                             : c.choice == R::Effective ? r_star
                                                        : c.r2;
        const double law = closed_form_time(0.15 * kR, 0.25 * kR, 147.0, 0.0, r_bar, r_star);
        const double half = closed_form_time(0.15 * kR, 0.25 * kR, 147.0, 0.0, 0.5 * r_bar, r_star);
        const double dem = engine_growth_time(
            c.choice, c.r2, closed_form_time(0.1 * kR, 0.25 * kR, 147.0, 0.0, r_bar, r_star));
        std::printf("r2 = %.2f r, %-9s: DEM %.3f s, law %.3f s (with r̄/2: %.3f s)\n", c.r2 / kR, c.name, dem,
                    law, half);
        EXPECT_NEAR(dem / law, 1.0, 0.02) << c.name << ", r2 = " << c.r2;
        EXPECT_GT(half, 1.5 * law);
    }
}

TEST(Sintering, PressureAssistedPairFollowsTheInertiaFreeLaw) {
    // Two NiAl spheres stacked on the floor under a pressure-controlled punch that pushes with
    // F = 5 F_sint(0.15 r): the neck grows as the law with F_sint + F, so the punch servo must
    // follow the creep without a lagging force. Compared from a = 0.15 r on, against the law.
    const double a0 = 0.1 * kR, duration = 150.0;
    const double u0 = a0 * a0 / (2.0 * kR);
    const double force = 5.0 * sdem::sintering_force(nial_sintering(), kR, 0.15 * kR);
    sdem::Case c = rig::base_case(duration);
    c.stages[0].temperature_start = c.stages[0].temperature_end = kT;
    c.materials.push_back(rig::material("NiAl", 5910.0, 183e9, 0.34));
    c.materials.push_back(rig::rigid_material("steel"));
    auto ic = rig::restitution("NiAl", "NiAl", 0.5, 0.3);
    ic.sintering = nial_sintering();
    c.interactions.push_back(ic);
    c.interactions.push_back(rig::restitution("NiAl", "steel", 0.5, 0.0));
    c.particles.records.push_back(rig::particle(1, "NiAl", {0, 0, kR}, kR));
    c.particles.records.push_back(rig::particle(2, "NiAl", {0, 0, 3.0 * kR - u0}, kR));
    const double area = 1e-10;  // m^2: the pressure is F / area
    c.walls.push_back(rig::plane("floor", "steel", {0, 0, 0}, {0, 0, 1}));
    c.walls.push_back(rig::plane("punch", "steel", {0, 0, 4.0 * kR - u0}, {0, 0, -1}));
    c.walls.back().area = area;
    sdem::WallControl press;
    press.mode = sdem::WallControl::Mode::Pressure;
    press.pressure_start = press.pressure_end = force / area;
    c.stages[0].walls["punch"] = press;
    c.simulation.mass_scaling = std::nullopt;
    c.simulation.time_step = duration / 3e4;
    Simulation sim(c);
    double t0 = -1.0, worst_force = 0.0;
    std::vector<std::pair<double, double>> samples;  // (time since 0.15 r, a)
    run(sim, duration, [&](const Simulation& s) {
        const double a = neck_radius(s);
        if (t0 < 0 && a >= 0.15 * kR) t0 = s.time();
        if (t0 < 0) return;
        if (s.time() - t0 > 20.0)  // the servo has taken up the creep rate
            worst_force = std::max(worst_force, std::abs(s.walls()[1].normal_force / force - 1.0));
        if (samples.empty() || s.time() - t0 >= static_cast<double>(samples.size()) * 20.0)
            samples.emplace_back(s.time() - t0, a);
    });
    ASSERT_GT(t0, 0.0) << "the neck never reached 0.15 r";
    ASSERT_GE(samples.size(), 4u);
    // Without the load the neck would be much smaller: the test sees the pressure.
    EXPECT_GT(closed_form_radius(0.15 * kR, samples.back().first, force) /
                  closed_form_radius(0.15 * kR, samples.back().first),
              1.05);
    for (const auto& [t, a] : samples) {
        const double law = closed_form_radius(0.15 * kR, t, force);
        std::printf("t = %6.1f s: a = %.5f r, law %.5f r\n", t, a / kR, law / kR);
        EXPECT_NEAR(a / law, 1.0, 0.01);
    }
    EXPECT_LT(worst_force, 0.01) << "the punch force strayed from its target while the pair crept";
}

// NiAl and Al2O3 (Table 1 elasticity and expansion) with sintering NiAl-NiAl necks, NiAl-Al2O3
// necks without the driving force (onset 1373 K) and Al2O3-Al2O3 contacts that do not sinter;
// damping ratio 0.3, friction 0.3. The caller adds particles.
sdem::Case two_phase_case(std::vector<sdem::StageConfig> stages, double time_step,
                          sdem::NeckElasticity model = sdem::SinteringConfig{}.neck_elasticity) {
    sdem::Case c = rig::base_case();
    c.stages = std::move(stages);
    c.materials.push_back(rig::material("NiAl", 5910.0, 183e9, 0.34));
    c.materials.back().thermal_expansion = 11.5e-6;
    c.materials.push_back(rig::material("Al2O3", 3970.0, 404e9, 0.232));
    c.materials.back().thermal_expansion = 7.4e-6;
    auto like = rig::damping_ratio("NiAl", "NiAl", 0.3, 0.3);
    like.sintering = nial_sintering();
    auto mixed = rig::damping_ratio("NiAl", "Al2O3", 0.3, 0.3);
    mixed.sintering = nial_sintering();
    mixed.sintering->onset_temperature = 1373.0;
    mixed.sintering->driving_force = false;
    like.sintering->neck_elasticity = mixed.sintering->neck_elasticity = model;
    c.interactions.push_back(like);
    c.interactions.push_back(mixed);
    c.interactions.push_back(rig::damping_ratio("Al2O3", "Al2O3", 0.3, 0.3));
    c.simulation.mass_scaling = std::nullopt;
    c.simulation.time_step = time_step;
    return c;
}

// Runs every stage of the case at its given step, re-choosing the "auto" mass scaling every 100
// steps as the runner does (it follows the stiffening bonds); after_step(sim) after each step,
// after_stage(sim, stage) at each stage end.
template <class AfterStep, class AfterStage>
void run_stages(Simulation& sim, AfterStep&& after_step, AfterStage&& after_stage) {
    rig::ThreadScope one(1);
    const auto& c = sim.config();
    const double dt = *c.simulation.time_step;
    double t_end = 0.0;
    for (std::size_t k = 0; k < c.stages.size(); ++k) {
        sim.begin_stage(k, t_end);
        t_end += c.stages[k].duration;
        for (std::uint64_t step = 0; sim.time() < t_end - 1e-9; ++step) {
            if (step % 100 == 0) sim.adapt_mass_scaling();
            sim.advance(std::min(dt, t_end - sim.time()));
            after_step(std::as_const(sim));
        }
        after_stage(std::as_const(sim), c.stages[k]);
    }
}

// An FCC cluster of 13 equal spheres (a centre of `centre_material` and its 12 NiAl neighbours),
// sintered briefly at 1400 °C, cooled to 1000 K (below every onset: the necks become bonds) and
// reheated to 1200 K, still below the onsets. With 36 bonds on 13 bodies (33 degrees of freedom)
// the cluster is statically indeterminate: if the bond lengths do not all scale alike, the bonds
// must take up the difference. Returns the largest change of a bond force during the reheating.
double cluster_bond_force_change_on_reheating(const char* centre_material, sdem::NeckElasticity model) {
    std::vector<sdem::StageConfig> stages{
        rig::stage("sinter", 20.0, kT), rig::stage("cool", 40.0, kT), rig::stage("rest", 20.0, 1000.0),
        rig::stage("reheat", 40.0, 1000.0), rig::stage("rest again", 20.0, 1200.0)};
    stages[1].temperature_end = 1000.0;
    stages[3].temperature_end = 1200.0;
    sdem::Case c = two_phase_case(std::move(stages), 140.0 / 5e4, model);
    const double d = 2.0 * kR * (1.0 - 0.0025);  // a = 0.1 r at activation
    const double h = d / std::sqrt(2.0);
    c.particles.records.push_back(rig::particle(0, centre_material, {0, 0, 0}, kR));
    int id = 1;
    for (int a = -1; a <= 1; a += 2)
        for (int b = -1; b <= 1; b += 2) {
            c.particles.records.push_back(rig::particle(id++, "NiAl", {a * h, b * h, 0}, kR));
            c.particles.records.push_back(rig::particle(id++, "NiAl", {a * h, 0, b * h}, kR));
            c.particles.records.push_back(rig::particle(id++, "NiAl", {0, a * h, b * h}, kR));
        }
    Simulation sim(c);
    std::vector<double> before;
    run_stages(
        sim, [](const Simulation&) {},
        [&](const Simulation& s, const sdem::StageConfig& st) {
            if (st.name == "rest") before = s.pair_contacts().normal_elastic;
        });
    const auto& pc = sim.pair_contacts();
    EXPECT_EQ(sim.neighbor_builds(), 1u)
        << "the pair list was rebuilt: bond forces cannot be compared by index";
    int bonds = 0;
    double change = 0.0;
    for (std::size_t k = 0; k < sim.pairs().size(); ++k) {
        if (!pc.touching[k]) continue;
        bonds += pc.state[k] == sdem::kBond;
        change = std::max(change, std::abs(pc.normal_elastic[k] - before.at(k)));
    }
    EXPECT_EQ(bonds, 36) << "every contact of the cluster must have become a bond";
    return change;
}

void expect_heated_single_phase_bonded_cluster_stays_stress_free(sdem::NeckElasticity model) {
    // The NiAl cluster scales uniformly with T: reheating adds no bond force (beyond the tiny
    // rescaling of what the bonds already carry). With an Al2O3 centre the mismatch (11.5e-6 vs
    // 7.4e-6 1/K over 200 K) must load the bonds: the test can fail.
    const double single = cluster_bond_force_change_on_reheating("NiAl", model);
    const double mixed = cluster_bond_force_change_on_reheating("Al2O3", model);
    // Scale: a bond of R* = r/2 and a = 0.1 r compressed by half the mismatch 4.1e-6 x 200 K of r,
    // with the model's spring.
    const double e_star = 1.0 / ((1 - 0.34 * 0.34) / 183e9 + (1 - 0.232 * 0.232) / 404e9);
    const double du = 0.5 * 4.1e-6 * 200.0 * kR;
    const double scale = sdem::neck_normal_spring(model, e_star, 0.5 * kR, 0.1 * kR, du).force;
    std::printf(
        "largest bond-force change on reheating: NiAl cluster %.3g N, Al2O3 centre %.3g N (scale %.3g N)\n",
        single, mixed, scale);
    EXPECT_LT(single, 1e-3 * scale);
    EXPECT_GT(mixed, 0.1 * scale);
}

TEST(Sintering, HeatedSinglePhaseBondedClusterStaysStressFreeDisc) {
    expect_heated_single_phase_bonded_cluster_stays_stress_free(sdem::NeckElasticity::Disc);
}

TEST(Sintering, HeatedSinglePhaseBondedClusterStaysStressFreeHertz) {
    expect_heated_single_phase_bonded_cluster_stays_stress_free(sdem::NeckElasticity::Hertz);
}

void expect_free_bonded_pair_follows_both_expansions_without_force(sdem::NeckElasticity model) {
    // A bonded NiAl-Al2O3 pair (u_v frozen relative to r_i + r_j) cooled by 400 K and heated back:
    // a free pair is statically determinate, so the bond carries no force and the centre distance
    // is (r_NiAl(T) + r_Al2O3(T)) (1 - u_v / (r_i + r_j)) at every temperature.
    std::vector<sdem::StageConfig> stages{rig::stage("sinter", 20.0, kT), rig::stage("cool", 60.0, kT),
                                          rig::stage("settle", 20.0, 1273.0)};
    stages[1].temperature_end = 1273.0;
    sdem::Case c = two_phase_case(std::move(stages), 100.0 / 4e4, model);
    const double r2 = 0.5 * kR;
    c.particles.records.push_back(rig::particle(1, "NiAl", {0, 0, 0}, kR));
    c.particles.records.push_back(rig::particle(2, "Al2O3", {(kR + r2) * (1.0 - 0.01), 0, 0}, r2));
    Simulation sim(c);
    double uv_rel = -1.0;
    run_stages(
        sim,
        [&](const Simulation& s) {
            if (uv_rel < 0 && s.pair_contacts().state[0] == sdem::kBond)
                uv_rel = s.pair_contacts().viscous_overlap[0];
        },
        [](const Simulation&, const sdem::StageConfig&) {});
    ASSERT_GT(uv_rel, 0.0) << "the neck never became a bond";
    const auto a = rig::state_of(sim, 1), b = rig::state_of(sim, 2);
    const double r_sum = a.radius + b.radius;
    EXPECT_NEAR(a.radius, kR * (1.0 + 11.5e-6 * (1273.0 - 293.0)), 1e-15);
    EXPECT_NEAR(b.radius, r2 * (1.0 + 7.4e-6 * (1273.0 - 293.0)), 1e-15);
    EXPECT_NEAR(sdem::norm(b.x - a.x) / (r_sum * (1.0 - uv_rel)), 1.0, 1e-9);
    const double hertz_scale = 1e-3 * sdem::sintering_force(nial_sintering(), kR / 3.0, 0.1 * kR);
    EXPECT_LT(std::abs(sim.pair_contacts().normal_elastic[0]), hertz_scale);
    EXPECT_LT(sdem::norm(sim.pair_contacts().tangential[0]), hertz_scale);
}

TEST(Sintering, FreeBondedNiAlAl2O3PairFollowsBothExpansionsWithoutForceDisc) {
    expect_free_bonded_pair_follows_both_expansions_without_force(sdem::NeckElasticity::Disc);
}

TEST(Sintering, FreeBondedNiAlAl2O3PairFollowsBothExpansionsWithoutForceHertz) {
    expect_free_bonded_pair_follows_both_expansions_without_force(sdem::NeckElasticity::Hertz);
}

// A simple cubic lattice of 27 bonded NiAl spheres (radius r at 1400 °C, spacing d = 2r − u0, neck
// a0 = 0.1 r) filling a periodic box of 3d: the necks form and relax at 1400 °C without driving
// force (no flow but the relaxation of the Maxwell element: the bonds end stress-free at spacing d),
// then the temperature drops to T1 = 1200 K, below the onset. The radii shrink, the box does not:
// the lattice is strained by ε = 1 − r(T1)/r (uniform tension; by symmetry no particle moves).
// Each particle owns one bond along x of elastic overlap x = −ε d, and the RVE stress is
//   σ_xx = σ_yy = σ_zz = −F_n(x)/d^2   (Eq. 18: L = d, V = d^3 per particle, F_n > 0 repulsive),
// which for the disc is C11 ε with C11 = k_n/d = 2 E* a(T1)/d (a scaled with the radii) and C12 = 0
// (a bond along x carries no force for a strain along y), for Hertz the nonlinear
// 4/3 E* sqrt(R*) (ε d)^{3/2}/d^2 (no stiffness at the stress-free state).
void expect_simple_cubic_lattice_has_its_closed_form_stress(sdem::NeckElasticity model) {
    const double t1 = 1200.0, alpha = 11.5e-6;
    std::vector<sdem::StageConfig> stages{rig::stage("sinter", 200.0, kT), rig::stage("bond", 0.5, t1)};
    sdem::Case c = rig::base_case();
    c.stages = stages;
    c.materials.push_back(rig::material("NiAl", 5910.0, 183e9, 0.34));
    c.materials.back().thermal_expansion = alpha;
    c.materials.back().reference_temperature = kT;  // r = kR at 1400 °C
    auto ic = rig::damping_ratio("NiAl", "NiAl", 0.3, 0.3);
    ic.sintering = nial_sintering();
    ic.sintering->driving_force = false;
    ic.sintering->neck_elasticity = model;
    c.interactions.push_back(ic);
    const double a0 = 0.1 * kR, u0 = a0 * a0 / (2.0 * kR), d = 2.0 * kR - u0;
    const int m = 3;
    c.domain.present = true;
    c.domain.min = {0, 0, 0};
    c.domain.max = {m * d, m * d, m * d};
    c.domain.periodic = {true, true, true};
    int id = 0;
    for (int iz = 0; iz < m; ++iz)
        for (int iy = 0; iy < m; ++iy)
            for (int ix = 0; ix < m; ++ix)
                c.particles.records.push_back(
                    rig::particle(++id, "NiAl", {(ix + 0.5) * d, (iy + 0.5) * d, (iz + 0.5) * d}, kR));
    c.simulation.mass_scaling = std::nullopt;
    c.simulation.time_step = 200.5 / 4010.0;
    Simulation sim(c);
    run_stages(
        sim, [](const Simulation&) {}, [](const Simulation&, const sdem::StageConfig&) {});
    const auto& pc = sim.pair_contacts();
    int bonds = 0;
    for (std::size_t k = 0; k < sim.pairs().size(); ++k)
        bonds += pc.touching[k] && pc.state[k] == sdem::kBond;
    ASSERT_EQ(bonds, 3 * m * m * m);
    const double r1 = kR * (1.0 + alpha * (t1 - kT));
    const double eps = 1.0 - r1 / kR, x = -eps * d;
    const double e_star = sdem::effective_young_modulus(183e9, 0.34, 183e9, 0.34);
    const double a1 = a0 * r1 / kR;
    const double f = sdem::neck_normal_spring(model, e_star, 0.5 * r1, a1, x).force;
    const double closed = -f / (d * d);
    const sdem::Mat3 s = sdem::rve_stress_from_contacts(sim).total;
    std::printf("simple cubic lattice, strain %.3e: sigma_xx/yy/zz %.6g/%.6g/%.6g Pa, closed form %.6g Pa",
                eps, s.m[0][0], s.m[1][1], s.m[2][2], closed);
    if (model == sdem::NeckElasticity::Disc)
        std::printf(" (C11 = 2 E* a/d = %.4g GPa)", 2.0 * e_star * a1 / d * 1e-9);
    std::printf("\n");
    ASSERT_GT(closed, 0.0);
    // The bonds relaxed at 1400 °C to within 1e-6 of the strained force (Maxwell decay over 200 s:
    // exponential for the disc, F ~ t^-3 for the Hertz spring, whose stiffness vanishes with F).
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.m[k][k], closed, 1e-6 * closed) << k;
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q)
            if (p != q) {
                EXPECT_NEAR(s.m[p][q], 0.0, 1e-9 * closed) << p << q;
            }
}

TEST(Sintering, SimpleCubicBondedLatticeHasTheClosedFormStressDisc) {
    expect_simple_cubic_lattice_has_its_closed_form_stress(sdem::NeckElasticity::Disc);
}

TEST(Sintering, SimpleCubicBondedLatticeHasTheClosedFormStressHertz) {
    expect_simple_cubic_lattice_has_its_closed_form_stress(sdem::NeckElasticity::Hertz);
}

// The 13-sphere FCC cluster with an Al2O3 centre and two Al2O3 neighbours (no symmetry left), cooled
// from 1400 °C through the mixed onset (1373 K) and the NiAl–NiAl onset (1273 K): the mismatch loads
// the cluster, whose necks creep and carry normal and shear forces. At the step where a neck becomes
// a bond neither force may jump: the change over that step stays within 1 % of the largest force of
// its kind there (a reset of the shear history would change it by 100 %); per step the forces move
// by about 0.1-0.5 % in this cooling.
TEST(Sintering, NeckBecomesABondWithoutAForceJump) {
    std::vector<sdem::StageConfig> stages{rig::stage("sinter", 10.0, kT), rig::stage("cool", 60.0, kT)};
    stages[1].temperature_end = 1200.0;
    sdem::Case c = two_phase_case(std::move(stages), 70.0 / 2e4);
    const double d = 2.0 * kR * (1.0 - 0.0025);
    const double h = d / std::sqrt(2.0);
    c.particles.records.push_back(rig::particle(0, "Al2O3", {0, 0, 0}, kR));
    int id = 1;
    for (int a = -1; a <= 1; a += 2)
        for (int b = -1; b <= 1; b += 2) {
            const char* mat = id == 1 || id == 5 ? "Al2O3" : "NiAl";
            c.particles.records.push_back(rig::particle(id++, mat, {a * h, b * h, 0}, kR));
            c.particles.records.push_back(rig::particle(id++, "NiAl", {a * h, 0, b * h}, kR));
            c.particles.records.push_back(rig::particle(id++, "NiAl", {0, a * h, b * h}, kR));
        }
    Simulation sim(c);
    std::vector<std::uint8_t> state_before;
    std::vector<double> fn_before;
    std::vector<Vec3> ft_before;
    double max_fn = 0.0, max_ft = 0.0, jump_fn = 0.0, jump_ft = 0.0;
    int switches = 0;
    run_stages(
        sim,
        [&](const Simulation& s) {
            const auto& pc = s.pair_contacts();
            if (state_before.size() == s.pairs().size())
                for (std::size_t k = 0; k < state_before.size(); ++k)
                    if (state_before[k] == sdem::kNeck && pc.state[k] == sdem::kBond) {
                        ++switches;
                        // The forces the neck carried into the switch.
                        max_fn = std::max(max_fn, std::abs(fn_before[k]));
                        max_ft = std::max(max_ft, sdem::norm(ft_before[k]));
                        jump_fn = std::max(jump_fn, std::abs(pc.normal_elastic[k] - fn_before[k]));
                        jump_ft = std::max(jump_ft, sdem::norm(pc.tangential[k] - ft_before[k]));
                    }
            state_before = pc.state;
            fn_before = pc.normal_elastic;
            ft_before = pc.tangential;
        },
        [](const Simulation&, const sdem::StageConfig&) {});
    ASSERT_EQ(sim.neighbor_builds(), 1u) << "the pair list was rebuilt: forces cannot be compared by index";
    std::printf(
        "%d necks became bonds; largest normal / shear force there %.3g / %.3g N, largest change over the "
        "switching step %.3g / %.3g N\n",
        switches, max_fn, max_ft, jump_fn, jump_ft);
    ASSERT_GT(switches, 30);
    ASSERT_GT(max_ft, 1e-2 * max_fn) << "no shear force at the switch: the test would not see a reset";
    EXPECT_LT(jump_fn, 1e-2 * max_fn);
    EXPECT_LT(jump_ft, 1e-2 * max_ft);
}

TEST(Sintering, NeckStopsAtTheEquilibriumRadius) {
    // Eq. 8: a_max = r_min sin(Psi/2); with Psi = 34° it is 0.292 r, reached in about 2500 s.
    // Afterwards u_v is frozen and the force is Hertz on u - u_v (continuous).
    const double dihedral = 34.0, a_max = kR * std::sin(0.5 * dihedral * sdem::kPi / 180.0);
    sdem::Case c = two_spheres(0.2 * kR, 3500.0, std::nullopt, dihedral);
    c.simulation.time_step = 3500.0 / 2e4;  // the automatic mass scaling follows the given step
    Simulation sim(c);
    double uv_at_stop = -1.0, t_stop = -1.0, max_a = 0.0;
    run(sim, 3500.0, [&](const Simulation& s) {
        const double a = neck_radius(s);
        max_a = std::max(max_a, a);
        if (t_stop < 0 && a >= a_max * (1.0 - 1e-12)) {
            t_stop = s.time();
            uv_at_stop = s.pair_contacts().viscous_overlap[0];
        }
    });
    ASSERT_GT(t_stop, 0.0) << "a_max was not reached, largest a/r " << max_a / kR;
    EXPECT_NEAR(max_a / a_max, 1.0, 1e-12);
    EXPECT_EQ(sim.pair_contacts().viscous_overlap[0], uv_at_stop);  // frozen
    EXPECT_EQ(sim.pair_contacts().normal_sintering[0], 0.0);
}

// A NiAl-Al2O3 pair (mixed necks: no driving force, onset 1373 K) overlapping so far that its
// neck enters equilibrium at activation (a = a_max exactly), then taken through cooling and heating
// above the onset, below it (a bond) and back above it. a / (r_i + r_j) is stored, a_max = r_min
// sin(Psi/2) follows the smaller particle: when the smaller one is Al2O3, cooling lowers a / a_max
// (7.4e-6 against the pair's mean expansion); when it is NiAl, heating does. Neither may reopen the
// flow: u_v stays as stored to the bit, F_sint stays 0, the flag stays set.
void equilibrium_neck_stays_in_equilibrium(const char* small, const char* large) {
    std::vector<sdem::StageConfig> stages{rig::stage("settle", 40.0, 1573.0),
                                          rig::stage("cool", 60.0, 1573.0), rig::stage("heat", 60.0, 1473.0),
                                          rig::stage("cool below onset", 80.0, 1673.0),
                                          rig::stage("reheat", 80.0, 1000.0)};
    stages[1].temperature_end = 1473.0;
    stages[2].temperature_end = 1673.0;
    stages[3].temperature_end = 1000.0;
    stages[4].temperature_end = 1673.0;
    sdem::Case c = two_phase_case(std::move(stages), 320.0 / 4e4);
    const double r_small = 0.3 * kR, r_large = kR;
    const double r_star = r_small * r_large / (r_small + r_large);
    const double a_max = r_small * std::sin(0.5 * 147.0 * sdem::kPi / 180.0);  // nial_sintering's Psi
    const double u0 = 1.02 * a_max * a_max / (4.0 * r_star);                   // a(u0) just above a_max
    c.particles.records.push_back(rig::particle(1, large, {0, 0, 0}, r_large));
    c.particles.records.push_back(rig::particle(2, small, {r_small + r_large - u0, 0, 0}, r_small));
    Simulation sim(c);
    const auto& pc = sim.pair_contacts();
    double uv_rel = -1.0, a_rel = -1.0, worst_ratio = 1.0, best_ratio = 1.0;
    int checked = 0, necks = 0, bonds = 0;
    run_stages(
        sim,
        [&](const Simulation& s) {
            ASSERT_EQ(s.pairs().size(), 1u);
            const auto a = rig::state_of(s, 1), b = rig::state_of(s, 2);
            const double r_min = std::min(a.radius, b.radius);
            const double a_max_now = r_min * std::sin(0.5 * 147.0 * sdem::kPi / 180.0);
            const double ratio = pc.neck_radius[0] * (a.radius + b.radius) / a_max_now;
            if (uv_rel < 0.0) {
                // The first step: the neck enters equilibrium with a = a_max.
                ASSERT_TRUE(pc.equilibrium[0]) << "the neck did not enter equilibrium at activation";
                EXPECT_NEAR(ratio, 1.0, 1e-15);
                uv_rel = pc.viscous_overlap[0];
                a_rel = pc.neck_radius[0];
                return;
            }
            worst_ratio = std::min(worst_ratio, ratio);
            best_ratio = std::max(best_ratio, ratio);
            EXPECT_TRUE(pc.equilibrium[0]);
            EXPECT_EQ(pc.viscous_overlap[0], uv_rel);
            EXPECT_EQ(pc.neck_radius[0], a_rel);
            EXPECT_EQ(pc.normal_sintering[0], 0.0);
            necks += pc.state[0] == sdem::kNeck;
            bonds += pc.state[0] == sdem::kBond;
            ++checked;
        },
        [](const Simulation&, const sdem::StageConfig&) {});
    std::printf("%s on %s: a / a_max between %.6f and %.6f; %d steps as a neck, %d as a bond\n", small, large,
                worst_ratio, best_ratio, necks, bonds);
    EXPECT_GT(checked, 1000);
    EXPECT_GT(bonds, 100);
    EXPECT_GT(necks, 100);
    // The thermal strains did move a / a_max below 1, so the old comparison would have reopened the flow.
    EXPECT_LT(worst_ratio, 1.0 - 1e-4);
}

TEST(Sintering, EquilibriumNeckStaysInEquilibriumThroughCoolingAndHeating) {
    equilibrium_neck_stays_in_equilibrium("Al2O3", "NiAl");  // cooling lowers a / a_max
    equilibrium_neck_stays_in_equilibrium("NiAl", "Al2O3");  // heating lowers a / a_max
}

TEST(Sintering, LoneParticleExpandsWithTemperature) {
    // r(T) = r0 (1 + alpha (T - T_ref)) along a heating ramp.
    sdem::Case c = rig::base_case(10.0);
    c.stages[0].temperature_start = 293.0;
    c.stages[0].temperature_end = 1673.0;
    c.materials.push_back(rig::material("NiAl", 5910.0, 183e9, 0.34));
    c.materials.back().thermal_expansion = 11.5e-6;
    c.particles.records.push_back(rig::particle(1, "NiAl", {0, 0, 0}, kR));
    c.interactions.push_back(rig::restitution("NiAl", "NiAl", 0.5));
    Simulation sim(c);
    for (int k = 0; k < 10; ++k) {
        sim.advance(0.5);
        const double t_now = 293.0 + (1673.0 - 293.0) * sim.time() / 10.0;
        EXPECT_DOUBLE_EQ(sim.particles().radius[0], kR * (1.0 + 11.5e-6 * (t_now - 293.0)));
    }
}

TEST(Sintering, ResultsDoNotDependOnTheMassScaling) {
    // The automatic mass scaling and 1/100 of it give the same neck within 1 % (design C.10).
    sdem::Case ca = two_spheres(0.1 * kR, 100.0, std::nullopt);
    ca.simulation.time_step = 100.0 / 2e4;  // auto mass scaling for this step
    Simulation a(ca);
    run(a, 100.0, [](const Simulation&) {});
    Simulation b(two_spheres(0.1 * kR, 100.0, a.mass_scaling() / 100.0));  // automatic step: ~10x smaller
    run(b, 100.0, [](const Simulation&) {});
    std::printf("mass scaling %.3g: a = %.5f r; %.3g: a = %.5f r\n", a.mass_scaling(), neck_radius(a) / kR,
                b.mass_scaling(), neck_radius(b) / kR);
    EXPECT_NEAR(neck_radius(b) / neck_radius(a), 1.0, 0.01);
}

}  // namespace

// The neck's viscous shear law takes its eta_t from the case (tangential_viscosity_ratio). Two
// sintering spheres, the second sliding past the first: after one step from a zero shear history
// the tangential force is keep k_t dt v_t with keep = c_t / (c_t + k_t dt), c_t proportional to
// eta_t (docs/sintering-model.md B.2), so eta_t = 0 leaves no shear force and ten times eta_t scales it by
// keep(10 c_t) / keep(c_t); the kinematics up to that force are the same for every eta_t.
TEST(Sintering, NeckShearViscosityComesFromTheCase) {
    rig::ThreadScope one(1);
    const double v = 1e-6;  // m/s, particle 2 along y, across the line of centres
    auto shear_force = [&](double eta_t, double& a, double& dt) {
        sdem::Case c = two_spheres(0.1 * kR, 1.0, 1e12);
        c.interactions[0].sintering->tangential_viscosity_ratio = eta_t;
        c.particles.records[1].velocity = {0, v, 0};
        Simulation sim(c);
        dt = sim.critical_time_step();
        sim.advance(dt);
        a = neck_radius(sim);
        // The tangential part of the force on particle 1: the line of centres has turned by v dt / d,
        // so the normal force has a y component too.
        const rig::ParticleState p1 = rig::state_of(sim, 1), p2 = rig::state_of(sim, 2);
        const sdem::Vec3 n = (1.0 / sdem::norm(p2.x - p1.x)) * (p2.x - p1.x);
        const sdem::Vec3 ft = p1.f - sdem::dot(p1.f, n) * n;
        return sdem::dot(ft, sdem::Vec3{0, 1, 0}) > 0.0 ? sdem::norm(ft) : -sdem::norm(ft);
    };
    double a = 0.0, dt = 0.0, a10 = 0.0, dt10 = 0.0, a0 = 0.0, dt0 = 0.0;
    // eta_t small enough that c_t ~ k_t dt: the spring and the dashpot both count.
    const double f1 = shear_force(1e-4, a, dt);
    const double f10 = shear_force(1e-3, a10, dt10);
    const double f0 = shear_force(0.0, a0, dt0);
    ASSERT_EQ(a, a10);
    ASSERT_EQ(dt, dt10);
    ASSERT_GT(f1, 0.0);
    EXPECT_LT(std::abs(f0), 1e-12 * f1);  // the projection's round-off
    const double g = 183e9 / (2.0 * 1.34), g_star = g / (2.0 * (2.0 - 0.34));
    const double k_dt = 8.0 * g_star * a * dt;
    const double d_eff = sdem::effective_diffusion(nial_sintering(), kT);
    const double c1 = sdem::viscous_tangential_coefficient(1e-4, a, 0.5 * kR, d_eff);
    const double keep1 = c1 / (c1 + k_dt), keep10 = 10.0 * c1 / (10.0 * c1 + k_dt);
    std::printf("    a = %.4g m, c_t / (k_t dt) = %.3g; F_t(1e-3) / F_t(1e-4) = %.6f (closed form %.6f)\n", a,
                c1 / k_dt, f10 / f1, keep10 / keep1);
    EXPECT_NEAR(f10 / f1, keep10 / keep1, 1e-9 * keep10 / keep1);
}

// Activation of a loaded packing (docs/sintering.md, "Activation"): a small NiAl/Al2O3 specimen
// of the hot-pressing study, pressed to 30 MPa by its punch and die at 1173 K and heated at
// 15 K/min across the three onsets (1273, 1373, 1473 K) with the punch held at 30 MPa. Every
// contact of a type becomes a neck when its onset is passed; the packing must follow that
// quasi-statically: the unbalanced-force ratio (as the runner defines it: mean |net force| over
// the largest mean |contact force| so far), after every step from the end of the preload, stays
// under the runner's quasi-static limit 2e-2. Switching the kinetics, the driving force and the
// shear state at one instant makes the packing collapse dynamically (0.04 on this specimen,
// 0.1-0.25 at the onsets of 500 particles).
TEST(Sintering, ActivationOfALoadedPackingStaysQuasiStatic) {
    sdem::Case c =
        sdem::read_case(std::string(SINTERDEM_SOURCE_DIR) + "/examples/niAl_al2o3_hot_pressing.toml",
                        {"particles.generate.count=300", "wall.die.radius=1.8e-5"});
    c.stages.resize(2);
    c.stages[0].duration = 600.0;
    c.stages[0].temperature_start = c.stages[0].temperature_end = 1173.0;
    for (auto& [name, control] : c.stages[0].walls) control.ramp_time = 300.0;
    c.stages[1].temperature_start = 1173.0;
    c.stages[1].temperature_end = 1573.0;
    c.stages[1].duration = 1600.0;   // 15 K/min
    c.simulation.time_step = 0.099;  // the main job's step; "auto" mass scaling follows it
    const sdem::GeneratedSpecimen g = sdem::generate_specimen(c, false);
    Simulation sim(g.updated_case);
    rig::ThreadScope one(1);
    const double dt = *sim.config().simulation.time_step;
    double t_end = 0.0, max_contact = 0.0;
    double worst = 0.0, worst_temperature = 0.0;
    std::uint64_t step = 0;
    for (std::size_t k = 0; k < sim.config().stages.size(); ++k) {
        sim.begin_stage(k, t_end);
        t_end += sim.config().stages[k].duration;
        while (sim.time() < t_end - 1e-9) {
            if (step++ % 100 == 0) sim.adapt_mass_scaling();
            sim.advance(std::min(dt, t_end - sim.time()));
            const Simulation::ForceBalance fb = sim.force_balance();
            max_contact = std::max(max_contact, fb.mean_contact);
            if (k == 0 || max_contact <= 0.0) continue;
            const double ratio = fb.mean_net / max_contact;
            if (ratio > worst) {
                worst = ratio;
                worst_temperature = sim.temperature();
            }
        }
    }
    EXPECT_GT(sim.neck_count(), 100) << "the contacts did not become necks";
    std::printf("largest unbalanced-force ratio in heating %.4f at %.1f K (limit 2e-2)\n", worst,
                worst_temperature);
    EXPECT_LT(worst, 2e-2);
}
