// Body of the batched frictional law, compiled once per instruction set (frictional_batch_*.cpp).
// Only builtins and local code here: nothing with external linkage may come from a header, or
// the linker could pick a copy built for the wider instruction set (src/sinterdem/simd/README.md;
// geometry.hpp is static for it).
// Kept operation for operation equal to hertz_mindlin.hpp; the geometry is geometry.hpp's.

void SDEM_BATCH_KERNEL(FrictionalBatch& b, double dt) {
    const int n = b.count;
#pragma omp simd
    for (int l = 0; l < n; ++l) {
        // Geometry (geometry.hpp).
        const PairKinematics g =
            pair_kinematics(b.dx[l], b.dy[l], b.dz[l], b.dist2[l], b.ri[l], b.rj[l], b.dvx[l], b.dvy[l], b.dvz[l],
                            b.wix[l], b.wiy[l], b.wiz[l], b.wjx[l], b.wjy[l], b.wjz[l], b.inv_mi[l], b.inv_mj[l]);
        const double nx = g.nx, ny = g.ny, nz = g.nz, u = g.overlap, di = g.di, dj = g.dj, vn = g.vn;
        const double vtx = g.vtx, vty = g.vty, vtz = g.vtz, r_star = g.r_star, m_star = g.m_star;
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
        // kelvin_voigt_normal_root.
        const double root = __builtin_sqrt(r_star * u);
        const double zeta = b.damping_ratio[l];
        const double k_n = 2.0 * b.e_star[l] * root;
        const double elastic = (2.0 / 3.0) * k_n * u;
        const double damping = 2.0 * zeta * __builtin_sqrt(m_star * k_n) * -vn;
        const double total = elastic + damping;
        const double fn = total < 0.0 ? 0.0 : total;  // std::max(total, 0.0)
        // mindlin_coulomb_tangential_root.
        const double k_t = 8.0 * b.g_star[l] * root;
        const double c_t = 2.0 * zeta * __builtin_sqrt(m_star * k_t);
        hx = hx + dt * vtx;
        hy = hy + dt * vty;
        hz = hz + dt * vtz;
        double ftx = k_t * hx + c_t * vtx, fty = k_t * hy + c_t * vty, ftz = k_t * hz + c_t * vtz;
        const double cap = b.friction[l] * fn;
        const double f2 = ftx * ftx + fty * fty + ftz * ftz;
        const bool slide = f2 > cap * cap;
        const double s = cap / __builtin_sqrt(f2);
        const double sx = ftx * s, sy = fty * s, sz = ftz * s;
        const double inv_kt = 1.0 / k_t;
        const bool spring = k_t > 0.0;
        hx = slide ? (spring ? inv_kt * sx : 0.0) : hx;
        hy = slide ? (spring ? inv_kt * sy : 0.0) : hy;
        hz = slide ? (spring ? inv_kt * sz : 0.0) : hz;
        ftx = slide ? sx : ftx;
        fty = slide ? sy : fty;
        ftz = slide ? sz : ftz;
        b.hx[l] = hx;
        b.hy[l] = hy;
        b.hz[l] = hz;
        store_lane_force(b, l, nx, ny, nz, fn, ftx, fty, ftz, di, dj);
        b.fe[l] = elastic;
    }
}
