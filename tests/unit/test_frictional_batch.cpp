// The batched frictional law (contact/frictional_batch.hpp) against the scalar laws of
// contact/hertz_mindlin.hpp and the contact geometry of the engine: equal to the bit, for the
// baseline build and for the AVX2 build where the processor has it, over random contacts that
// stick, slide, separate fast enough to clip the normal force, and start without history.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/hertz_mindlin.hpp"

namespace {

using sdem::Vec3;

struct Contact {
    Vec3 d, dv, wi, wj, h;
    double ri, rj, inv_mi, inv_mj;
    sdem::PairParameters pp;
};

struct Result {
    Vec3 f, ti, tj, h;
    double fe;
};

// The scalar path, as Simulation::compute_forces evaluates a frictional contact.
Result scalar(const Contact& c, double dt) {
    const double dist = std::sqrt(sdem::norm2(c.d));
    const double inv_dist = 1.0 / dist;
    const Vec3 nrm = inv_dist * c.d;
    const double rsum = c.ri + c.rj;
    const double u = rsum - dist;
    const double di = std::clamp(0.5 * (dist + (c.ri * c.ri - c.rj * c.rj) * inv_dist), 0.0, dist);
    const double dj = dist - di;
    const Vec3 vrel = c.dv - cross(di * c.wi + dj * c.wj, nrm);
    const double vn = dot(vrel, nrm);
    const Vec3 vt = vrel - vn * nrm;
    const double inv_rsum = 1.0 / rsum;
    const double r_star = c.ri * c.rj * inv_rsum;
    const double m_star = 1.0 / (c.inv_mi + c.inv_mj);
    Result r;
    r.h = c.h;
    sdem::rotate_history_into_plane(r.h, nrm);
    const double root = sdem::contact_root(r_star, u);
    const sdem::NormalForce fn = sdem::kelvin_voigt_normal_root(c.pp, root, m_star, u, -vn);
    const Vec3 ft = sdem::mindlin_coulomb_tangential_root(c.pp, root, m_star, fn.total, vt, dt, r.h);
    const Vec3 nxf = cross(nrm, ft);
    r.f = ft - fn.total * nrm;
    r.ti = di * nxf;
    r.tj = dj * nxf;
    r.fe = fn.elastic;
    return r;
}

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool same(const Vec3& a, const Vec3& b) { return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z); }

std::vector<Contact> random_contacts(std::size_t count) {
    std::mt19937_64 rng(20261213);
    std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
    auto vec = [&](double s) { return Vec3{s * sym(rng), s * sym(rng), s * sym(rng)}; };
    std::vector<Contact> out;
    while (out.size() < count) {
        Contact c;
        c.ri = 5e-6 * (1.0 + unit(rng));
        c.rj = 5e-6 * (1.0 + unit(rng));
        const Vec3 dir = vec(1.0);
        const double len = sdem::norm(dir);
        if (len < 0.1 || len > 1.0) continue;
        const double overlap = (c.ri + c.rj) * 1e-3 * std::pow(10.0, -3.0 * unit(rng));
        c.d = ((c.ri + c.rj - overlap) / len) * dir;
        const std::size_t kind = out.size() % 4;
        // Velocities from creeping to impact (kind 3 separates fast: the normal force clips to 0).
        const double speed = kind == 3 ? 50.0 : std::pow(10.0, -4.0 + 5.0 * unit(rng));
        c.dv = vec(speed);
        if (kind == 3) c.dv = c.dv + (speed / len) * dir;
        c.wi = vec(speed / c.ri);
        c.wj = vec(speed / c.rj);
        // No history, a small one (sticks), a large one (slides).
        c.h = kind == 0 ? Vec3{} : vec(overlap * (kind == 1 ? 1e-3 : 10.0));
        c.inv_mi = 1.0 / (5910.0 * 4.18879 * c.ri * c.ri * c.ri);
        c.inv_mj = 1.0 / (5910.0 * 4.18879 * c.rj * c.rj * c.rj);
        c.pp.e_star = 1e11 * (0.5 + unit(rng));
        c.pp.g_star = 4e10 * (0.5 + unit(rng));
        c.pp.friction = out.size() % 7 == 0 ? 0.0 : unit(rng);
        c.pp.damping_ratio = out.size() % 5 == 0 ? 0.0 : unit(rng);
        out.push_back(c);
    }
    return out;
}

void check(void (*kernel)(sdem::FrictionalBatch&, double)) {
    const double dt = 1e-9;
    const std::vector<Contact> contacts = random_contacts(4000);
    sdem::FrictionalBatch b;
    int sticking = 0, sliding = 0, clipped = 0;
    for (std::size_t start = 0; start < contacts.size(); start += sdem::FrictionalBatch::kSize) {
        // Batches of every length, not only full ones.
        const int count = static_cast<int>(
            std::min<std::size_t>(contacts.size() - start, 1 + start / sdem::FrictionalBatch::kSize % 32));
        b.count = count;
        for (int l = 0; l < count; ++l) {
            const Contact& c = contacts[start + l];
            b.dx[l] = c.d.x, b.dy[l] = c.d.y, b.dz[l] = c.d.z, b.dist2[l] = sdem::norm2(c.d);
            b.ri[l] = c.ri, b.rj[l] = c.rj;
            b.dvx[l] = c.dv.x, b.dvy[l] = c.dv.y, b.dvz[l] = c.dv.z;
            b.wix[l] = c.wi.x, b.wiy[l] = c.wi.y, b.wiz[l] = c.wi.z;
            b.wjx[l] = c.wj.x, b.wjy[l] = c.wj.y, b.wjz[l] = c.wj.z;
            b.inv_mi[l] = c.inv_mi, b.inv_mj[l] = c.inv_mj;
            b.e_star[l] = c.pp.e_star, b.g_star[l] = c.pp.g_star;
            b.friction[l] = c.pp.friction, b.damping_ratio[l] = c.pp.damping_ratio;
            b.hx[l] = c.h.x, b.hy[l] = c.h.y, b.hz[l] = c.h.z;
        }
        kernel(b, dt);
        for (int l = 0; l < count; ++l) {
            const Contact& c = contacts[start + l];
            const Result r = scalar(c, dt);
            ASSERT_TRUE(same(r.f, {b.fx[l], b.fy[l], b.fz[l]})) << "contact " << start + l;
            ASSERT_TRUE(same(r.ti, {b.tix[l], b.tiy[l], b.tiz[l]})) << "contact " << start + l;
            ASSERT_TRUE(same(r.tj, {b.tjx[l], b.tjy[l], b.tjz[l]})) << "contact " << start + l;
            ASSERT_TRUE(same(r.h, {b.hx[l], b.hy[l], b.hz[l]})) << "contact " << start + l;
            ASSERT_TRUE(same(r.fe, b.fe[l])) << "contact " << start + l;
            const double fn = -dot(r.f, (1.0 / std::sqrt(sdem::norm2(c.d))) * c.d);
            clipped += fn == 0.0;
            const double ft2 = sdem::norm2(r.f) - fn * fn;
            (ft2 >= 0.999999 * c.pp.friction * c.pp.friction * fn * fn && fn > 0.0 ? sliding : sticking) += 1;
        }
    }
    // The random contacts reach every branch of the law.
    EXPECT_GT(sticking, 100);
    EXPECT_GT(sliding, 100);
    EXPECT_GT(clipped, 100);
}

TEST(FrictionalBatch, BaselineBuildEqualsTheScalarLawsToTheBit) { check(sdem::detail::frictional_batch_base); }

TEST(FrictionalBatch, Avx2BuildEqualsTheScalarLawsToTheBit) {
    if (!sdem::detail::has_avx2()) GTEST_SKIP() << "no AVX2 on this processor";
    check(sdem::detail::frictional_batch_avx2);
}

}  // namespace
