// Kinematics of a pair of spheres in contact, shared by every contact law (frictional, neck,
// bond), the batched lanes (frictional_batch_kernel.inc, bond_batch.cpp, neck_batch.cpp), the
// AVX-512 vector sweep (engine/frictional_sweep_avx512.cpp) and the stress of analysis/stress.cpp.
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
// One text for every caller, written once as templates over the lane type V (simd/lanes.hpp):
// double for the scalar path and the batch kernels (compiled once per instruction set, where
// nothing with external linkage may reach them from a header, so these are static: the linker
// could keep the copy built for the wider instruction set), simd::avx512::Lanes for the vector
// sweep. Every caller evaluates the same operations in the same order, so they agree to the bit.
#pragma once

#include "sinterdem/simd/lanes.hpp"

namespace sdem {

template <class V>
struct PairKinematicsOf {
    V nx, ny, nz;      // unit normal, i -> j
    V dist;            // |d| [m]
    V inv_dist;        // 1/|d| [1/m]
    V overlap;         // u [m]
    V di, dj;          // centre-to-contact-point distances of i and j [m]
    V vn;              // v_rel · n [m/s]
    V vtx, vty, vtz;   // tangential relative velocity v_t [m/s]
    V rsum, r_min;     // r_i + r_j, min(r_i, r_j) [m]
    V inv_rsum;        // 1/(r_i + r_j) [1/m]
    V r_star, m_star;  // R* [m], m* [kg]
};
using PairKinematics = PairKinematicsOf<double>;

// |d|² = (dx² + dy²) + dz², as norm2 of a Vec3.
template <class V>
static inline V squared_length(V dx, V dy, V dz) {
    return dx * dx + dy * dy + dz * dz;
}

// d_i of the contact point on the radical plane, from |d| and (r_i² − r_j²)/|d|: clamped to
// [0, |d|] as std::clamp does (a NaN stays NaN).
template <class V>
static inline V radical_plane_distance(V dist, V excess) {
    using simd::select;
    const V c = 0.5 * (dist + excess);
    const V c0 = select(c < 0.0, V(0.0), c);
    return select(dist < c0, dist, c0);
}

// The kinematics of pair (i, j) from d = x_j + shift − x_i, |d|², the radii, v_j − v_i, the
// angular velocities and the inverse masses.
template <class V>
static inline PairKinematicsOf<V> pair_kinematics(V dx, V dy, V dz, V dist2, V ri, V rj, V dvx, V dvy, V dvz,
                                                  V wix, V wiy, V wiz, V wjx, V wjy, V wjz, V inv_mi,
                                                  V inv_mj) {
    using simd::select;
    using simd::sqrt;
    PairKinematicsOf<V> k;
    k.dist = sqrt(dist2);
    k.inv_dist = 1.0 / k.dist;
    k.nx = k.inv_dist * dx;
    k.ny = k.inv_dist * dy;
    k.nz = k.inv_dist * dz;
    k.rsum = ri + rj;
    k.r_min = select(rj < ri, rj, ri);  // std::min(ri, rj)
    k.overlap = k.rsum - k.dist;
    k.di = radical_plane_distance(k.dist, (ri * ri - rj * rj) * k.inv_dist);
    k.dj = k.dist - k.di;
    const V ax = k.di * wix + k.dj * wjx;
    const V ay = k.di * wiy + k.dj * wjy;
    const V az = k.di * wiz + k.dj * wjz;
    const V vrx = dvx - (ay * k.nz - az * k.ny);
    const V vry = dvy - (az * k.nx - ax * k.nz);
    const V vrz = dvz - (ax * k.ny - ay * k.nx);
    k.vn = vrx * k.nx + vry * k.ny + vrz * k.nz;
    k.vtx = vrx - k.vn * k.nx;
    k.vty = vry - k.vn * k.ny;
    k.vtz = vrz - k.vn * k.nz;
    k.inv_rsum = 1.0 / k.rsum;
    k.r_star = ri * rj * k.inv_rsum;
    k.m_star = 1.0 / (inv_mi + inv_mj);
    return k;
}

// A pair's force on i, −F_n n + F_t (F_n > 0 repulsive), and the torques d_i n × F_t and
// d_j n × F_t its particles take.
template <class V>
struct PairLoadOf {
    V fx, fy, fz;
    V tix, tiy, tiz, tjx, tjy, tjz;
};

template <class V>
static inline PairLoadOf<V> pair_load(V nx, V ny, V nz, V fn, V ftx, V fty, V ftz, V di, V dj) {
    PairLoadOf<V> o;
    o.fx = ftx - fn * nx;
    o.fy = fty - fn * ny;
    o.fz = ftz - fn * nz;
    const V qx = ny * ftz - nz * fty, qy = nz * ftx - nx * ftz, qz = nx * fty - ny * ftx;
    o.tix = di * qx;
    o.tiy = di * qy;
    o.tiz = di * qz;
    o.tjx = dj * qx;
    o.tjy = dj * qy;
    o.tjz = dj * qz;
    return o;
}

// Lane L of a batch gets pair_load's force and torques (the frictional, bond and neck batches
// hold the same output fields).
template <class Batch>
static inline void store_lane_force(Batch& b, int l, double nx, double ny, double nz, double fn, double ftx,
                                    double fty, double ftz, double di, double dj) {
    const PairLoadOf<double> o = pair_load(nx, ny, nz, fn, ftx, fty, ftz, di, dj);
    b.fx[l] = o.fx;
    b.fy[l] = o.fy;
    b.fz[l] = o.fz;
    b.tix[l] = o.tix;
    b.tiy[l] = o.tiy;
    b.tiz[l] = o.tiz;
    b.tjx[l] = o.tjx;
    b.tjy[l] = o.tjy;
    b.tjz[l] = o.tjz;
}

}  // namespace sdem
