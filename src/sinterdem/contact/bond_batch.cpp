// The batched bond law. Only builtins and local code in the lane: kept operation for operation
// equal to rotate_history_into_plane (hertz_mindlin.hpp) and BondLaw::evaluate (bond.hpp, with
// neck_normal_spring and neck_tangential_stiffness of sintering.hpp); the geometry is geometry.hpp's.
#include "sinterdem/contact/bond_batch.hpp"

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
        // rotate_history_into_plane.
        double hx = b.hx[l], hy = b.hy[l], hz = b.hz[l];
        const double len2 = hx * hx + hy * hy + hz * hz;
        const double hn = hx * nx + hy * ny + hz * nz;
        const double px = hx - hn * nx, py = hy - hn * ny, pz = hz - hn * nz;
        const double new2 = px * px + py * py + pz * pz;
        const double keep = __builtin_sqrt(len2 / new2);
        const bool rotate = len2 != 0.0, rescale = new2 > 0.0;
        hx = rotate ? (rescale ? px * keep : px) : hx;
        hy = rotate ? (rescale ? py * keep : py) : hy;
        hz = rotate ? (rescale ? pz * keep : pz) : hz;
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
        const double fn = force - c_n * g.vn;
        const double k_t = 8.0 * b.g_star[l] * (disc ? a : root);
        const double kdt = k_t * dt;
        hx = hx + kdt * g.vtx;
        hy = hy + kdt * g.vty;
        hz = hz + kdt * g.vtz;
        const double c_t = 2.0 * zeta * __builtin_sqrt(g.m_star * k_t);
        const double ftx = hx + c_t * g.vtx, fty = hy + c_t * g.vty, ftz = hz + c_t * g.vtz;
        b.hx[l] = hx;
        b.hy[l] = hy;
        b.hz[l] = hz;
        store_lane_force(b, l, nx, ny, nz, fn, ftx, fty, ftz, g.di, g.dj);
        b.fe[l] = force;
    }
}

}  // namespace sdem
