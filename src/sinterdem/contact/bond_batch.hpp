// The bond law (bond.hpp) for a batch of bonded contacts at once, one array per quantity, so the
// compiler can evaluate several contacts per instruction (built at the build's instruction set).
// Every lane does exactly the operations of pair_kinematics, rotate_history_into_plane and
// BondLaw::evaluate, in the same order, with the branches as selects: the results equal the
// scalar law's to the bit (test_bond_batch checks it).
#pragma once

namespace sdem {

struct alignas(64) BondBatch {
    static constexpr int kSize = 32;
    int count = 0;
    // In: d = x_j + shift - x_i, |d|^2, radii, v_j - v_i, angular velocities, 1/m, the pair's
    // parameters, 1 for the disc model of the neck (0: Hertz), u_v and a relative to r_i + r_j,
    // the damage D (BondFailure); h is the tangential force history of the undamaged shear spring
    // (in and out).
    alignas(64) double dx[kSize], dy[kSize], dz[kSize], dist2[kSize], ri[kSize], rj[kSize];
    alignas(64) double dvx[kSize], dvy[kSize], dvz[kSize];
    alignas(64) double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
    alignas(64) double inv_mi[kSize], inv_mj[kSize];
    alignas(64) double e_star[kSize], g_star[kSize], damping_ratio[kSize], disc[kSize];
    alignas(64) double viscous_overlap[kSize], neck_radius[kSize], damage[kSize];
    alignas(64) double hx[kSize], hy[kSize], hz[kSize];
    // Out: force on i, torque on i and on j, normal elastic force (damaged), the undamaged normal
    // spring's force.
    alignas(64) double fx[kSize], fy[kSize], fz[kSize];
    alignas(64) double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];
    alignas(64) double fe[kSize], fs[kSize];
};

// Evaluates bonds [0, b.count) of the batch.
void evaluate_bond_batch(BondBatch& b, double dt);

}  // namespace sdem
