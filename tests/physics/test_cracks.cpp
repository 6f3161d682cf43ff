// Bond failure through the engine (docs/cracks.md): a bonded simple cubic lattice in a periodic box
// cooled below the onset is strained in uniform tension (the radii shrink, the box does not, no
// particle moves by symmetry), so every bond carries the same tensile force, which grows with
// each step of the cooling. With a tensile strength below the force the intact lattice reaches,
// every bond breaks at the step its spring's stress passes sigma_t (within 1 %), and from then on
// the lattice carries no tension.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "sinterdem/analysis/stress.hpp"
#include "sinterdem/core/constants.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "support/rig.hpp"

namespace {

using sdem::Simulation;

constexpr double kR = 5e-6;
constexpr double kT = 1673.0;

sdem::Case cooled_lattice(std::optional<sdem::BondStrengthConfig> bond) {
    sdem::Case c = rig::base_case();
    c.stages = {rig::stage("sinter", 100.0, kT), rig::stage("cool", 100.0, kT)};
    c.stages[1].temperature_end = 1200.0;
    c.materials.push_back(rig::material("NiAl", 5910.0, 183e9, 0.34));
    c.materials.back().thermal_expansion = 11.5e-6;
    c.materials.back().reference_temperature = kT;
    auto ic = rig::damping_ratio("NiAl", "NiAl", 0.3, 0.3);
    ic.sintering = rig::table1_nial_nial();
    ic.sintering->onset_temperature = 1273.0;
    ic.sintering->driving_force = false;
    ic.bond = bond;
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
    c.simulation.time_step = 0.05;
    return c;
}

// Runs every stage at the case's step (mass scaling refreshed every 100 steps, as the runner does);
// after_step(sim) after each step.
template <class AfterStep>
void run_stages(Simulation& sim, AfterStep&& after_step) {
    rig::ThreadScope one(1);
    const auto& c = sim.config();
    double t_end = 0.0;
    for (std::size_t k = 0; k < c.stages.size(); ++k) {
        sim.begin_stage(k, t_end);
        t_end += c.stages[k].duration;
        for (std::uint64_t step = 0; sim.time() < t_end - 1e-9; ++step) {
            if (step % 100 == 0) sim.adapt_mass_scaling();
            sim.advance(std::min(*c.simulation.time_step, t_end - sim.time()));
            after_step(sim);
        }
    }
}

// The largest tensile spring stress of a bond over the run [Pa] (normal_elastic on pi a^2).
double largest_bond_tension(const Simulation& s) {
    const auto& pc = s.pair_contacts();
    const auto& pl = s.pairs();
    const auto& p = s.particles();
    double most = 0.0;
    for (std::size_t k = 0; k < pl.size(); ++k) {
        if (pc.state[k] != sdem::kBond) continue;
        const double a = pc.neck_radius[k] * (p.radius[pl.owner[k]] + p.radius[pl.partner[k]]);
        most = std::max(most, -pc.normal_elastic[k] / (sdem::kPi * a * a));
    }
    return most;
}

TEST(Cracks, CooledLatticeBreaksEveryBondAtItsTensileStrength) {
    double intact = 0.0;
    {
        Simulation sim(cooled_lattice(std::nullopt));
        run_stages(sim, [&](Simulation& s) { intact = std::max(intact, largest_bond_tension(s)); });
        ASSERT_FALSE(sim.bonds_can_break());
    }
    ASSERT_GT(intact, 0.0);
    sdem::BondStrengthConfig bond;
    bond.tensile_strength = 0.6 * intact;
    Simulation sim(cooled_lattice(bond));
    std::vector<sdem::BondBreak> breaks;
    std::vector<std::uint64_t> steps;
    double before = 0.0, after = 0.0;
    run_stages(sim, [&](Simulation& s) {
        // From the step after the break on: the step of the break carried the bond's force.
        if (!breaks.empty()) {
            after = std::max(after, largest_bond_tension(s));
            for (std::size_t k = 0; k < s.pairs().size(); ++k)
                if (s.pair_contacts().state[k] == sdem::kBroken)
                    after = std::max(after, -s.pair_contacts().normal_elastic[k]);
        }
        const double now = largest_bond_tension(s);
        for (const sdem::BondBreak& b : s.take_bond_breaks()) {
            breaks.push_back(b);
            steps.push_back(s.steps());
        }
        if (breaks.empty()) before = std::max(before, now);
    });
    ASSERT_EQ(breaks.size(), 81u) << "3 bonds per particle";
    EXPECT_EQ(steps.front(), steps.back()) << "identical bonds break at one step";
    for (const sdem::BondBreak& b : breaks) {
        EXPECT_GE(b.normal_stress, bond.tensile_strength);
        EXPECT_LE(b.normal_stress, 1.01 * bond.tensile_strength);
    }
    EXPECT_LT(before, bond.tensile_strength);
    EXPECT_LE(after, 0.0) << "a broken bond carries no tension";
    const sdem::Mat3 s = sdem::rve_stress_from_contacts(sim).total;
    for (int k = 0; k < 3; ++k) EXPECT_LE(s.m[k][k], 0.0);
    EXPECT_EQ(sim.neck_count(), 0);
}

}  // namespace
