// Cost of a sintering neck against a frictional contact, through the engine: the same periodic
// FCC packing of NiAl spheres (12 contacts each, 0.5 % overlap), stepped at 293 K (frictional
// Kelvin-Voigt + Mindlin contacts) and at 1673 K (every contact a Maxwell neck with the sintering
// force, paper Table 1 data), and at 1000 K after sintering (cohesive bonds), also with a failure
// criterion that never fires (infinite strengths: the cost of the check, docs/cracks.md). Reports
// particle-steps per second (on CPU time); the neck/frictional ratio of the times is the neck's
// cost. "necks" counts the pairs in the neck or bond regime (neck_count()).
//
//     build/bench/bench_necks [--benchmark_filter=...]     (threads: OMP_NUM_THREADS)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "sinterdem/engine/simulation.hpp"

namespace {

constexpr double kR = 5e-6;  // m

sdem::Case fcc_case(int cells, double temperature) {
    sdem::Case c;
    c.path = "<bench>";
    c.simulation.mass_scaling = std::nullopt;  // "auto"
    c.simulation.time_step = 1e-2;
    c.simulation.gravity = sdem::Vec3{};
    sdem::MaterialConfig m;
    m.name = "NiAl";
    m.density = 5910.0;
    m.young_modulus = 183e9;
    m.poisson_ratio = 0.34;
    c.materials.push_back(m);
    sdem::InteractionConfig ic;
    ic.material_a = ic.material_b = "NiAl";
    ic.friction = 0.3;
    ic.damping_ratio = 0.3;
    sdem::SinteringConfig s;
    s.onset_temperature = 1273.0;
    s.atomic_volume = 1.20e-29;
    s.diffusion_prefactor = 2.55e-5;
    s.activation_enthalpy = 185e3;
    s.grain_boundary_width = 0.5e-9;
    s.dihedral_angle = 147.0;
    s.surface_energy = 1.57;
    ic.sintering = s;
    c.interactions.push_back(ic);
    const double d = 2.0 * kR * (1.0 - 0.005);  // nearest-neighbour distance
    const double a = d * std::sqrt(2.0);        // cubic cell
    c.domain.present = true;
    c.domain.min = {0, 0, 0};
    c.domain.max = {cells * a, cells * a, cells * a};
    c.domain.periodic = {true, true, true};
    const sdem::Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    std::int64_t id = 0;
    for (int i = 0; i < cells; ++i)
        for (int j = 0; j < cells; ++j)
            for (int k = 0; k < cells; ++k)
                for (const auto& b : basis) {
                    sdem::ParticleRecord p;
                    p.id = id++;
                    p.material = "NiAl";
                    p.position = {(i + b.x + 0.25) * a, (j + b.y + 0.25) * a, (k + b.z + 0.25) * a};
                    p.radius = kR;
                    c.particles.records.push_back(p);
                }
    sdem::StageConfig st;
    st.name = "hold";
    st.duration = 1e9;
    st.temperature_start = st.temperature_end = temperature;
    c.stages.push_back(st);
    c.output.snapshots = false;
    return c;
}

// state.range(0): FCC cells per side (4 particles each); the temperature picks the regime.
void run(benchmark::State& state, double temperature, bool cool_to_bonds, bool failure_check = false) {
    const int cells = static_cast<int>(state.range(0));
    sdem::Case c = fcc_case(cells, temperature);
    if (failure_check) c.interactions[0].bond = sdem::BondStrengthConfig{};  // inf, inf: never breaks
    if (cool_to_bonds) {
        sdem::StageConfig cool = c.stages[0];
        cool.name = "bonded";
        cool.temperature_start = cool.temperature_end = 1000.0;
        c.stages[0].duration = 1.0;
        c.stages.push_back(cool);
    }
    sdem::Simulation sim(c);
    const double dt = *c.simulation.time_step;
    // "auto" mass scaling follows the contact stiffness, as a run does every 100 steps
    // (driver/runner.cpp): the bonds' shear springs 8 G* a are far stiffer than the fresh contacts,
    // and at the Rayleigh factor alone the fixed step is unstable for them (the Gershgorin bound
    // leaves out damping and the rotation of the shear spring, docs/design.md): the packing would
    // fly apart within ~30 steps and the "bonds" would be measured as scattered frictional contacts.
    sim.adapt_mass_scaling();
    const int contacts = sim.contact_count();
    if (cool_to_bonds) {
        for (int k = 0; k < 100; ++k) sim.advance(dt);  // necks form
        sim.begin_stage(1, sim.time());
        sim.adapt_mass_scaling();
    }
    for (int k = 0; k < 20; ++k) sim.advance(dt);  // warm up: regimes settled, list built
    for (auto _ : state) sim.advance(dt);
    // Every contact of the packing must still be in the measured regime.
    const int expected_necks = temperature > 1273.0 ? contacts : 0;
    if (sim.contact_count() != contacts || sim.neck_count() != expected_necks)
        state.SkipWithError("the packing did not stay in the measured regime");
    state.counters["particles"] = static_cast<double>(sim.particles().size());
    state.counters["contacts"] = sim.contact_count();
    state.counters["necks"] = sim.neck_count();
    state.counters["particle_steps_per_s"] = benchmark::Counter(
        static_cast<double>(sim.particles().size()) * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate);
}

void BM_Frictional(benchmark::State& state) {
    run(state, 293.0, false);
}
void BM_Neck(benchmark::State& state) {
    run(state, 1673.0, false);
}
void BM_Bond(benchmark::State& state) {
    run(state, 1673.0, true);
}
void BM_BondWithFailureCheck(benchmark::State& state) {
    run(state, 1673.0, true, true);
}

}  // namespace

BENCHMARK(BM_Frictional)->Arg(12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Neck)->Arg(12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bond)->Arg(12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondWithFailureCheck)->Arg(12)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
