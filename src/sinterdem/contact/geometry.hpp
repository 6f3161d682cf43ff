// Kinematics of a pair of spheres in contact, shared by every contact law (frictional, neck,
// bond), the batched lanes (frictional_batch_kernel.inc) and the stress of analysis/stress.cpp.
//
//   d = x_j − x_i (with the periodic image),  |d| = dist,  n = d / |d|  (from i to j),
//   u = (r_i + r_j) − |d|                                    (overlap, > 0 in contact),
//   d_i = clamp((|d| + (r_i² − r_j²)/|d|) / 2, 0, |d|),  d_j = |d| − d_i
//         (the contact point on the radical plane of the two spheres, d_i from the centre of i),
//   v_rel = (v_j − v_i) − (d_i ω_i + d_j ω_j) × n          (velocity of j relative to i there),
//   v_n = v_rel · n  (> 0 separating: du/dt = −v_n),  v_t = v_rel − v_n n,
//   R* = r_i r_j / (r_i + r_j),  m* = 1 / (1/m_i + 1/m_j),  r_min = min(r_i, r_j).
//
// Sign convention (docs/sign-conventions.md): n points from i to j, u > 0 in contact, v_t is the
// motion of j relative to i at the contact point.
//
// One text for every caller, component by component with builtins only: the batch kernels are
// compiled once per instruction set, and nothing with external linkage may reach them from a
// header (the linker could keep the copy built for the wider instruction set), so these functions
// are static. Every caller evaluates the same operations in the same order, so they agree to the bit.
#pragma once

namespace sdem {

struct PairKinematics {
    double nx, ny, nz;      // unit normal, i -> j
    double dist;            // |d| [m]
    double inv_dist;        // 1/|d| [1/m]
    double overlap;         // u [m]
    double di, dj;          // centre-to-contact-point distances of i and j [m]
    double vn;              // v_rel · n [m/s]
    double vtx, vty, vtz;   // tangential relative velocity v_t [m/s]
    double rsum, r_min;     // r_i + r_j, min(r_i, r_j) [m]
    double inv_rsum;        // 1/(r_i + r_j) [1/m]
    double r_star, m_star;  // R* [m], m* [kg]
};

// d_i of the contact point on the radical plane, from |d| and (r_i² − r_j²)/|d|: clamped to
// [0, |d|] as std::clamp does (a NaN stays NaN).
static inline double radical_plane_distance(double dist, double excess) {
    const double c = 0.5 * (dist + excess);
    const double c0 = c < 0.0 ? 0.0 : c;
    return dist < c0 ? dist : c0;
}

// The kinematics of pair (i, j) from d = x_j + shift − x_i, |d|², the radii, v_j − v_i, the
// angular velocities and the inverse masses.
static inline PairKinematics pair_kinematics(double dx, double dy, double dz, double dist2, double ri,
                                             double rj, double dvx, double dvy, double dvz, double wix,
                                             double wiy, double wiz, double wjx, double wjy, double wjz,
                                             double inv_mi, double inv_mj) {
    PairKinematics k;
    k.dist = __builtin_sqrt(dist2);
    k.inv_dist = 1.0 / k.dist;
    k.nx = k.inv_dist * dx;
    k.ny = k.inv_dist * dy;
    k.nz = k.inv_dist * dz;
    k.rsum = ri + rj;
    k.r_min = rj < ri ? rj : ri;  // std::min(ri, rj)
    k.overlap = k.rsum - k.dist;
    k.di = radical_plane_distance(k.dist, (ri * ri - rj * rj) * k.inv_dist);
    k.dj = k.dist - k.di;
    const double ax = k.di * wix + k.dj * wjx;
    const double ay = k.di * wiy + k.dj * wjy;
    const double az = k.di * wiz + k.dj * wjz;
    const double vrx = dvx - (ay * k.nz - az * k.ny);
    const double vry = dvy - (az * k.nx - ax * k.nz);
    const double vrz = dvz - (ax * k.ny - ay * k.nx);
    k.vn = vrx * k.nx + vry * k.ny + vrz * k.nz;
    k.vtx = vrx - k.vn * k.nx;
    k.vty = vry - k.vn * k.ny;
    k.vtz = vrz - k.vn * k.nz;
    k.inv_rsum = 1.0 / k.rsum;
    k.r_star = ri * rj * k.inv_rsum;
    k.m_star = 1.0 / (inv_mi + inv_mj);
    return k;
}

// Lane L of a batch gets the pair's force on i, −F_n n + F_t (F_n > 0 repulsive), and the torques
// d_i n × F_t and d_j n × F_t its particles take (the frictional, bond and neck batches hold the
// same output fields). Static, as above.
template <class Batch>
static inline void store_lane_force(Batch& b, int l, double nx, double ny, double nz, double fn, double ftx,
                                    double fty, double ftz, double di, double dj) {
    b.fx[l] = ftx - fn * nx;
    b.fy[l] = fty - fn * ny;
    b.fz[l] = ftz - fn * nz;
    const double qx = ny * ftz - nz * fty, qy = nz * ftx - nx * ftz, qz = nx * fty - ny * ftx;
    b.tix[l] = di * qx;
    b.tiy[l] = di * qy;
    b.tiz[l] = di * qz;
    b.tjx[l] = dj * qx;
    b.tjy[l] = dj * qy;
    b.tjz[l] = dj * qz;
}

}  // namespace sdem
