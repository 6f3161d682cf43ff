// Body of the batched frictional law, compiled once per instruction set (frictional_batch_*.cpp):
// the geometry of geometry.hpp and the law of frictional_law.hpp, both with lane type double, in
// a loop the compiler vectorises. Only builtins and code of internal linkage here: nothing with
// external linkage may come from a header, or the linker could pick a copy built for the wider
// instruction set (src/sinterdem/simd/README.md).

void SDEM_BATCH_KERNEL(FrictionalBatch& b, double dt) {
    const int n = b.count;
#pragma omp simd
    for (int l = 0; l < n; ++l) {
        const PairKinematics g =
            pair_kinematics(b.dx[l], b.dy[l], b.dz[l], b.dist2[l], b.ri[l], b.rj[l], b.dvx[l], b.dvy[l], b.dvz[l],
                            b.wix[l], b.wiy[l], b.wiz[l], b.wjx[l], b.wjy[l], b.wjz[l], b.inv_mi[l], b.inv_mj[l]);
        double hx = b.hx[l], hy = b.hy[l], hz = b.hz[l];
        const frictional::Contact<double> c =
            frictional::evaluate(g, b.e_star[l], b.g_star[l], b.friction[l], b.damping_ratio[l], dt, hx, hy, hz);
        b.hx[l] = hx;
        b.hy[l] = hy;
        b.hz[l] = hz;
        store_lane_force(b, l, g.nx, g.ny, g.nz, c.normal, c.t.x, c.t.y, c.t.z, g.di, g.dj);
        b.fe[l] = c.elastic;
    }
}
