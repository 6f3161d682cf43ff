// The frictional contact law (hertz_mindlin.hpp) for a batch of contacts at once, one array per
// quantity, so the compiler can evaluate several contacts per instruction: built for baseline
// x86-64, AVX2 and AVX-512 in every build, and the widest the processor runs is chosen at run time
// (simd/isa.hpp; SINTERDEM_ISA sets a lower one). Every lane evaluates the templates of
// geometry.hpp and frictional_law.hpp with lane type double, the scalar laws' own arithmetic,
// branch-free: the results equal the scalar laws' to the bit on every path (test_frictional_batch
// checks it), so they do not depend on the processor either.
#pragma once

#include <cstdint>

namespace sdem {

struct alignas(64) FrictionalBatch {
    static constexpr int kSize = 32;
    int count = 0;
    // In: d = x_j + shift - x_i, |d|^2, radii, v_j - v_i, angular velocities, 1/m, the pair's
    // parameters; h is the Mindlin history (in and out).
    alignas(64) double dx[kSize], dy[kSize], dz[kSize], dist2[kSize], ri[kSize], rj[kSize];
    alignas(64) double dvx[kSize], dvy[kSize], dvz[kSize];
    alignas(64) double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
    alignas(64) double inv_mi[kSize], inv_mj[kSize];
    alignas(64) double e_star[kSize], g_star[kSize], friction[kSize], damping_ratio[kSize];
    alignas(64) double hx[kSize], hy[kSize], hz[kSize];
    // Out: force on i, torque on i and on j, normal elastic force.
    alignas(64) double fx[kSize], fy[kSize], fz[kSize];
    alignas(64) double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];
    alignas(64) double fe[kSize];
};

// Evaluates contacts [0, b.count) of the batch (each must overlap: dist2 < (ri + rj)^2).
void evaluate_frictional_batch(FrictionalBatch& b, double dt);

namespace detail {
// The builds of the kernel (frictional_batch_<isa>.cpp, one text: frictional_batch_kernel.inc).
void frictional_batch_base(FrictionalBatch& b, double dt);
void frictional_batch_avx2(FrictionalBatch& b, double dt);
void frictional_batch_avx512(FrictionalBatch& b, double dt);
}  // namespace detail

}  // namespace sdem
