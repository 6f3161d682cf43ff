// The neck law (neck.hpp) of necks with the disc model of the neck (the default) for a batch of
// contacts at once, one array per quantity, so the compiler can evaluate several contacts per
// instruction (built at the build's instruction set). Every lane does exactly the operations of
// pair_kinematics, rotate_history_into_plane, carry_shear_history and NeckLaw::evaluate (with
// advance_neck and maxwell_backward_euler_linear), in the same order, with the branches as selects:
// the results equal the scalar law's to the bit (test_neck_batch checks it). Necks with the Hertz
// spring (an iterated Maxwell step) take the scalar law.
#pragma once

namespace sdem {

struct alignas(64) NeckBatch {
    static constexpr int kSize = 32;
    int count = 0;
    // In: d = x_j + shift - x_i, |d|^2, radii, v_j - v_i, angular velocities, 1/m, the pair's
    // parameters, the constants of its pair of materials (NeckConstants), r̄ = r_min if r_bar_min
    // is 1 else r_bar_factor R*, η_t; from_frictional (1: the contact was frictional at the last
    // step) and touched (1: it touched then) for carry_shear_history.
    alignas(64) double dx[kSize], dy[kSize], dz[kSize], dist2[kSize], ri[kSize], rj[kSize];
    alignas(64) double dvx[kSize], dvy[kSize], dvz[kSize];
    alignas(64) double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
    alignas(64) double inv_mi[kSize], inv_mj[kSize];
    alignas(64) double e_star[kSize], g_star[kSize], damping_ratio[kSize];
    alignas(64) double sin_half[kSize], one_minus_cos_half[kSize], pi_gamma[kSize], viscosity_factor[kSize];
    alignas(64) double r_bar_min[kSize], r_bar_factor[kSize], tangential_viscosity_ratio[kSize];
    alignas(64) double from_frictional[kSize], touched[kSize];
    // In and out: the history, u_v and a relative to r_i + r_j, equilibrium (1 or 0), F_t.
    alignas(64) double viscous_overlap[kSize], neck_radius[kSize], equilibrium[kSize];
    alignas(64) double hx[kSize], hy[kSize], hz[kSize];
    // Out: force on i, torque on i and on j, F_M and F_sint.
    alignas(64) double fx[kSize], fy[kSize], fz[kSize];
    alignas(64) double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];
    alignas(64) double fe[kSize], fs[kSize];
};

// Evaluates necks [0, b.count) of the batch.
void evaluate_neck_batch(NeckBatch& b, double dt);

}  // namespace sdem
