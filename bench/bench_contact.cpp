// Cost of one frictional contact evaluation (normal + tangential law), without memory traffic, one
// by one and in the engine's batches (contact/frictional_batch.hpp, baseline and AVX2 builds), and
// of one backward-Euler Maxwell step of a sintering neck by the ratio β of spring to dashpot.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/hertz_mindlin.hpp"
#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/simd/isa.hpp"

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

// A full batch of frictional contacts (a third of them sliding), re-evaluated each iteration
// (items: contacts). state.range(0): the build, 0 = baseline, 1 = AVX2, 2 = AVX-512 (simd/isa.hpp).
static void BM_FrictionalBatch(benchmark::State& state) {
    const auto isa = static_cast<sdem::simd::Isa>(state.range(0));
    if (isa > sdem::simd::cpu_isa()) {
        state.SkipWithError("this processor lacks the instruction set");
        return;
    }
    const sdem::simd::ScopedIsa use(isa);
    auto kernel = sdem::evaluate_frictional_batch;
    sdem::FrictionalBatch b;
    b.count = sdem::FrictionalBatch::kSize;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int l = 0; l < b.count; ++l) {
        b.ri[l] = b.rj[l] = 5e-6;
        b.dx[l] = 1e-5 * (1.0 - 1e-3), b.dy[l] = 0.0, b.dz[l] = 0.0;
        b.dist2[l] = b.dx[l] * b.dx[l];
        b.dvx[l] = 1e-3 * u(rng), b.dvy[l] = 1e-2 * u(rng), b.dvz[l] = 1e-2 * u(rng);
        b.wix[l] = b.wiy[l] = b.wiz[l] = b.wjx[l] = b.wjy[l] = b.wjz[l] = 10.0 * u(rng);
        b.inv_mi[l] = b.inv_mj[l] = 1e11;
        b.e_star[l] = 103.5e9, b.g_star[l] = 39.0e9, b.friction[l] = 0.3, b.damping_ratio[l] = 0.2;
        b.hx[l] = 0.0, b.hy[l] = (l % 3 == 0 ? 1e-7 : 1e-10), b.hz[l] = 0.0;
    }
    for (auto _ : state) {
        kernel(b, 1e-9);
        benchmark::DoNotOptimize(b.fx[0]);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * b.count);
}
BENCHMARK(BM_FrictionalBatch)->Arg(0)->Arg(1)->Arg(2);

// state.range(0) = 10 log10 β: 4096 independent NiAl necks (E* 103.5 GPa, R* 2.5 µm, dt 10 ms)
// with β spread over a factor 4 around the value, stepped each iteration (items: Maxwell steps).
// β <= 1/8 takes the polynomial, above it Newton (sintering.hpp, maxwell_root_reciprocal).
static void BM_MaxwellStep(benchmark::State& state) {
    constexpr int kContacts = 4096;
    const double e = 103.5e9, r = 2.5e-6, dt = 1e-2,
                 beta = std::pow(10.0, 0.1 * static_cast<double>(state.range(0)));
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
