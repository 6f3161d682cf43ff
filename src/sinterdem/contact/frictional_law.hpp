// The arithmetic of the frictional law (Kelvin–Voigt Hertz normal, Mindlin tangential capped by
// Coulomb: hertz_mindlin.hpp states the equations, paper Section 2.1, Eq. 1-2, and the sign
// convention), written once as templates over the lane type V (simd/lanes.hpp):
//   - V = double: the scalar laws of hertz_mindlin.hpp (walls, tests) and the batched law's loop
//     (frictional_batch_kernel.inc), which the compiler vectorises once per instruction set;
//   - V = simd::avx512::Lanes: the vector sweep (engine/frictional_sweep_avx512.cpp), eight
//     contacts from registers.
// Branch-free: each branch of the law is a select of the value the branch would give, so every
// instantiation does the same IEEE operations in the same order and they agree to the bit
// (tests/unit/test_frictional_batch.cpp holds each path to a branching reference). A select
// takes named values, not another select: nested ones cost the vectorised double loop mask
// arithmetic.
//
// Internal linkage (an unnamed namespace), builtins only: the kernels built for one instruction
// set include this header (src/sinterdem/simd/README.md).
#pragma once

#include "sinterdem/contact/geometry.hpp"
#include "sinterdem/simd/lanes.hpp"

namespace sdem::frictional {
namespace {

using simd::select;
using simd::sqrt;

// Keeps the tangential history h in the tangent plane of normal n, with its length unchanged
// (a zero history stays zero; a history along n, projected to zero, stays at that zero).
template <class V>
inline void rotate_history(V& hx, V& hy, V& hz, V nx, V ny, V nz) {
    const V len2 = hx * hx + hy * hy + hz * hz;
    const V hn = hx * nx + hy * ny + hz * nz;
    const V px = hx - hn * nx, py = hy - hn * ny, pz = hz - hn * nz;
    const V new2 = px * px + py * py + pz * pz;
    const V keep = sqrt(len2 / new2);
    const auto rotate = len2 != 0.0, rescale = new2 > 0.0;
    const V qx = select(rescale, px * keep, px), qy = select(rescale, py * keep, py),
            qz = select(rescale, pz * keep, pz);
    hx = select(rotate, qx, hx);
    hy = select(rotate, qy, hy);
    hz = select(rotate, qz, hz);
}

template <class V>
struct Normal {
    V total;      // F_n after clipping [N], > 0 repulsive
    V elastic;    // F_e [N]
    V stiffness;  // k_n [N/m]
};

// Kelvin–Voigt normal force from root = sqrt(R* u), the overlap u and du/dt.
template <class V>
inline Normal<V> normal_force(V e_star, V damping_ratio, V root, V m_star, V u, V du_dt) {
    Normal<V> f;
    f.stiffness = 2.0 * e_star * root;
    f.elastic = (2.0 / 3.0) * f.stiffness * u;
    const V damping = 2.0 * damping_ratio * sqrt(m_star * f.stiffness) * du_dt;
    const V total = f.elastic + damping;
    f.total = select(total < 0.0, V(0.0), total);  // std::max(total, 0.0)
    return f;
}

template <class V>
struct Tangential {
    V x, y, z;  // F_t on i [N]
};

// Mindlin + Coulomb tangential force on i from root = sqrt(R* u); adds dt v_t to the history h
// (already in the tangent plane) and, when the cap is reached, sets it to F_t / k_t.
template <class V>
inline Tangential<V> tangential_force(V g_star, V damping_ratio, V friction, V root, V m_star, V normal_force,
                                      V vtx, V vty, V vtz, double dt, V& hx, V& hy, V& hz) {
    const V k_t = 8.0 * g_star * root;
    const V c_t = 2.0 * damping_ratio * sqrt(m_star * k_t);
    hx = hx + dt * vtx;
    hy = hy + dt * vty;
    hz = hz + dt * vtz;
    Tangential<V> f{k_t * hx + c_t * vtx, k_t * hy + c_t * vty, k_t * hz + c_t * vtz};
    const V cap = friction * normal_force;
    const V f2 = f.x * f.x + f.y * f.y + f.z * f.z;
    const auto slide = f2 > cap * cap;
    const V s = cap / sqrt(f2);
    const V sx = f.x * s, sy = f.y * s, sz = f.z * s;
    const V inv_kt = 1.0 / k_t;
    const auto spring = k_t > 0.0;
    const V gx = select(spring, inv_kt * sx, V(0.0)), gy = select(spring, inv_kt * sy, V(0.0)),
            gz = select(spring, inv_kt * sz, V(0.0));
    hx = select(slide, gx, hx);
    hy = select(slide, gy, hy);
    hz = select(slide, gz, hz);
    f.x = select(slide, sx, f.x);
    f.y = select(slide, sy, f.y);
    f.z = select(slide, sz, f.z);
    return f;
}

template <class V>
struct Contact {
    V normal;         // F_n after clipping [N], > 0 repulsive
    V elastic;        // F_e [N]
    Tangential<V> t;  // F_t on i [N]
};

// A whole frictional contact from its kinematics (geometry.hpp) and the pair's parameters:
// rotates the history h, then the normal and tangential forces with one sqrt(R* u).
template <class V>
inline Contact<V> evaluate(const PairKinematicsOf<V>& g, V e_star, V g_star, V friction, V damping_ratio,
                           double dt, V& hx, V& hy, V& hz) {
    rotate_history(hx, hy, hz, g.nx, g.ny, g.nz);
    const V root = sqrt(g.r_star * g.overlap);
    const Normal<V> n = normal_force(e_star, damping_ratio, root, g.m_star, g.overlap, -g.vn);
    const Tangential<V> t = tangential_force(g_star, damping_ratio, friction, root, g.m_star, n.total, g.vtx,
                                             g.vty, g.vtz, dt, hx, hy, hz);
    return {n.total, n.elastic, t};
}

}  // namespace
}  // namespace sdem::frictional
