// The batched neck law of the disc model. Only builtins and local code in the lane: kept operation
// for operation equal to carry_shear_history (regimes.hpp), NeckLaw::evaluate (neck.hpp) with
// advance_neck, maxwell_backward_euler_linear, cohesive_bond_normal,
// disc_activation_viscous_overlap, sintering_force, viscous_tangential_coefficient and
// neck_tangential_force (sintering.hpp); the geometry and the history's rotation are the lane
// templates of geometry.hpp and frictional_law.hpp (the scalar path's own arithmetic).
#include "sinterdem/contact/neck_batch.hpp"

#include "sinterdem/contact/frictional_law.hpp"
#include "sinterdem/contact/geometry.hpp"

namespace sdem {

void evaluate_neck_batch(NeckBatch& b, double dt) {
    constexpr double kInf = __builtin_inf();
    constexpr double kFloor = 1e-3;  // kNeckFloorFraction
    const int n = b.count;
#pragma omp simd
    for (int l = 0; l < n; ++l) {
        const PairKinematics g = pair_kinematics(b.dx[l], b.dy[l], b.dz[l], b.dist2[l], b.ri[l], b.rj[l],
                                                 b.dvx[l], b.dvy[l], b.dvz[l], b.wix[l], b.wiy[l], b.wiz[l],
                                                 b.wjx[l], b.wjy[l], b.wjz[l], b.inv_mi[l], b.inv_mj[l]);
        const double nx = g.nx, ny = g.ny, nz = g.nz, u = g.overlap, r_star = g.r_star, r_min = g.r_min;
        double hx = b.hx[l], hy = b.hy[l], hz = b.hz[l];
        frictional::rotate_history(hx, hy, hz, nx, ny, nz);  // rotate_history_into_plane
        // carry_shear_history.
        const double e_star = b.e_star[l], g_star = b.g_star[l];
        const double spring = 8.0 * g_star * __builtin_sqrt(r_star * (u < 0.0 ? 0.0 : u));
        const bool carry = b.from_frictional[l] != 0.0, touched = b.touched[l] != 0.0;
        hx = carry ? (touched ? spring * hx : 0.0) : hx;
        hy = carry ? (touched ? spring * hy : 0.0) : hy;
        hz = carry ? (touched ? spring * hz : 0.0) : hz;
        // NeckLaw::evaluate, advance_neck with the disc spring.
        const double rsum = g.rsum;
        const double r_bar = b.r_bar_min[l] != 0.0 ? r_min : b.r_bar_factor[l] * r_star;
        const double uv_rel = b.viscous_overlap[l], a_rel = b.neck_radius[l];
        const double uv_old = uv_rel * rsum, a_old = a_rel * rsum;
        const double a_max = r_min * b.sin_half[l];
        const bool settled = b.equilibrium[l] != 0.0 || a_old >= a_max;
        //   Equilibrium: the bond's spring on u - u_v.
        const double k_settled = 2.0 * e_star * a_old;
        const double f_settled = k_settled * (u - uv_old);
        //   Flow: a, η, the linear Maxwell step.
        const double a_of_u = 4.0 * r_star * u;
        double a = a_old;
        a = a_of_u > a * a ? __builtin_sqrt(a_of_u) : a;
        const double a_floor = kFloor * r_min;
        a = a < a_floor ? a_floor : a;  // std::max(a, a_floor)
        const bool reaches = a >= a_max;
        a = reaches ? a_max : a;
        const double a2 = a * a;
        const double eta = b.viscosity_factor[l] * a2 * a2;
        const double hertz_u = 4.0 / 3.0 * e_star * __builtin_sqrt(r_star * __builtin_fabs(u)) * u;
        const double activated = u > 0.0 ? u - hertz_u / (2.0 * e_star * a) : u;
        const double uv_start = a_old == 0.0 ? activated : uv_old;
        const double k = 2.0 * e_star * a;
        const double trial = u - uv_start;
        const double c = dt > 0.0 ? eta / dt : kInf;
        const double w = trial * (k / (k + c));
        const double x_mid = trial * (c / (k + c));
        const bool frozen = !(c < kInf), relaxed = c == 0.0;
        const double x = relaxed ? 0.0 : frozen ? trial : x_mid;
        const double uv_mid = __builtin_fabs(w) < __builtin_fabs(x_mid) ? uv_start + w : u - x_mid;
        const double uv_flow = relaxed ? u : frozen ? uv_start : uv_mid;
        const double f_linear = k * x;
        const double rate_flow = relaxed ? (dt > 0.0 ? trial / dt : 0.0) : f_linear / eta;
        const double f_flow = reaches ? k * (u - uv_flow) : f_linear;
        const double f_sint_flow =
            reaches ? 0.0 : b.pi_gamma[l] * (4.0 * r_bar * b.one_minus_cos_half[l] + a * b.sin_half[l]);
        //   The step.
        const double maxwell = settled ? f_settled : f_flow;
        const double f_sint = settled ? 0.0 : f_sint_flow;
        const double uv_new = settled ? uv_old : uv_flow;
        const double a_new = settled ? a_old : a;
        const double rate = settled ? 0.0 : rate_flow;
        const double k_n = settled ? k_settled : k;
        b.viscous_overlap[l] = uv_new != uv_old ? uv_new * g.inv_rsum : uv_rel;
        b.neck_radius[l] = a_new != a_old ? a_new * g.inv_rsum : a_rel;
        b.equilibrium[l] = settled || reaches ? 1.0 : 0.0;
        const double c_n = 2.0 * b.damping_ratio[l] * __builtin_sqrt(g.m_star * k_n);
        const double fn = (maxwell - f_sint) + c_n * (-g.vn - rate);
        // Shear: viscous dashpot in series with the disc's spring k_t = 8 G* a.
        const double k_t = 8.0 * g_star * a_new;
        const double dd = 2.0 * r_star;
        const double c_t =
            b.tangential_viscosity_ratio[l] * b.viscosity_factor[l] * (a_new * a_new) * (dd * dd);
        const double kdt = k_t * dt;
        const double keep = !(c_t > 0.0) ? 0.0 : c_t == kInf ? 1.0 : c_t / (c_t + kdt);
        hx = keep * (hx + kdt * g.vtx);
        hy = keep * (hy + kdt * g.vty);
        hz = keep * (hz + kdt * g.vtz);
        b.hx[l] = hx;
        b.hy[l] = hy;
        b.hz[l] = hz;
        store_lane_force(b, l, nx, ny, nz, fn, hx, hy, hz, g.di, g.dj);
        b.fe[l] = maxwell;
        b.fs[l] = f_sint;
    }
}

}  // namespace sdem
