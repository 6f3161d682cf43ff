// The batched bond law (contact/bond_batch.hpp) against the scalar path of the engine
// (pair_kinematics, rotate_history_into_plane, BondLaw::evaluate): equal to the bit, over random
// bonds of both elastic models of the neck, in compression and in tension, with and without history
// and damage.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "sinterdem/contact/bond.hpp"
#include "sinterdem/contact/bond_batch.hpp"
#include "sinterdem/contact/geometry.hpp"
#include "sinterdem/contact/hertz_mindlin.hpp"

namespace {

using sdem::Vec3;

struct Bond {
    Vec3 d, dv, wi, wj, h;
    double ri, rj, inv_mi, inv_mj, viscous_overlap, neck_radius, damage;
    sdem::PairParameters pp;
    sdem::NeckElasticity elasticity;
};

struct Result {
    Vec3 f, ti, tj, h;
    double fe;
};

Result scalar(const Bond& c, double dt) {
    const sdem::PairKinematics g =
        sdem::pair_kinematics(c.d.x, c.d.y, c.d.z, sdem::norm2(c.d), c.ri, c.rj, c.dv.x, c.dv.y, c.dv.z,
                              c.wi.x, c.wi.y, c.wi.z, c.wj.x, c.wj.y, c.wj.z, c.inv_mi, c.inv_mj);
    const Vec3 nrm{g.nx, g.ny, g.nz};
    Result r;
    r.h = c.h;
    sdem::rotate_history_into_plane(r.h, nrm);
    const sdem::ContactForce f = sdem::BondLaw::evaluate({c.pp, c.elasticity}, g, dt,
                                                         {r.h, c.viscous_overlap, c.neck_radius, c.damage});
    const Vec3 nxf = cross(nrm, f.tangential);
    r.f = f.tangential - f.normal_total * nrm;
    r.ti = g.di * nxf;
    r.tj = g.dj * nxf;
    r.fe = f.normal_elastic;
    return r;
}

bool same(double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
bool same(const Vec3& a, const Vec3& b) {
    return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z);
}

std::vector<Bond> random_bonds(std::size_t count) {
    std::mt19937_64 rng(20261225);
    std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
    auto vec = [&](double s) { return Vec3{s * sym(rng), s * sym(rng), s * sym(rng)}; };
    std::vector<Bond> out;
    while (out.size() < count) {
        Bond c;
        c.ri = 5e-6 * (1.0 + unit(rng));
        c.rj = 5e-6 * (1.0 + unit(rng));
        const Vec3 dir = vec(1.0);
        const double len = sdem::norm(dir);
        if (len < 0.1 || len > 1.0) continue;
        const double rsum = c.ri + c.rj;
        const double overlap = rsum * 1e-2 * std::pow(10.0, -3.0 * unit(rng));
        c.d = ((rsum - overlap) / len) * dir;
        // u_v below the overlap (compression) or above it (tension).
        c.viscous_overlap = overlap / rsum * (out.size() % 3 == 0 ? 1.0 + unit(rng) : unit(rng));
        c.neck_radius = 0.3 * unit(rng);
        const double speed = std::pow(10.0, -4.0 + 5.0 * unit(rng));
        c.dv = vec(speed);
        c.wi = vec(speed / c.ri);
        c.wj = vec(speed / c.rj);
        c.h = out.size() % 4 == 0 ? Vec3{} : vec(1e-3 * unit(rng));
        c.inv_mi = 1.0 / (5910.0 * 4.18879 * c.ri * c.ri * c.ri);
        c.inv_mj = 1.0 / (5910.0 * 4.18879 * c.rj * c.rj * c.rj);
        c.pp.e_star = 1e11 * (0.5 + unit(rng));
        c.pp.g_star = 4e10 * (0.5 + unit(rng));
        c.pp.damping_ratio = out.size() % 5 == 0 ? 0.0 : unit(rng);
        c.damage = out.size() % 3 == 1 ? unit(rng) : 0.0;
        c.elasticity = out.size() % 2 == 0 ? sdem::NeckElasticity::Disc : sdem::NeckElasticity::Hertz;
        out.push_back(c);
    }
    return out;
}

TEST(BondBatch, EqualsTheScalarBondLawToTheBit) {
    const double dt = 1e-9;
    const std::vector<Bond> bonds = random_bonds(4000);
    sdem::BondBatch b;
    int tension = 0, compression = 0;
    for (std::size_t start = 0; start < bonds.size(); start += sdem::BondBatch::kSize) {
        // Batches of every length, not only full ones.
        const int count = static_cast<int>(
            std::min<std::size_t>(bonds.size() - start, 1 + start / sdem::BondBatch::kSize % 32));
        b.count = count;
        for (int l = 0; l < count; ++l) {
            const Bond& c = bonds[start + l];
            b.dx[l] = c.d.x, b.dy[l] = c.d.y, b.dz[l] = c.d.z, b.dist2[l] = sdem::norm2(c.d);
            b.ri[l] = c.ri, b.rj[l] = c.rj;
            b.dvx[l] = c.dv.x, b.dvy[l] = c.dv.y, b.dvz[l] = c.dv.z;
            b.wix[l] = c.wi.x, b.wiy[l] = c.wi.y, b.wiz[l] = c.wi.z;
            b.wjx[l] = c.wj.x, b.wjy[l] = c.wj.y, b.wjz[l] = c.wj.z;
            b.inv_mi[l] = c.inv_mi, b.inv_mj[l] = c.inv_mj;
            b.e_star[l] = c.pp.e_star, b.g_star[l] = c.pp.g_star, b.damping_ratio[l] = c.pp.damping_ratio;
            b.disc[l] = c.elasticity == sdem::NeckElasticity::Disc ? 1.0 : 0.0;
            b.viscous_overlap[l] = c.viscous_overlap, b.neck_radius[l] = c.neck_radius,
            b.damage[l] = c.damage;
            b.hx[l] = c.h.x, b.hy[l] = c.h.y, b.hz[l] = c.h.z;
        }
        sdem::evaluate_bond_batch(b, dt);
        for (int l = 0; l < count; ++l) {
            const Result r = scalar(bonds[start + l], dt);
            ASSERT_TRUE(same(r.f, {b.fx[l], b.fy[l], b.fz[l]})) << "bond " << start + l;
            ASSERT_TRUE(same(r.ti, {b.tix[l], b.tiy[l], b.tiz[l]})) << "bond " << start + l;
            ASSERT_TRUE(same(r.tj, {b.tjx[l], b.tjy[l], b.tjz[l]})) << "bond " << start + l;
            ASSERT_TRUE(same(r.h, {b.hx[l], b.hy[l], b.hz[l]})) << "bond " << start + l;
            ASSERT_TRUE(same(r.fe, b.fe[l])) << "bond " << start + l;
            (r.fe < 0.0 ? tension : compression) += 1;
        }
    }
    // The random bonds pull and push.
    EXPECT_GT(tension, 500);
    EXPECT_GT(compression, 500);
}

}  // namespace
