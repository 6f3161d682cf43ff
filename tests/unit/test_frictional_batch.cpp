// Every path of the frictional law against one reference written here with branches, from the
// equations of contact/hertz_mindlin.hpp: its scalar laws (lane type double of
// contact/frictional_law.hpp), the batched law (contact/frictional_batch.hpp) for its build for
// every instruction set the processor runs (simd/isa.hpp), and the AVX-512 vector sweep
// (engine/frictional_sweep.hpp, lane type simd::avx512::Lanes). Equal to the bit, over random
// contacts that stick, slide, separate fast enough to clip the normal force, and start without
// history.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/geometry.hpp"
#include "sinterdem/contact/hertz_mindlin.hpp"
#include "sinterdem/engine/frictional_sweep.hpp"
#include "sinterdem/simd/isa.hpp"
#include "support/every_isa.hpp"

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

// The law with its branches, as hertz_mindlin.hpp states it: Kelvin–Voigt normal force clipped
// at 0, the history rotated into the tangent plane with its length kept, Mindlin spring and
// dashpot capped by Coulomb with the spring alone carrying the capped force.
struct Reference {
    static void rotate(Vec3& xi, const Vec3& n) {
        const double len2 = sdem::norm2(xi);
        if (len2 == 0.0) return;
        xi -= dot(xi, n) * n;
        const double new2 = sdem::norm2(xi);
        if (new2 > 0.0) xi *= std::sqrt(len2 / new2);
    }
    static sdem::NormalForce normal(const sdem::PairParameters& p, double root, double m_star, double u,
                                    double du_dt) {
        sdem::NormalForce f;
        f.stiffness = 2.0 * p.e_star * root;
        f.elastic = (2.0 / 3.0) * f.stiffness * u;
        const double damping = 2.0 * p.damping_ratio * std::sqrt(m_star * f.stiffness) * du_dt;
        f.total = std::max(f.elastic + damping, 0.0);
        return f;
    }
    static Vec3 tangential(const sdem::PairParameters& p, double root, double m_star, double normal_force,
                           const Vec3& v_t, double dt, Vec3& xi) {
        const double k_t = 8.0 * p.g_star * root;
        const double c_t = 2.0 * p.damping_ratio * std::sqrt(m_star * k_t);
        xi += dt * v_t;
        Vec3 f = k_t * xi + c_t * v_t;
        const double cap = p.friction * normal_force;
        const double f2 = sdem::norm2(f);
        if (f2 > cap * cap) {
            f *= cap / std::sqrt(f2);
            xi = k_t > 0.0 ? (1.0 / k_t) * f : Vec3{};
        }
        return f;
    }
};

// The scalar path, as Simulation::compute_forces evaluates a frictional contact, with the
// reference law.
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
    Reference::rotate(r.h, nrm);
    const double root = std::sqrt(r_star * u);
    const sdem::NormalForce fn = Reference::normal(c.pp, root, m_star, u, -vn);
    const Vec3 ft = Reference::tangential(c.pp, root, m_star, fn.total, vt, dt, r.h);
    const Vec3 nxf = cross(nrm, ft);
    r.f = ft - fn.total * nrm;
    r.ti = di * nxf;
    r.tj = dj * nxf;
    r.fe = fn.elastic;
    return r;
}

bool same(double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
bool same(const Vec3& a, const Vec3& b) {
    return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z);
}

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

// Which branches of the law the contacts reach.
struct Branches {
    int sticking = 0, sliding = 0, clipped = 0;
    void count(const Contact& c, const Result& r) {
        const double fn = -dot(r.f, (1.0 / std::sqrt(sdem::norm2(c.d))) * c.d);
        clipped += fn == 0.0;
        const double ft2 = sdem::norm2(r.f) - fn * fn;
        (ft2 >= 0.999999 * c.pp.friction * c.pp.friction * fn * fn && fn > 0.0 ? sliding : sticking) += 1;
    }
    void expect_every_one() const {
        EXPECT_GT(sticking, 100);
        EXPECT_GT(sliding, 100);
        EXPECT_GT(clipped, 100);
    }
};

// The scalar laws of hertz_mindlin.hpp, as the walls call them (R* and u given), and the
// geometry of contact/geometry.hpp, both with lane type double, against the reference.
TEST(FrictionalScalarLaws, EqualTheReferenceToTheBit) {
    const double dt = 1e-9;
    Branches reached;
    for (const Contact& c : random_contacts(4000)) {
        const Result expected = scalar(c, dt);
        const sdem::PairKinematics g =
            sdem::pair_kinematics(c.d.x, c.d.y, c.d.z, sdem::norm2(c.d), c.ri, c.rj, c.dv.x, c.dv.y, c.dv.z,
                                  c.wi.x, c.wi.y, c.wi.z, c.wj.x, c.wj.y, c.wj.z, c.inv_mi, c.inv_mj);
        const Vec3 nrm{g.nx, g.ny, g.nz}, vt{g.vtx, g.vty, g.vtz};
        Vec3 h = c.h;
        sdem::rotate_history_into_plane(h, nrm);
        const sdem::NormalForce fn = sdem::kelvin_voigt_normal(c.pp, g.r_star, g.m_star, g.overlap, -g.vn);
        const Vec3 ft =
            sdem::mindlin_coulomb_tangential(c.pp, g.r_star, g.m_star, g.overlap, fn.total, vt, dt, h);
        const Vec3 nxf = cross(nrm, ft);
        ASSERT_TRUE(same(expected.f, ft - fn.total * nrm));
        ASSERT_TRUE(same(expected.ti, g.di * nxf));
        ASSERT_TRUE(same(expected.tj, g.dj * nxf));
        ASSERT_TRUE(same(expected.h, h));
        ASSERT_TRUE(same(expected.fe, fn.elastic));
        reached.count(c, expected);
    }
    reached.expect_every_one();
}

void check(void (*kernel)(sdem::FrictionalBatch&, double)) {
    const double dt = 1e-9;
    const std::vector<Contact> contacts = random_contacts(4000);
    sdem::FrictionalBatch b;
    Branches reached;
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
            reached.count(c, r);
        }
    }
    // The random contacts reach every branch of the law.
    reached.expect_every_one();
}

// The build evaluate_frictional_batch takes for the instruction set (base: baseline x86-64).
using FrictionalBatchBuild = EveryIsa;
TEST_P(FrictionalBatchBuild, EqualsTheScalarLawsToTheBit) {
    check(sdem::evaluate_frictional_batch);
}
INSTANTIATE_TEST_SUITE_P(Isa, FrictionalBatchBuild, ::testing::ValuesIn(sdem::simd::kIsas), isa_test_name);

// The vector sweep (engine/frictional_sweep.hpp) over a run of pairs whose count is not a multiple
// of the batch, against the scalar path applied pair by pair in pair order: a contact test on
// (x_j + shift) - x_i, the history of pairs that did not touch at the last step taken as zero
// (their slots hold a stale value), one set of pair parameters per pair of materials, each touching
// pair's force and torques in its slots; slots of pairs that do not touch stay as they were.
TEST(FrictionalSweep, EqualsTheScalarPathPairByPair) {
    if (sdem::simd::cpu_isa() < sdem::simd::Isa::avx512) GTEST_SKIP() << "the vector sweep needs AVX-512";
    const sdem::simd::ScopedIsa isa(sdem::simd::Isa::avx512);
    ASSERT_TRUE(sdem::frictional_sweep_available());
    const double dt = 1e-9;
    std::mt19937_64 rng(20261214);
    std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
    auto vec = [&](double s) { return Vec3{s * sym(rng), s * sym(rng), s * sym(rng)}; };
    const std::size_t m = 2 * sdem::FrictionalBatch::kSize * 3 + 13, owners = m / 3 + 1, n = owners + m;
    const sdem::PairParameters params[4] = {{1.0e11, 4.0e10, 0.3, 0.2},
                                            {1.5e11, 5.0e10, 0.5, 0.1},
                                            {1.5e11, 5.0e10, 0.5, 0.1},
                                            {2.0e11, 7.0e10, 0.0, 0.0}};
    Vec3 shift[sdem::kPeriodicImages] = {{}, {4e-4, 0.0, 0.0}, {0.0, -4e-4, 0.0}};
    std::vector<Vec3> x(n), v(n), w(n);
    std::vector<double> radius(n), inv_mass(n);
    std::vector<std::int32_t> material(n);
    for (std::size_t i = 0; i < n; ++i) {
        radius[i] = 5e-6 * (1.0 + unit(rng));
        inv_mass[i] = 1.0 / (5910.0 * 4.18879 * radius[i] * radius[i] * radius[i]);
        material[i] = static_cast<std::int32_t>(rng() % 2);
        x[i] = vec(1e-4);
        v[i] = vec(std::pow(10.0, -3.0 + 4.0 * unit(rng)));
        w[i] = vec(1.0 / radius[i]);
    }
    std::vector<std::uint32_t> owner(m), partner(m);
    std::vector<std::uint8_t> image(m), touching(m);
    std::vector<Vec3> tangential(m), force(m);
    std::vector<sdem::PairTorques> torques(m);
    std::vector<double> elastic(m);
    for (std::size_t k = 0; k < m; ++k) {
        const auto i = static_cast<std::uint32_t>(k / 3), j = static_cast<std::uint32_t>(owners + k);
        owner[k] = i;
        partner[k] = j;
        image[k] = static_cast<std::uint8_t>(k % 5 == 0 ? 1 + k % 2 : 0);
        // Overlapping (most), just apart or far apart (a candidate of the skin).
        const double gap =
            k % 4 == 3 ? (k % 8 == 3 ? 1e-8 : 1e-6) : -(radius[i] + radius[j]) * 1e-3 * unit(rng);
        Vec3 dir = vec(1.0);
        dir = (1.0 / sdem::norm(dir)) * dir;
        x[j] = x[i] + (radius[i] + radius[j] + gap) * dir - shift[image[k]];
        touching[k] = static_cast<std::uint8_t>(rng() % 3 != 0);
        tangential[k] = vec(1e-9);  // a stale value where touching[k] is 0
        force[k] = vec(1.0);
        torques[k] = {{vec(1e-6), vec(1e-6)}};
        elastic[k] = unit(rng);
    }

    // Expected: the scalar path, pair by pair.
    std::vector<std::uint8_t> touching_ref = touching;
    std::vector<Vec3> tangential_ref = tangential, force_ref = force;
    std::vector<sdem::PairTorques> torques_ref = torques;
    std::vector<double> elastic_ref = elastic;
    int touches = 0, fresh = 0;
    for (std::size_t k = 0; k < m; ++k) {
        const std::uint32_t i = owner[k], j = partner[k];
        const Vec3 d = x[j] + shift[image[k]] - x[i];
        const double rsum = radius[i] + radius[j];
        const bool touch = !(sdem::norm2(d) >= rsum * rsum), had = touching[k] != 0;
        touching_ref[k] = touch;
        if (!touch) continue;
        ++touches;
        fresh += !had;
        const Contact c{
            d,         v[j] - v[i], w[i],        w[j],        had ? tangential[k] : Vec3{},
            radius[i], radius[j],   inv_mass[i], inv_mass[j], params[material[i] * 2 + material[j]]};
        const Result r = scalar(c, dt);
        tangential_ref[k] = r.h;
        force_ref[k] = r.f;
        elastic_ref[k] = r.fe;
        torques_ref[k] = {{r.ti, r.tj}};
    }
    ASSERT_GT(touches, static_cast<int>(m / 2));
    ASSERT_LT(touches, static_cast<int>(m));
    ASSERT_GT(fresh, 10);

    std::vector<sdem::KinematicRow> kin(n);
    for (std::size_t i = 0; i < n; ++i)
        kin[i] = sdem::kinematic_row(x[i], radius[i], v[i], inv_mass[i], w[i]);
    // With store_forces, every slot as the scalar path leaves it; without, the normal elastic force
    // slots as they were.
    for (const bool store_forces : {true, false}) {
        std::vector<std::uint8_t> touching_out = touching;
        std::vector<Vec3> tangential_out = tangential, force_out = force;
        std::vector<sdem::PairTorques> torques_out = torques;
        std::vector<double> elastic_out = elastic;
        const sdem::FrictionalSweep sweep{kin.data(),
                                          material.data(),
                                          params,
                                          2,
                                          false,
                                          owner.data(),
                                          partner.data(),
                                          image.data(),
                                          shift,
                                          touching_out.data(),
                                          tangential_out.data(),
                                          force_out.data(),
                                          elastic_out.data(),
                                          store_forces,
                                          torques_out.data()};
        sdem::FrictionalBatch batch;
        sdem::sweep_frictional_pairs(sweep, batch, 0, static_cast<std::uint32_t>(m), dt);
        for (std::size_t k = 0; k < m; ++k) {
            ASSERT_EQ(touching_out[k], touching_ref[k]) << "pair " << k;
            ASSERT_TRUE(same(tangential_out[k], tangential_ref[k])) << "pair " << k;
            ASSERT_TRUE(same(force_out[k], force_ref[k]))
                << "pair " << k << ", store_forces " << store_forces;
            ASSERT_TRUE(same(elastic_out[k], store_forces ? elastic_ref[k] : elastic[k])) << "pair " << k;
            ASSERT_TRUE(same(torques_out[k].on[0], torques_ref[k].on[0])) << "pair " << k;
            ASSERT_TRUE(same(torques_out[k].on[1], torques_ref[k].on[1])) << "pair " << k;
        }
    }
}

// The vector sweep over the random contacts of the batch test, each contact a pair of its own
// (i at the origin at rest, j at d with v_j = dv, so that the sweep's d and dv are the contact's
// to the bit), with one set of parameters per pair of materials: the law's lanes reach every
// branch, and the forces, torques and histories equal the reference's to the bit.
TEST(FrictionalSweep, EqualsTheReferenceOnEveryBranch) {
    if (sdem::simd::cpu_isa() < sdem::simd::Isa::avx512) GTEST_SKIP() << "the vector sweep needs AVX-512";
    const sdem::simd::ScopedIsa isa(sdem::simd::Isa::avx512);
    const double dt = 1e-9;
    constexpr int nm = 6;
    std::vector<Contact> contacts = random_contacts(4000);
    const std::size_t m = contacts.size(), n = 2 * m;
    // The parameters of material pair (a, b), of the kinds random_contacts draws: frictionless
    // and undamped ones among them.
    std::vector<sdem::PairParameters> params(nm * nm);
    for (int a = 0; a < nm; ++a)
        for (int b = 0; b < nm; ++b)
            params[a * nm + b] = {1e11 * (0.6 + 0.1 * (a + b)), 4e10 * (0.6 + 0.1 * (a * b % 7)),
                                  (a + b) % 5 == 0 ? 0.0 : 0.1 * (1 + (a * 3 + b) % 8),
                                  (a * b) % 4 == 1 ? 0.0 : 0.05 * (1 + (a + 2 * b) % 9)};
    std::vector<sdem::KinematicRow> kin(n);
    std::vector<std::int32_t> material(n);
    std::vector<std::uint32_t> owner(m), partner(m);
    std::vector<std::uint8_t> image(m, 0), touching(m, 1);
    std::vector<Vec3> tangential(m), force(m);
    std::vector<sdem::PairTorques> torques(m);
    std::vector<double> elastic(m);
    for (std::size_t k = 0; k < m; ++k) {
        Contact& c = contacts[k];
        const auto i = static_cast<std::uint32_t>(2 * k), j = i + 1;
        owner[k] = i;
        partner[k] = j;
        material[i] = static_cast<std::int32_t>(k % nm);
        material[j] = static_cast<std::int32_t>(k / nm % nm);
        c.pp = params[material[i] * nm + material[j]];
        kin[i] = sdem::kinematic_row({}, c.ri, {}, c.inv_mi, c.wi);
        kin[j] = sdem::kinematic_row(c.d, c.rj, c.dv, c.inv_mj, c.wj);
        tangential[k] = c.h;
    }
    Vec3 shift[sdem::kPeriodicImages] = {};
    const sdem::FrictionalSweep sweep{
        kin.data(),        material.data(), params.data(),  nm,    false,
        owner.data(),      partner.data(),  image.data(),   shift, touching.data(),
        tangential.data(), force.data(),    elastic.data(), true,  torques.data()};
    sdem::FrictionalBatch batch;
    sdem::sweep_frictional_pairs(sweep, batch, 0, static_cast<std::uint32_t>(m), dt);
    Branches reached;
    for (std::size_t k = 0; k < m; ++k) {
        const Contact& c = contacts[k];
        const Result r = scalar(c, dt);
        ASSERT_EQ(touching[k], 1) << "pair " << k;
        ASSERT_TRUE(same(force[k], r.f)) << "pair " << k;
        ASSERT_TRUE(same(tangential[k], r.h)) << "pair " << k;
        ASSERT_TRUE(same(elastic[k], r.fe)) << "pair " << k;
        ASSERT_TRUE(same(torques[k].on[0], r.ti)) << "pair " << k;
        ASSERT_TRUE(same(torques[k].on[1], r.tj)) << "pair " << k;
        reached.count(c, r);
    }
    reached.expect_every_one();
}

}  // namespace
