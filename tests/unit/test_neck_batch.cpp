// The batched neck law (contact/neck_batch.hpp) against the scalar path of the engine
// (pair_kinematics, rotate_history_into_plane, carry_shear_history, NeckLaw::evaluate): equal to
// the bit, over random disc necks that are fresh from a frictional contact, virgin, growing,
// reaching a_max, in equilibrium, frozen (D_eff = 0) or nearly free, with every r̄ of Eq. 7.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "sinterdem/contact/geometry.hpp"
#include "sinterdem/contact/hertz_mindlin.hpp"
#include "sinterdem/contact/neck.hpp"
#include "sinterdem/contact/neck_batch.hpp"
#include "sinterdem/contact/regimes.hpp"

namespace {

using sdem::Vec3;

struct Neck {
    Vec3 d, dv, wi, wj, h;
    double ri, rj, inv_mi, inv_mj, viscous_overlap, neck_radius;
    std::uint8_t equilibrium, from_frictional, touched;
    sdem::PairParameters pp;
    sdem::SinteringParameters cfg;
    sdem::NeckConstants constants;
};

struct Result {
    Vec3 f, ti, tj, h;
    double fe, fs, viscous_overlap, neck_radius;
    std::uint8_t equilibrium;
};

Result scalar(const Neck& c, double dt) {
    const sdem::PairKinematics g =
        sdem::pair_kinematics(c.d.x, c.d.y, c.d.z, sdem::norm2(c.d), c.ri, c.rj, c.dv.x, c.dv.y, c.dv.z,
                              c.wi.x, c.wi.y, c.wi.z, c.wj.x, c.wj.y, c.wj.z, c.inv_mi, c.inv_mj);
    const Vec3 nrm{g.nx, g.ny, g.nz};
    Result r;
    r.h = c.h;
    r.viscous_overlap = c.viscous_overlap;
    r.neck_radius = c.neck_radius;
    r.equilibrium = c.equilibrium;
    sdem::rotate_history_into_plane(r.h, nrm);
    sdem::carry_shear_history(c.from_frictional ? sdem::kFrictional : sdem::kNeck, sdem::kNeck,
                              c.touched != 0, c.pp.g_star, g.r_star, g.overlap, r.h);
    const sdem::ContactForce f = sdem::NeckLaw::evaluate(
        {c.pp, c.cfg, c.constants}, g, dt, {r.h, r.viscous_overlap, r.neck_radius, r.equilibrium});
    const Vec3 nxf = cross(nrm, f.tangential);
    r.f = f.tangential - f.normal_total * nrm;
    r.ti = g.di * nxf;
    r.tj = g.dj * nxf;
    r.fe = f.normal_elastic;
    r.fs = f.normal_sintering;
    return r;
}

bool same(double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
bool same(const Vec3& a, const Vec3& b) {
    return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z);
}

std::vector<Neck> random_necks(std::size_t count) {
    std::mt19937_64 rng(20261226);
    std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
    auto vec = [&](double s) { return Vec3{s * sym(rng), s * sym(rng), s * sym(rng)}; };
    std::vector<Neck> out;
    while (out.size() < count) {
        const std::size_t m = out.size();
        Neck c;
        c.ri = 5e-6 * (1.0 + unit(rng));
        c.rj = 5e-6 * (1.0 + unit(rng));
        const Vec3 dir = vec(1.0);
        const double len = sdem::norm(dir);
        if (len < 0.1 || len > 1.0) continue;
        const double rsum = c.ri + c.rj;
        // Mostly overlapping, some apart (a neck holds in tension).
        const double overlap = rsum * 1e-2 * std::pow(10.0, -3.0 * unit(rng)) * (m % 9 == 0 ? -1.0 : 1.0);
        c.d = ((rsum - overlap) / len) * dir;
        const double r_min = std::min(c.ri, c.rj);
        c.cfg.dihedral_angle = 100.0 + 60.0 * unit(rng);
        c.cfg.surface_energy = 1.5;
        c.cfg.driving_force = m % 6 != 0;
        c.cfg.driving_force_radius = static_cast<sdem::SinteringParameters::DrivingForceRadius>(m % 3);
        c.cfg.tangential_viscosity_ratio = m % 8 == 0 ? 0.0 : 0.01 * (0.5 + unit(rng));
        // D_eff from frozen (0) to nearly free.
        const double d_eff = m % 7 == 0 ? 0.0 : std::pow(10.0, -40.0 + 16.0 * unit(rng));
        c.constants = sdem::make_neck_constants(c.cfg, d_eff, m % 5 == 0 ? unit(rng) : 1.0);
        const double a_max = r_min * c.constants.sin_half;
        // A virgin neck, one below a_max, one at or over it, one in equilibrium.
        const std::size_t kind = m % 4;
        c.neck_radius = kind == 0 ? 0.0 : (kind == 1 ? unit(rng) : 1.0 + 0.01 * unit(rng)) * a_max / rsum;
        c.equilibrium = kind == 3;
        c.viscous_overlap = std::abs(overlap) / rsum * unit(rng);
        c.from_frictional = m % 10 == 1;
        c.touched = m % 20 != 1;
        const double speed = std::pow(10.0, -6.0 + 5.0 * unit(rng));
        c.dv = vec(speed);
        c.wi = vec(speed / c.ri);
        c.wj = vec(speed / c.rj);
        c.h = m % 11 == 0 ? Vec3{} : vec(c.from_frictional ? 1e-9 : 1e-3 * unit(rng));
        c.inv_mi = 1.0 / (5910.0 * 4.18879 * c.ri * c.ri * c.ri);
        c.inv_mj = 1.0 / (5910.0 * 4.18879 * c.rj * c.rj * c.rj);
        c.pp.e_star = 1e11 * (0.5 + unit(rng));
        c.pp.g_star = 4e10 * (0.5 + unit(rng));
        c.pp.damping_ratio = m % 5 == 0 ? 0.0 : unit(rng);
        out.push_back(c);
    }
    return out;
}

TEST(NeckBatch, EqualsTheScalarNeckLawToTheBit) {
    const std::vector<Neck> necks = random_necks(4000);
    sdem::NeckBatch b;
    int flowing = 0, settled = 0, pulled = 0;
    for (const double dt : {1e-9, 1e-3, 0.0}) {
        for (std::size_t start = 0; start < necks.size(); start += sdem::NeckBatch::kSize) {
            // Batches of every length, not only full ones.
            const int count = static_cast<int>(
                std::min<std::size_t>(necks.size() - start, 1 + start / sdem::NeckBatch::kSize % 32));
            b.count = count;
            for (int l = 0; l < count; ++l) {
                const Neck& c = necks[start + l];
                b.dx[l] = c.d.x, b.dy[l] = c.d.y, b.dz[l] = c.d.z, b.dist2[l] = sdem::norm2(c.d);
                b.ri[l] = c.ri, b.rj[l] = c.rj;
                b.dvx[l] = c.dv.x, b.dvy[l] = c.dv.y, b.dvz[l] = c.dv.z;
                b.wix[l] = c.wi.x, b.wiy[l] = c.wi.y, b.wiz[l] = c.wi.z;
                b.wjx[l] = c.wj.x, b.wjy[l] = c.wj.y, b.wjz[l] = c.wj.z;
                b.inv_mi[l] = c.inv_mi, b.inv_mj[l] = c.inv_mj;
                b.e_star[l] = c.pp.e_star, b.g_star[l] = c.pp.g_star, b.damping_ratio[l] = c.pp.damping_ratio;
                b.sin_half[l] = c.constants.sin_half,
                b.one_minus_cos_half[l] = c.constants.one_minus_cos_half;
                b.pi_gamma[l] = c.constants.pi_gamma, b.viscosity_factor[l] = c.constants.viscosity_factor;
                using Radius = sdem::SinteringParameters::DrivingForceRadius;
                b.r_bar_min[l] = c.cfg.driving_force_radius == Radius::Min ? 1.0 : 0.0;
                b.r_bar_factor[l] = c.cfg.driving_force_radius == Radius::Effective ? 1.0 : 2.0;
                b.tangential_viscosity_ratio[l] = c.cfg.tangential_viscosity_ratio;
                b.from_frictional[l] = c.from_frictional, b.touched[l] = c.touched;
                b.viscous_overlap[l] = c.viscous_overlap, b.neck_radius[l] = c.neck_radius;
                b.equilibrium[l] = c.equilibrium;
                b.hx[l] = c.h.x, b.hy[l] = c.h.y, b.hz[l] = c.h.z;
            }
            sdem::evaluate_neck_batch(b, dt);
            for (int l = 0; l < count; ++l) {
                const Result r = scalar(necks[start + l], dt);
                const std::size_t c = start + l;
                ASSERT_TRUE(same(r.f, {b.fx[l], b.fy[l], b.fz[l]})) << "neck " << c << " dt " << dt;
                ASSERT_TRUE(same(r.ti, {b.tix[l], b.tiy[l], b.tiz[l]})) << "neck " << c << " dt " << dt;
                ASSERT_TRUE(same(r.tj, {b.tjx[l], b.tjy[l], b.tjz[l]})) << "neck " << c << " dt " << dt;
                ASSERT_TRUE(same(r.h, {b.hx[l], b.hy[l], b.hz[l]})) << "neck " << c << " dt " << dt;
                ASSERT_TRUE(same(r.fe, b.fe[l])) << "neck " << c << " dt " << dt;
                ASSERT_TRUE(same(r.fs, b.fs[l])) << "neck " << c << " dt " << dt;
                ASSERT_TRUE(same(r.viscous_overlap, b.viscous_overlap[l])) << "neck " << c << " dt " << dt;
                ASSERT_TRUE(same(r.neck_radius, b.neck_radius[l])) << "neck " << c << " dt " << dt;
                ASSERT_EQ(r.equilibrium, b.equilibrium[l] != 0.0 ? 1 : 0) << "neck " << c << " dt " << dt;
                (r.equilibrium ? settled : flowing) += 1;
                pulled += r.fe < 0.0;
            }
        }
    }
    // The random necks reach the branches of the law.
    EXPECT_GT(flowing, 1000);
    EXPECT_GT(settled, 1000);
    EXPECT_GT(pulled, 100);
}

}  // namespace
