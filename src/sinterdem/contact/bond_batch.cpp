// The batched bond law. Only builtins and local code in the lane: kept operation for operation
// equal to BondLaw::evaluate (bond.hpp, with neck_normal_spring and neck_tangential_stiffness of
// sintering.hpp); the geometry and the history's rotation are the lane templates of geometry.hpp
// and frictional_law.hpp (the scalar path's own arithmetic).
#include "sinterdem/contact/bond_batch.hpp"

#include "sinterdem/contact/frictional_law.hpp"
#include "sinterdem/contact/geometry.hpp"

namespace sdem {

void evaluate_bond_batch(BondBatch& b, double dt) {
    const int n = b.count;
#pragma omp simd
    for (int l = 0; l < n; ++l) {
        const PairKinematics g = pair_kinematics(b.dx[l], b.dy[l], b.dz[l], b.dist2[l], b.ri[l], b.rj[l],
                                                 b.dvx[l], b.dvy[l], b.dvz[l], b.wix[l], b.wiy[l], b.wiz[l],
                                                 b.wjx[l], b.wjy[l], b.wjz[l], b.inv_mi[l], b.inv_mj[l]);
        const double nx = g.nx, ny = g.ny, nz = g.nz;
        double hx = b.hx[l], hy = b.hy[l], hz = b.hz[l];
        frictional::rotate_history(hx, hy, hz, nx, ny, nz);  // rotate_history_into_plane
        // BondLaw::evaluate: the neck's springs on u - u_v.
        const bool disc = b.disc[l] != 0.0;
        const double e_star = b.e_star[l], zeta = b.damping_ratio[l];
        const double a = b.neck_radius[l] * g.rsum;
        const double ue = g.overlap - b.viscous_overlap[l] * g.rsum;
        const double root = __builtin_sqrt(g.r_star * __builtin_fabs(ue));
        const double k_disc = 2.0 * e_star * a;
        const double force = disc ? k_disc * ue : 4.0 / 3.0 * e_star * root * ue;
        const double k_n = disc ? k_disc : 2.0 * e_star * root;
        const double c_n = 2.0 * zeta * __builtin_sqrt(g.m_star * k_n);
        const double intact = 1.0 - b.damage[l];
        const double elastic = ue < 0.0 ? intact * force : force;
        const double fn = elastic - c_n * g.vn;
        const double k_t = 8.0 * b.g_star[l] * (disc ? a : root);
        const double kdt = k_t * dt;
        hx = hx + kdt * g.vtx;
        hy = hy + kdt * g.vty;
        hz = hz + kdt * g.vtz;
        const double c_t = 2.0 * zeta * __builtin_sqrt(g.m_star * k_t);
        const double ftx = intact * hx + c_t * g.vtx, fty = intact * hy + c_t * g.vty,
                     ftz = intact * hz + c_t * g.vtz;
        b.hx[l] = hx;
        b.hy[l] = hy;
        b.hz[l] = hz;
        store_lane_force(b, l, nx, ny, nz, fn, ftx, fty, ftz, g.di, g.dj);
        b.fe[l] = elastic;
        b.fs[l] = force;
    }
}

}  // namespace sdem
