// Contact laws of the compaction stage (contact/hertz_mindlin.hpp, contact/pair_parameters.hpp):
// Hertz normal spring, Kelvin–Voigt dashpot with clipping, Mindlin tangential spring with the
// Coulomb cap, history rotation, and the effective moduli of paper Eq. 2 (Nosewicz et al. 2020).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "sinterdem/contact/hertz_mindlin.hpp"
#include "sinterdem/contact/pair_parameters.hpp"

namespace {

using sdem::Vec3;

sdem::PairParameters params(double e_star, double g_star, double friction, double zeta) {
    sdem::PairParameters p;
    p.e_star = e_star;
    p.g_star = g_star;
    p.friction = friction;
    p.damping_ratio = zeta;
    return p;
}

Vec3 random_vector(std::mt19937_64& rng, double scale) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    return {scale * u(rng), scale * u(rng), scale * u(rng)};
}

Vec3 random_unit(std::mt19937_64& rng) {
    for (;;) {
        const Vec3 v = random_vector(rng, 1.0);
        const double l = sdem::norm(v);
        if (l > 0.1 && l <= 1.0) return (1.0 / l) * v;
    }
}

// Tangential part of v with respect to the unit normal n.
Vec3 tangential_part(const Vec3& v, const Vec3& n) {
    return v - sdem::dot(v, n) * n;
}

// --- Hertz (paper Eq. 1) -------------------------------------------------------------------

// Numbers picked so the hand result is exact: sqrt(R* u) = sqrt(4e-6 * 1e-6) = 2e-6.
TEST(HertzNormal, ForceAndStiffnessMatchHandComputedValues) {
    const double e_star = 3e9, r_star = 4e-6, u = 1e-6;
    // F_e = 4/3 E* sqrt(R*) u^{3/2} = 4/3 * 3e9 * 2e-6 * 1e-6 = 8e-3 N
    EXPECT_NEAR(sdem::hertz_force(e_star, r_star, u), 8e-3, 1e-15);
    // k_n = 2 E* sqrt(R* u) = 2 * 3e9 * 2e-6 = 1.2e4 N/m
    EXPECT_NEAR(sdem::hertz_stiffness(e_star, r_star, u), 1.2e4, 1e-9);
    // No overlap, no force.
    EXPECT_EQ(sdem::hertz_force(e_star, r_star, 0.0), 0.0);
    EXPECT_EQ(sdem::hertz_stiffness(e_star, r_star, 0.0), 0.0);
    // NiAl–NiAl, R* = 50 um, u = 0.1 um: F = 4/3 * 103.5e9 * sqrt(5e-5) * (1e-7)^1.5.
    const double f = 4.0 / 3.0 * 103.5e9 * std::sqrt(5e-5) * std::pow(1e-7, 1.5);
    EXPECT_NEAR(sdem::hertz_force(103.5e9, 5e-5, 1e-7), f, 1e-14 * f);
}

// k_n = dF_e/du: the central difference (F(u+h) - F(u-h)) / 2h has error O(h^2 F''' ).
TEST(HertzNormal, StiffnessIsTheDerivativeOfTheForce) {
    const double e_star = 139.4e9, r_star = 3e-5;
    for (double u : {1e-9, 1e-8, 3e-7, 2e-6}) {
        const double h = 1e-4 * u;
        const double fd =
            (sdem::hertz_force(e_star, r_star, u + h) - sdem::hertz_force(e_star, r_star, u - h)) / (2.0 * h);
        const double k = sdem::hertz_stiffness(e_star, r_star, u);
        EXPECT_NEAR(fd, k, 1e-7 * k) << "u = " << u;
    }
}

// --- Kelvin–Voigt normal: F_n = max(F_e + c_n du/dt, 0), c_n = 2 zeta sqrt(m* k_n) --------------

TEST(KelvinVoigtNormal, EqualsHertzAtZeroVelocity) {
    const auto p = params(103.5e9, 40e9, 0.3, 0.4);
    const double r_star = 2.5e-5, m_star = 3e-10;
    for (double u : {0.0, 1e-9, 5e-8, 1e-6}) {
        const sdem::NormalForce f = sdem::kelvin_voigt_normal(p, r_star, m_star, u, 0.0);
        const double fe = sdem::hertz_force(p.e_star, r_star, u);
        EXPECT_NEAR(f.elastic, fe, 1e-14 * fe) << "u = " << u;
        EXPECT_NEAR(f.total, fe, 1e-14 * fe) << "u = " << u;
        EXPECT_NEAR(f.stiffness, sdem::hertz_stiffness(p.e_star, r_star, u), 1e-14 * f.stiffness);
    }
}

TEST(KelvinVoigtNormal, DashpotIsTwoZetaSqrtMkTimesRateAndNeverPulls) {
    const auto p = params(213.5e9, 80e9, 0.3, 0.25);
    const double r_star = 1e-5, m_star = 1e-11, u = 2e-8;
    const double k = sdem::hertz_stiffness(p.e_star, r_star, u);
    const double fe = sdem::hertz_force(p.e_star, r_star, u);
    const double c = 2.0 * p.damping_ratio * std::sqrt(m_star * k);
    bool clipped_seen = false;
    for (double rate = -10.0; rate <= 10.0; rate += 0.0625) {
        const sdem::NormalForce f = sdem::kelvin_voigt_normal(p, r_star, m_star, u, rate);
        EXPECT_GE(f.total, 0.0) << "du/dt = " << rate;
        const double expected = std::max(fe + c * rate, 0.0);
        EXPECT_NEAR(f.total, expected, 1e-12 * fe) << "du/dt = " << rate;
        // The elastic part is reported unclipped, whatever the rate.
        EXPECT_NEAR(f.elastic, fe, 1e-14 * fe);
        if (fe + c * rate < 0.0) {
            EXPECT_EQ(f.total, 0.0);
            clipped_seen = true;
        }
    }
    // The sweep must reach the clipped regime, or the clipping was not tested.
    EXPECT_TRUE(clipped_seen);
}

// --- Mindlin tangential spring + Coulomb cap --------------------------------------------------

// Below the cap, without damping and without sliding rate, F_t = k_t xi, k_t = 8 G* sqrt(R* u).
TEST(MindlinTangential, SpringBelowCapIsKtTimesDisplacement) {
    const auto p = params(103.5e9, 38.6e9, 0.5, 0.0);
    const double r_star = 2e-5, m_star = 1e-10, u = 1e-7, fn = 1.0;
    const double k_t = 8.0 * p.g_star * std::sqrt(r_star * u);
    const Vec3 xi0{1e-9, -2e-9, 0.0};  // k_t |xi| ~ 1e-3 N << mu F_n = 0.5 N
    Vec3 xi = xi0;
    const Vec3 f = sdem::mindlin_coulomb_tangential(p, r_star, m_star, u, fn, Vec3{}, 1e-9, xi);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[k], k_t * xi0[k], 1e-14 * k_t * 1e-9) << k;
    EXPECT_EQ(xi.x, xi0.x);
    EXPECT_EQ(xi.y, xi0.y);
    EXPECT_EQ(xi.z, xi0.z);
}

// With a rate: xi += dt v_t, then F_t = k_t xi + c_t v_t, c_t = 2 zeta sqrt(m* k_t).
TEST(MindlinTangential, IncrementAndDashpotBelowCap) {
    const auto p = params(103.5e9, 38.6e9, 0.5, 0.3);
    const double r_star = 2e-5, m_star = 1e-10, u = 1e-7, fn = 1.0, dt = 1e-9;
    const double k_t = 8.0 * p.g_star * std::sqrt(r_star * u);
    const double c_t = 2.0 * p.damping_ratio * std::sqrt(m_star * k_t);
    const Vec3 xi0{1e-9, 0.0, 5e-10};
    const Vec3 vt{0.0, 0.1, -0.2};
    Vec3 xi = xi0;
    const Vec3 f = sdem::mindlin_coulomb_tangential(p, r_star, m_star, u, fn, vt, dt, xi);
    const Vec3 xi_expected = xi0 + dt * vt;
    const Vec3 f_expected = k_t * xi_expected + c_t * vt;
    ASSERT_LT(sdem::norm(f_expected), p.friction * fn);  // really below the cap
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(xi[k], xi_expected[k], 1e-24) << k;
        EXPECT_NEAR(f[k], f_expected[k], 1e-13 * sdem::norm(f_expected)) << k;
    }
}

// |F_t| <= mu F_n always; when sliding, |F_t| = mu F_n along the trial force and the history is
// reset so that the spring alone carries it: k_t xi = F_t.
TEST(MindlinTangential, CoulombCapHoldsAndResetsTheSpring) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int capped = 0, free = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        const auto p = params(1e11, 4e10, 0.05 + 0.9 * unit(rng), 0.5 * unit(rng));
        const double r_star = 1e-5 * (0.5 + unit(rng)), m_star = 1e-10 * (0.5 + unit(rng));
        const double u = 1e-8 * (0.1 + unit(rng)), fn = 0.01 * (0.01 + unit(rng)), dt = 1e-8;
        const Vec3 n = random_unit(rng);
        Vec3 xi = tangential_part(random_vector(rng, 2e-8), n);
        const Vec3 vt = tangential_part(random_vector(rng, 0.5), n);
        const double k_t = 8.0 * p.g_star * std::sqrt(r_star * u);
        const double c_t = 2.0 * p.damping_ratio * std::sqrt(m_star * k_t);
        const Vec3 trial_force = k_t * (xi + dt * vt) + c_t * vt;
        const Vec3 f = sdem::mindlin_coulomb_tangential(p, r_star, m_star, u, fn, vt, dt, xi);
        const double cap = p.friction * fn;
        EXPECT_LE(sdem::norm(f), cap * (1.0 + 1e-14)) << "trial " << trial;
        if (sdem::norm(trial_force) > cap) {
            ++capped;
            EXPECT_NEAR(sdem::norm(f), cap, 1e-13 * cap);
            // Sliding: the force keeps the direction of the trial force.
            EXPECT_NEAR(sdem::dot(f, trial_force), sdem::norm(f) * sdem::norm(trial_force),
                        1e-12 * cap * sdem::norm(trial_force));
            // The spring alone carries the sliding force (so it never points against the slip).
            const Vec3 again = k_t * xi;
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(again[k], f[k], 1e-12 * cap) << "trial " << trial;
        } else {
            ++free;
        }
    }
    // Both branches must have been exercised.
    EXPECT_GT(capped, 100);
    EXPECT_GT(free, 100);
}

// From zero history the first increment, if it reaches the cap, acts along +v_t: F_t is the force
// on i and v_t the velocity of j relative to i, so j drags i along.
TEST(MindlinTangential, SlidingForceOnIFollowsRelativeVelocity) {
    const auto p = params(1e11, 4e10, 0.3, 0.2);
    const double r_star = 1e-5, m_star = 1e-10, u = 1e-8, fn = 1e-3, dt = 1e-7;
    const Vec3 vt{0.3, -0.4, 0.0};  // |v_t| = 0.5
    Vec3 xi{};
    const Vec3 f = sdem::mindlin_coulomb_tangential(p, r_star, m_star, u, fn, vt, dt, xi);
    const double cap = p.friction * fn;
    EXPECT_NEAR(f.x, cap * 0.6, 1e-14);
    EXPECT_NEAR(f.y, -cap * 0.8, 1e-14);
    EXPECT_EQ(f.z, 0.0);
}

// Steady sliding along a new direction: whatever the old history, repeated increments turn the
// capped force towards v_t (the spring is reset onto the cap every step).
TEST(MindlinTangential, SteadySlidingAlignsWithNewVelocity) {
    const auto p = params(1e11, 4e10, 0.3, 0.0);
    const double r_star = 1e-5, u = 1e-8, fn = 1e-3, m_star = 1e-10;
    const double k_t = 8.0 * p.g_star * std::sqrt(r_star * u);
    const double cap = p.friction * fn;
    Vec3 xi{-2.0 * cap / k_t, 0.0, 0.0};  // old history far beyond the cap, along -x
    const Vec3 vt{0.0, 1.0, 0.0};
    const double dt = 0.05 * cap / k_t;  // each step slides 5 % of the elastic limit
    Vec3 f{};
    for (int step = 0; step < 2000; ++step)
        f = sdem::mindlin_coulomb_tangential(p, r_star, m_star, u, fn, vt, dt, xi);
    EXPECT_NEAR(sdem::norm(f), cap, 1e-13 * cap);
    EXPECT_GT(f.y / sdem::norm(f), 1.0 - 1e-9);
}

// Zero normal force (touching, but the dashpot cancels the spring): no tangential force at all,
// and no spring left stored (k_t xi = F_t = 0).
TEST(MindlinTangential, NoNormalForceNoFriction) {
    const auto p = params(1e11, 4e10, 0.5, 0.2);
    Vec3 xi{1e-9, 0, 0};
    const Vec3 f = sdem::mindlin_coulomb_tangential(p, 1e-5, 1e-10, 1e-8, 0.0, Vec3{0, 0.1, 0}, 1e-8, xi);
    EXPECT_EQ(sdem::norm(f), 0.0);
    EXPECT_EQ(sdem::norm(xi), 0.0);
}

// --- History rotation -------------------------------------------------------------------------

TEST(RotateHistory, KeepsLengthAndMakesHistoryTangent) {
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 1000; ++trial) {
        const Vec3 n = random_unit(rng);
        Vec3 xi = random_vector(rng, 1e-7);
        // Keep the history away from the normal: the projection of a parallel vector has no
        // direction to keep a length along.
        if (sdem::norm(tangential_part(xi, n)) < 0.05 * sdem::norm(xi)) continue;
        const double len = sdem::norm(xi);
        sdem::rotate_history_into_plane(xi, n);
        EXPECT_NEAR(sdem::norm(xi), len, 1e-14 * len) << "trial " << trial;
        EXPECT_NEAR(sdem::dot(xi, n), 0.0, 1e-14 * len) << "trial " << trial;
    }
}

TEST(RotateHistory, TangentHistoryIsUnchangedAndZeroStaysZero) {
    const Vec3 n{0.0, 0.0, 1.0};
    Vec3 xi{3e-9, -4e-9, 0.0};
    sdem::rotate_history_into_plane(xi, n);
    EXPECT_EQ(xi.x, 3e-9);
    EXPECT_EQ(xi.y, -4e-9);
    EXPECT_EQ(xi.z, 0.0);
    Vec3 zero{};
    sdem::rotate_history_into_plane(zero, n);
    EXPECT_EQ(sdem::norm(zero), 0.0);
    // Small rotation of the contact (n tilted by 0.01 rad): the history follows with its length.
    const Vec3 tilted{std::sin(0.01), 0.0, std::cos(0.01)};
    Vec3 h{5e-9, 0.0, 0.0};
    sdem::rotate_history_into_plane(h, tilted);
    EXPECT_NEAR(sdem::norm(h), 5e-9, 1e-22);
    EXPECT_NEAR(h.x, 5e-9 * std::cos(0.01), 1e-22);
    EXPECT_NEAR(h.z, -5e-9 * std::sin(0.01), 1e-22);
}

// --- Effective moduli (paper Eq. 2): 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j ----------------

TEST(EffectiveModuli, Eq2HandValuesAndSymmetry) {
    const double e1 = 200e9, nu1 = 0.3, e2 = 70e9, nu2 = 0.25;
    const double expected = 1.0 / ((1.0 - 0.09) / 200e9 + (1.0 - 0.0625) / 70e9);
    EXPECT_NEAR(sdem::effective_young_modulus(e1, nu1, e2, nu2), expected, 1e-15 * expected);
    EXPECT_EQ(sdem::effective_young_modulus(e1, nu1, e2, nu2),
              sdem::effective_young_modulus(e2, nu2, e1, nu1));
    // Identical materials: E* = E / (2 (1 - nu^2)).
    EXPECT_NEAR(sdem::effective_young_modulus(e1, nu1, e1, nu1), 200e9 / (2.0 * 0.91), 1e-15 * 200e9);
    // Shear: 1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j, G = E / (2 (1 + nu)).
    const double g1 = e1 / 2.6, g2 = e2 / 2.5;
    const double g_expected = 1.0 / (1.7 / g1 + 1.75 / g2);
    EXPECT_NEAR(sdem::effective_shear_modulus(e1, nu1, e2, nu2), g_expected, 1e-15 * g_expected);
    EXPECT_EQ(sdem::effective_shear_modulus(e1, nu1, e2, nu2),
              sdem::effective_shear_modulus(e2, nu2, e1, nu1));
}

// A rigid partner (E = inf, as a die wall may be) contributes nothing to the compliance.
TEST(EffectiveModuli, RigidPartnerContributesNothing) {
    const double inf = std::numeric_limits<double>::infinity();
    const double e = 183e9, nu = 0.34;
    const double e_star = sdem::effective_young_modulus(e, nu, inf, 0.3);
    EXPECT_NEAR(e_star, e / (1.0 - nu * nu), 1e-15 * e);
    EXPECT_EQ(e_star, sdem::effective_young_modulus(inf, 0.3, e, nu));
    const double g = e / (2.0 * (1.0 + nu));
    const double g_star = sdem::effective_shear_modulus(e, nu, inf, 0.3);
    EXPECT_NEAR(g_star, g / (2.0 - nu), 1e-15 * g);
    EXPECT_TRUE(std::isfinite(e_star) && std::isfinite(g_star));
}

// Table 1 of the paper (values given to 0.1 GPa): NiAl E = 183 GPa, nu = 0.34; Al2O3 E = 404 GPa,
// nu = 0.232.
TEST(EffectiveModuli, PaperTable1Values) {
    const double e_niai = 183e9, nu_niai = 0.34, e_al2o3 = 404e9, nu_al2o3 = 0.232;
    EXPECT_NEAR(sdem::effective_young_modulus(e_niai, nu_niai, e_niai, nu_niai) / 1e9, 103.5, 0.05);
    EXPECT_NEAR(sdem::effective_young_modulus(e_al2o3, nu_al2o3, e_al2o3, nu_al2o3) / 1e9, 213.5, 0.05);
    EXPECT_NEAR(sdem::effective_young_modulus(e_niai, nu_niai, e_al2o3, nu_al2o3) / 1e9, 139.4, 0.05);
}

}  // namespace
