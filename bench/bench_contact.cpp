// Cost of one frictional contact evaluation (normal + tangential law), without memory traffic, and
// of one backward-Euler Maxwell step of a sintering neck by the ratio β of spring to dashpot.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "sinterdem/contact/hertz_mindlin.hpp"
#include "sinterdem/contact/sintering.hpp"

static void BM_HertzMindlinContact(benchmark::State& state) {
    sdem::PairParameters p{103.5e9, 39.0e9, 0.3, 0.2};
    sdem::Vec3 xi{1e-9, 0.0, 0.0};
    const sdem::Vec3 n{0.0, 0.0, 1.0}, vt{1e-3, 2e-3, 0.0};
    double u = 1e-8;
    for (auto _ : state) {
        const auto fn = sdem::kelvin_voigt_normal(p, 2.5e-6, 1e-12, u, 1e-3);
        sdem::rotate_history_into_plane(xi, n);
        const auto ft = sdem::mindlin_coulomb_tangential(p, 2.5e-6, 1e-12, u, fn.total, vt, 1e-9, xi);
        benchmark::DoNotOptimize(ft);
        u += 1e-20;
    }
}
BENCHMARK(BM_HertzMindlinContact);

// state.range(0) = 10 log10 β: 4096 independent NiAl necks (E* 103.5 GPa, R* 2.5 µm, dt 10 ms)
// with β spread over a factor 4 around the value, stepped each iteration (items: Maxwell steps).
// β <= 1/8 takes the polynomial, above it Newton (sintering.hpp, maxwell_root_reciprocal).
static void BM_MaxwellStep(benchmark::State& state) {
    constexpr int kContacts = 4096;
    const double e = 103.5e9, r = 2.5e-6, dt = 1e-2, beta = std::pow(10.0, 0.1 * static_cast<double>(state.range(0)));
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> spread(0.5, 2.0);
    std::vector<double> eta, u, uv;
    for (int k = 0; k < kContacts; ++k) {
        const double du = 1e-9 * spread(rng), v = 3e-8 * spread(rng);
        u.push_back(v + du);
        uv.push_back(v);
        eta.push_back(4.0 / 3.0 * e * std::sqrt(r * du) * dt / (beta * spread(rng)));
    }
    for (auto _ : state) {
        double sum = 0.0;
        for (int k = 0; k < kContacts; ++k) {
            const auto m = sdem::maxwell_backward_euler(e, r, eta[k], u[k], uv[k], dt);
            sum += m.force + m.viscous_rate + m.stiffness + m.viscous_overlap;
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(state.iterations() * kContacts);
}
BENCHMARK(BM_MaxwellStep)->DenseRange(-30, 30, 10);

BENCHMARK_MAIN();
