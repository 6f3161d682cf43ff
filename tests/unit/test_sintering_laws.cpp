// Sintering contact laws (contact/sintering.hpp) against closed forms: Arrhenius D_eff of the
// three Table 1 pairs, Maxwell creep and relaxation, free and pressure-assisted sintering of two
// equal spheres, the a_max stop and the cohesive bond. Reference numbers are those of the design
// note on the sintering model (its table A.1 and Part C), re-derived in the comments here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "sinterdem/contact/pair_parameters.hpp"
#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/core/constants.hpp"
#include "support/rig.hpp"

namespace {

using sdem::kPi;

constexpr double kCelsius = 273.15;
constexpr double kInf = std::numeric_limits<double>::infinity();

sdem::SinteringConfig nial_nial() {
    return rig::table1_nial_nial();
}
sdem::SinteringConfig alumina_alumina() {
    return rig::table1_alumina_alumina();
}
sdem::SinteringConfig nial_alumina() {
    return rig::table1_nial_alumina();
}

// E* of NiAl–NiAl from Table 1 and Eq. 2 (103.5 GPa, docs/sintering-model.md A.1).
double e_star_nial() {
    return sdem::effective_young_modulus(183e9, 0.34, 183e9, 0.34);
}

// 4/3 E* sqrt(R*): F_H(x) = K x^{3/2}.
double hertz_k(double e_star, double r_star) {
    return 4.0 / 3.0 * e_star * std::sqrt(r_star);
}
// Inverse of the Hertz spring: the elastic overlap that carries force f >= 0.
double hertz_overlap(double e_star, double r_star, double f) {
    return std::cbrt(std::pow(f / hertz_k(e_star, r_star), 2.0));
}

// --- Closed form of two-sphere sintering (design C.3, C.4) -------------------------------------
//
// Two equal spheres of radius r, inertia-free, elasticity neglected, neck a^2 = 4 R* u = 2 r u,
// r̄ = R* = r/2 in Eq. 7, and a constant compressive force P on the pair:
//   η(a) du/dt = F_sint(a) + P,  η = π a^4/(8 D),  du/dt = a (da/dt)/r
//   ⇒ a^5 da/dt = κ (α + β a),  κ = 8 r D/π,  α = π γ 4 r̄ (1 − cos Ψ/2) + P,  β = π γ sin Ψ/2.
// With b = α/β and y = a/b:
//   t(a) = ∫_{a0}^{a} s^5 ds / (κ (α + β s)) = b^5 [H(a/b) − H(a0/b)] / (κ β),
//   H(x) = ∫_0^x y^5/(1 + y) dy = x^5/5 − x^4/4 + x^3/3 − x^2/2 + x − ln(1 + x)
//        = Σ_{k>=6} (−1)^k x^k / k   (|x| < 1).
// This is design C.3's G(a) up to a constant. The polynomial form loses about 6 − 6 log10(1/x)
// digits to cancellation (for P = 2 mN, x ~ 1e-3, it loses everything), so small x uses the series.
// Without the a-term (β = 0): a^6 − a0^6 = 6 κ α t (Coble, t^{1/6}).
struct TwoSphereSintering {
    double r = 0.0;         // sphere radius [m]
    double d_eff = 0.0;     // [m^5/(N s)]
    double gamma = 0.0;     // γ_s [J/m^2]; 0 for a pair without driving force
    double psi_deg = 0.0;   // Ψ [°]
    double load = 0.0;      // P [N], compressive
    bool neck_term = true;  // false: drop the a sin Ψ/2 term of Eq. 7

    double kappa() const { return 8.0 * r * d_eff / kPi; }
    double alpha() const {
        const double h = 0.5 * psi_deg * kPi / 180.0;
        return kPi * gamma * 4.0 * (0.5 * r) * (1.0 - std::cos(h)) + load;
    }
    double beta() const { return neck_term ? kPi * gamma * std::sin(0.5 * psi_deg * kPi / 180.0) : 0.0; }

    static double h_integral(double x) {
        if (x < 0.5) {
            double sum = 0.0, p = std::pow(x, 6.0);
            for (int k = 6; k < 200; ++k, p *= x) {
                sum += (k % 2 == 0 ? p : -p) / k;
                if (p < 1e-18 * sum) break;
            }
            return sum;
        }
        return x * x * x * x * x / 5.0 - x * x * x * x / 4.0 + x * x * x / 3.0 - x * x / 2.0 + x -
               std::log1p(x);
    }
    // Time for the neck to grow from a0 to a [s].
    double time(double a0, double a) const {
        const double al = alpha(), be = beta();
        if (be == 0.0) return (std::pow(a, 6.0) - std::pow(a0, 6.0)) / (6.0 * kappa() * al);
        const double b = al / be;
        return std::pow(b, 5.0) * (h_integral(a / b) - h_integral(a0 / b)) / (kappa() * be);
    }
    // Neck radius after time t from a0 (bisection on the monotone t(a)).
    double radius(double a0, double t) const {
        double lo = a0, hi = a0;
        while (time(a0, hi) < t) hi *= 2.0;
        for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
            const double mid = 0.5 * (lo + hi);
            (time(a0, mid) < t ? lo : hi) = mid;
        }
        return 0.5 * (lo + hi);
    }
    // Growth exponent d ln a / d ln t = t (da/dt) / a, with t counted from a0.
    double exponent(double a0, double a) const {
        return time(a0, a) * kappa() * (alpha() + beta() * a) / std::pow(a, 6.0);
    }
};

// Design C.3 and C.4: NiAl, r = 5 µm, 1400 °C.
constexpr double kRadius = 5e-6;
constexpr double kRStar = 0.5 * kRadius;

TwoSphereSintering nial_pair(double load = 0.0) {
    const auto cfg = nial_nial();
    return {kRadius,
            sdem::effective_diffusion(cfg, 1400.0 + kCelsius),
            cfg.surface_energy,
            cfg.dihedral_angle,
            load,
            true};
}

// --- D_eff, Eqs. 5–6 ------------------------------------------------------------------------

TEST(SinteringDiffusion, HandComputedNiAlAt1400C) {
    // ΔH/(R T) = 185000 / (8.314462618 * 1673.15) = 13.29850;  exp(−13.29850) = 1.677006e-6
    // D_gb = 2.55e-5 * 1.677006e-6 = 4.276366e-11 m^2/s
    // δΩ/(k_B T) = 0.5e-9 * 1.2e-29 / (1.380649e-23 * 1673.15) = 2.597383e-19 m^3/N
    // D_eff = 4.276366e-11 * 2.597383e-19 = 1.110729e-29 m^5/(N s)
    EXPECT_NEAR(sdem::effective_diffusion(nial_nial(), 1673.15), 1.110729e-29, 1e-6 * 1.110729e-29);
    // Al2O3 at 1000 °C: ΔH/(R T) = 36.74818, D_gb = 9.751 * 1.097660e-16 = 1.070329e-15,
    // D_eff = 1.070329e-15 * 0.5e-9 * 8.47e-30 / (1.380649e-23 * 1273.15) = 2.578741e-34.
    EXPECT_NEAR(sdem::effective_diffusion(alumina_alumina(), 1273.15), 2.578741e-34, 1e-6 * 2.578741e-34);
}

// docs/sintering-model.md A.1 table, printed to 3 significant digits: agree within half a unit of the last
// one.
TEST(SinteringDiffusion, ReproducesTheDesignTableForTheThreePairs) {
    const double celsius[] = {1000, 1100, 1200, 1300, 1400};
    const double table[5][3] = {{2.24e-31, 2.58e-34, 2.50e-32},
                                {7.41e-31, 3.47e-33, 1.59e-31},
                                {2.07e-30, 3.27e-32, 7.84e-31},
                                {5.07e-30, 2.31e-31, 3.14e-30},
                                {1.11e-29, 1.28e-30, 1.06e-29}};
    const sdem::SinteringConfig cfgs[] = {nial_nial(), alumina_alumina(), nial_alumina()};
    for (int i = 0; i < 5; ++i) {
        for (int j = 0; j < 3; ++j) {
            const double d = sdem::effective_diffusion(cfgs[j], celsius[i] + kCelsius);
            const double unit = std::pow(10.0, std::floor(std::log10(table[i][j])) - 2.0);
            EXPECT_NEAR(d, table[i][j], 0.5 * unit) << celsius[i] << " °C, pair " << j;
        }
    }
    // Frozen below any activity: no transport at T <= 0.
    EXPECT_EQ(sdem::effective_diffusion(nial_nial(), 0.0), 0.0);
}

// --- Eq. 4, 7, 8 and the neck law --------------------------------------------------------------

TEST(SinteringGeometry, ViscosityMatchesEquation4AndDesignMagnitudes) {
    const double d = sdem::effective_diffusion(nial_nial(), 1400.0 + kCelsius);
    EXPECT_DOUBLE_EQ(sdem::neck_viscosity(1e-6, 2e-30), kPi * 1e-24 / 16e-30);
    EXPECT_EQ(sdem::neck_viscosity(1e-6, 0.0), kInf);
    // Design C.2: η = 1.4e2 / 2.2e3 / 1.8e5 / 1.4e6 N s/m at a/r = 0.05 / 0.1 / 0.3 / 0.5 (r = 5 µm).
    const double ratio[] = {0.05, 0.1, 0.3, 0.5};
    const double eta[] = {1.4e2, 2.2e3, 1.8e5, 1.4e6};
    for (int i = 0; i < 4; ++i) {
        const double e = sdem::neck_viscosity(ratio[i] * kRadius, d);
        EXPECT_NEAR(e, eta[i], 0.05 * eta[i]) << ratio[i];
    }
    // τ = η/k with k = 2 E* sqrt(R* u_e), u_e = 10 nm: 3.3e4 N/m and τ = 4.2e-3 s at a/r = 0.05.
    const double k = sdem::signed_hertz_stiffness(e_star_nial(), kRStar, 10e-9);
    EXPECT_NEAR(k, 3.3e4, 0.01 * 3.3e4);
    EXPECT_NEAR(sdem::neck_viscosity(0.05 * kRadius, d) / k, 4.2e-3, 0.05 * 4.2e-3);
}

TEST(SinteringGeometry, DrivingForceMatchesEquation7) {
    const auto cfg = nial_nial();
    const double h = 147.0 / 2.0 * kPi / 180.0;
    const double a = 1.5e-6;
    EXPECT_DOUBLE_EQ(sdem::sintering_force(cfg, kRStar, a),
                     kPi * 1.57 * (4.0 * kRStar * (1.0 - std::cos(h)) + a * std::sin(h)));
    // Design C.3: 3.5e-5 N at a -> 0 and 4.2e-5 N at a = 0.3 r (r̄ = r/2).
    EXPECT_NEAR(sdem::sintering_force(cfg, kRStar, 0.0), 3.5e-5, 0.05e-5);
    EXPECT_NEAR(sdem::sintering_force(cfg, kRStar, 0.3 * kRadius), 4.2e-5, 0.05e-5);
    // No driving force on a NiAl–Al2O3 contact.
    EXPECT_EQ(sdem::sintering_force(nial_alumina(), kRStar, a), 0.0);
}

// Eq. 7's r̄ for each driving_force_radius, equal and unequal spheres, against the closed form
// F_sint = π γ_s [4 r̄ (1 − cos Ψ/2) + a sin Ψ/2] written out by hand: r = 5 µm and 2 µm give
// R* = 10/7 µm, 2R* = 20/7 µm (the default), r_min = 2 µm; equal spheres of 5 µm give r̄ = 5 µm
// for 2R* and r_min and 2.5 µm for R*.
TEST(SinteringGeometry, DrivingForceRadiusOfEachChoice) {
    using R = sdem::SinteringConfig::DrivingForceRadius;
    auto cfg = nial_nial();
    const double h = 147.0 / 2.0 * kPi / 180.0, a = 0.4e-6;
    const auto closed = [&](double r_bar) {
        return kPi * 1.57 * (4.0 * r_bar * (1.0 - std::cos(h)) + a * std::sin(h));
    };
    struct Case {
        double r_i, r_j;
        R choice;
        double r_bar;
    };
    const Case cases[] = {{5e-6, 2e-6, R::Harmonic, 20e-6 / 7.0},
                          {5e-6, 2e-6, R::Effective, 10e-6 / 7.0},
                          {5e-6, 2e-6, R::Min, 2e-6},
                          {5e-6, 5e-6, R::Harmonic, 5e-6},
                          {5e-6, 5e-6, R::Effective, 2.5e-6},
                          {5e-6, 5e-6, R::Min, 5e-6}};
    EXPECT_EQ(cfg.driving_force_radius, R::Harmonic);
    for (const Case& c : cases) {
        cfg.driving_force_radius = c.choice;
        const double r_star = c.r_i * c.r_j / (c.r_i + c.r_j), r_min = std::min(c.r_i, c.r_j);
        const auto pair = sdem::make_neck_pair(cfg, e_star_nial(), 1673.0, r_star, r_min);
        EXPECT_NEAR(pair.r_bar, c.r_bar, 1e-15 * c.r_bar);
        const auto law = sdem::make_neck_constants(cfg, pair.d_eff);
        EXPECT_NEAR(sdem::sintering_force(law, pair.r_bar, a), closed(c.r_bar), 1e-14 * closed(c.r_bar));
    }
    // The first term dominates: for equal spheres 2R* carries twice the R* value of that term.
    cfg.driving_force_radius = R::Harmonic;
    const double f_harmonic =
        sdem::sintering_force(cfg, sdem::driving_force_radius_of(cfg, 2.5e-6, 5e-6), 0.0);
    cfg.driving_force_radius = R::Effective;
    const double f_effective =
        sdem::sintering_force(cfg, sdem::driving_force_radius_of(cfg, 2.5e-6, 5e-6), 0.0);
    EXPECT_DOUBLE_EQ(f_harmonic, 2.0 * f_effective);
}

TEST(SinteringGeometry, MaximumNeckAndTheOverlapThatReachesIt) {
    // docs/sintering-model.md A.1: sin(Ψ/2) = 0.9588 / 0.8949 / 0.9239; B.1: u/r = 0.46 / 0.40 / 0.43 to
    // reach a_max for equal spheres, u = a_max^2 / (4 R*) = r sin^2(Ψ/2) / 2.
    const sdem::SinteringConfig cfgs[] = {nial_nial(), alumina_alumina(), nial_alumina()};
    const double sine[] = {0.9588, 0.8949, 0.9239};
    const double overlap[] = {0.46, 0.40, 0.43};
    for (int j = 0; j < 3; ++j) {
        const double a_max = sdem::max_neck_radius(cfgs[j], kRadius);
        EXPECT_NEAR(a_max / kRadius, sine[j], 5e-5);
        const double u = a_max * a_max / (4.0 * kRStar);
        EXPECT_NEAR(u / kRadius, overlap[j], 0.005);
        EXPECT_NEAR(sdem::neck_radius_from_overlap(kRStar, u), a_max, 1e-15 * a_max);
    }
}

TEST(SinteringGeometry, NeckFromOverlap) {
    EXPECT_DOUBLE_EQ(sdem::neck_radius_from_overlap(2e-6, 2e-8), std::sqrt(4.0 * 2e-6 * 2e-8));
    EXPECT_EQ(sdem::neck_radius_from_overlap(2e-6, 0.0), 0.0);
    EXPECT_EQ(sdem::neck_radius_from_overlap(2e-6, -1e-9), 0.0);
}

// --- Signed Hertz ---------------------------------------------------------------------------

TEST(SinteringHertz, SignedSpringIsOddAndItsStiffnessIsTheDerivative) {
    const double e = 3e9, r = 4e-6;
    // sqrt(R*) x^{3/2} = 2e-3 * 1e-9 at x = 1e-6: F = 4/3 * 3e9 * 2e-12 = 8e-3 N.
    EXPECT_NEAR(sdem::signed_hertz(e, r, 1e-6), 8e-3, 1e-15);
    EXPECT_NEAR(sdem::signed_hertz(e, r, -1e-6), -8e-3, 1e-15);
    EXPECT_EQ(sdem::signed_hertz(e, r, 0.0), 0.0);
    for (double x : {-3e-7, -1e-8, 2e-9, 5e-7}) {
        const double h = 1e-4 * std::abs(x);
        const double fd = (sdem::signed_hertz(e, r, x + h) - sdem::signed_hertz(e, r, x - h)) / (2.0 * h);
        EXPECT_NEAR(sdem::signed_hertz_stiffness(e, r, x), fd, 1e-6 * fd) << x;
    }
}

// --- Maxwell element, backward Euler -----------------------------------------------------------

// Residual of the backward-Euler equation, and the size of its two terms.
double be_residual(double e, double r, double eta, double u, double uv_old, double dt,
                   const sdem::MaxwellStep& s, double* scale) {
    const double spring = sdem::signed_hertz(e, r, u - s.viscous_overlap);
    const double dash = eta / dt * (s.viscous_overlap - uv_old);
    *scale = std::abs(spring) + std::abs(dash);
    return spring - dash;
}

TEST(SinteringMaxwell, BackwardEulerSolvesItsEquationForAnyViscosity) {
    const double e = e_star_nial(), r = kRStar, dt = 1e-2;
    const double uv_old = 3e-8;
    for (double du : {2e-8, 1e-10, -1e-10, -5e-8}) {  // compression and tension (u < u_v)
        const double u = uv_old + du;
        const double k = sdem::signed_hertz_stiffness(e, r, du);
        for (double ratio = 1e-12; ratio <= 1e12; ratio *= 10.0) {  // η/(k dt)
            const double eta = ratio * k * dt;
            const auto s = sdem::maxwell_backward_euler(e, r, eta, u, uv_old, dt);
            double scale = 0.0;
            const double g = be_residual(e, r, eta, u, uv_old, dt, s, &scale);
            // Beyond the solver: u_v is stored to an ulp of u, which both the spring and the
            // dashpot (η/dt) multiply.
            const double ulp = 2.0 * std::numeric_limits<double>::epsilon() * std::abs(u);
            const double k_x = sdem::signed_hertz_stiffness(e, r, std::abs(u - s.viscous_overlap) + ulp);
            EXPECT_LE(std::abs(g), 1e-12 * scale + (k_x + eta / dt) * ulp) << du << " " << ratio;
            // The root lies between u_v^n and u: the spring is never overstretched.
            EXPECT_GE((s.viscous_overlap - uv_old) * du, 0.0);
            EXPECT_GE((u - s.viscous_overlap) * du, 0.0);
            // F_M is that of the solved elastic part: on the Hertz curve of the stored u − u_v to
            // the round-off of u (and a few ulps of its own).
            EXPECT_NEAR(s.force, sdem::signed_hertz(e, r, u - s.viscous_overlap),
                        k_x * ulp + 8.0 * std::numeric_limits<double>::epsilon() * std::abs(s.force));
            EXPECT_NEAR(s.viscous_rate, (s.viscous_overlap - uv_old) / dt,
                        1e-9 * std::abs(du) / dt + std::abs(g) / eta + ulp / dt);
            if (ratio < 1e-6) {
                // Dashpot-dominated: F -> η Δu/dt, the series stiffness -> η/dt.
                EXPECT_NEAR(s.force, eta * du / dt, 1e-3 * std::abs(eta * du / dt)) << du << " " << ratio;
                EXPECT_NEAR(s.algorithmic_stiffness, eta / dt, 1e-3 * eta / dt) << du << " " << ratio;
            }
            // Consistent tangent against a central difference in u; F carries the noise k_x ulp.
            const double h = 1e-3 * std::abs(du);
            const double fd = (sdem::maxwell_backward_euler(e, r, eta, u + h, uv_old, dt).force -
                               sdem::maxwell_backward_euler(e, r, eta, u - h, uv_old, dt).force) /
                              (2.0 * h);
            EXPECT_NEAR(s.algorithmic_stiffness, fd, 1e-5 * std::abs(fd) + 2.0 * k_x * ulp / h)
                << du << " " << ratio;
        }
    }
}

TEST(SinteringMaxwell, FrozenAndInviscidLimits) {
    const double e = e_star_nial(), r = kRStar;
    // η = inf (D_eff = 0) or dt = 0: pure spring about the old u_v, in tension too.
    for (double u : {5e-8, 1e-8}) {
        const auto s = sdem::maxwell_backward_euler(e, r, kInf, u, 2e-8, 1.0);
        EXPECT_EQ(s.viscous_overlap, 2e-8);
        EXPECT_EQ(s.force, sdem::signed_hertz(e, r, u - 2e-8));
        EXPECT_EQ(s.viscous_rate, 0.0);
        EXPECT_EQ(s.algorithmic_stiffness, s.stiffness);
        EXPECT_EQ(sdem::maxwell_backward_euler(e, r, 1e3, u, 2e-8, 0.0).viscous_overlap, 2e-8);
    }
    // η = 0: the dashpot takes the whole overlap at once.
    const auto s = sdem::maxwell_backward_euler(e, r, 0.0, 5e-8, 2e-8, 1.0);
    EXPECT_EQ(s.viscous_overlap, 5e-8);
    EXPECT_EQ(s.force, 0.0);
    EXPECT_NEAR(s.viscous_rate, 3e-8, 1e-22);
}

// Constant force F0 on a frozen neck: u_e = (3 F0 / (4 E* sqrt(R*)))^{2/3} stays, u_v = F0 t / η.
// The driver solves for u^{n+1} each step (Newton with the consistent tangent) so that F = F0.
TEST(SinteringMaxwell, CreepAtConstantForce) {
    const double e = e_star_nial(), r = kRStar, f0 = 1e-3;
    const double eta = sdem::neck_viscosity(0.3 * kRadius, sdem::effective_diffusion(nial_nial(), 1673.15));
    const double u_e = std::pow(3.0 * f0 / (4.0 * e * std::sqrt(r)), 2.0 / 3.0);
    const double dt = 1e-2;
    double u = u_e, uv = 0.0;  // the load is applied instantly: elastic response first
    for (int n = 1; n <= 1000; ++n) {
        sdem::MaxwellStep s;
        for (int it = 0; it < 50; ++it) {
            s = sdem::maxwell_backward_euler(e, r, eta, u, uv, dt);
            const double step = (s.force - f0) / s.algorithmic_stiffness;
            u -= step;
            if (std::abs(step) <= 1e-15 * u) break;
        }
        s = sdem::maxwell_backward_euler(e, r, eta, u, uv, dt);
        uv = s.viscous_overlap;
        const double t = n * dt;
        ASSERT_NEAR(s.force, f0, 1e-12 * f0);
        ASSERT_NEAR(u - uv, u_e, 1e-9 * u_e) << t;
        ASSERT_NEAR(uv, f0 * t / eta, 1e-9 * f0 * t / eta) << t;
        ASSERT_NEAR(s.viscous_rate, f0 / eta, 1e-9 * f0 / eta);
    }
    EXPECT_GT(uv, 2.0 * u_e);  // the creep is visible: 10 s at 1.8e5 N s/m
}

// Relaxation at fixed total overlap: dF/dt = −k(F) F / η with the Hertz tangent
// k = dF/dx = (3/2) K^{2/3} F^{1/3}, K = 4/3 E* sqrt(R*). Separable:
//   F^{−4/3} dF = −(3/2) K^{2/3} dt / η  ⇒  F^{−1/3} = F0^{−1/3} + K^{2/3} t / (2η),
//   i.e. F(t) = F0 (1 + t / (3 τ0))^{−3},  τ0 = η / k(F0).
double relaxed_force(double f0, double kk, double eta, double t) {
    return std::pow(std::cbrt(1.0 / f0) + std::cbrt(kk * kk) * t / (2.0 * eta), -3.0);
}

TEST(SinteringMaxwell, RelaxationFollowsTheHertzClosedForm) {
    const double e = e_star_nial(), r = kRStar, u = 10e-9;
    const double eta = sdem::neck_viscosity(0.1 * kRadius, sdem::effective_diffusion(nial_nial(), 1673.15));
    const double f0 = sdem::signed_hertz(e, r, u);
    const double tau = eta / sdem::signed_hertz_stiffness(e, r, u);
    EXPECT_NEAR(relaxed_force(f0, hertz_k(e, r), eta, 3.0 * tau), f0 / 8.0, 1e-12 * f0);  // (1 + 1)^−3
    const int per_tau = 10000;
    const double dt = tau / per_tau;
    double uv_be = 0.0, uv_cn = 0.0, f_cn = f0;
    for (int n = 1; n <= 10 * per_tau; ++n) {
        const auto be = sdem::maxwell_backward_euler(e, r, eta, u, uv_be, dt);
        const auto cn = sdem::maxwell_crank_nicolson(e, r, eta, u, u, f_cn, uv_cn, dt);
        uv_be = be.viscous_overlap;
        uv_cn = cn.viscous_overlap;
        f_cn = cn.force;
        if (n % (per_tau / 2) == 0) {
            const double exact = relaxed_force(f0, hertz_k(e, r), eta, n * dt);
            EXPECT_NEAR(be.force, exact, 1e-3 * exact) << "BE at t/tau = " << n / per_tau;
            EXPECT_NEAR(f_cn, exact, 1e-3 * exact) << "CN at t/tau = " << n / per_tau;
        }
    }
}

// dt = 100 η/k: backward Euler relaxes monotonically, the trapezoidal rule rings (factor → −1).
TEST(SinteringMaxwell, BackwardEulerDoesNotRingWhenTheStepExceedsTheRelaxationTime) {
    const double e = e_star_nial(), r = kRStar, u = 10e-9;
    const double eta = sdem::neck_viscosity(0.05 * kRadius, sdem::effective_diffusion(nial_nial(), 1673.15));
    const double f0 = sdem::signed_hertz(e, r, u);
    const double dt = 100.0 * eta / sdem::signed_hertz_stiffness(e, r, u);
    double uv_be = 0.0, f_be = f0, uv_cn = 0.0, f_cn = f0;
    int sign_changes_cn = 0;
    for (int n = 0; n < 20; ++n) {
        const auto be = sdem::maxwell_backward_euler(e, r, eta, u, uv_be, dt);
        EXPECT_GT(be.force, 0.0);
        EXPECT_LT(be.force, f_be);
        EXPECT_LE(be.viscous_overlap, u);
        uv_be = be.viscous_overlap;
        f_be = be.force;
        const auto cn = sdem::maxwell_crank_nicolson(e, r, eta, u, u, f_cn, uv_cn, dt);
        if (cn.force * f_cn < 0.0) ++sign_changes_cn;
        uv_cn = cn.viscous_overlap;
        f_cn = cn.force;
    }
    EXPECT_LT(f_be, 1e-3 * f0);           // relaxed (exact: (1 + 2000/3)^−3 ≈ 3e-9)
    EXPECT_GE(sign_changes_cn, 15);       // tension and compression alternate step by step
    EXPECT_GT(std::abs(f_cn), 0.1 * f0);  // and barely decay: |factor| ≈ 0.96
}

TEST(SinteringMaxwell, CrankNicolsonLimits) {
    const double e = e_star_nial(), r = kRStar;
    // Elastic (η = inf) loading from a virgin element: the tangent of the trial overlap.
    const auto s = sdem::maxwell_crank_nicolson(e, r, kInf, 1e-9, 0.0, 0.0, 0.0, 1.0);
    EXPECT_DOUBLE_EQ(s.force, sdem::signed_hertz_stiffness(e, r, 1e-9) * 1e-9);
    EXPECT_EQ(s.viscous_overlap, 0.0);
    // η = 0: relaxed at once.
    const auto z = sdem::maxwell_crank_nicolson(e, r, 0.0, 3e-9, 1e-9, 1e-4, 0.0, 1.0);
    EXPECT_EQ(z.force, 0.0);
    EXPECT_EQ(z.viscous_overlap, 3e-9);
}

// --- Two-sphere sintering --------------------------------------------------------------------

// The closed form against design C.3's table (NiAl, r = 5 µm, 1400 °C, a0 = 0.1 r).
TEST(SinteringTwoSpheres, ClosedFormReproducesTheDesignTable) {
    const auto full = nial_pair();
    auto coble = full;
    coble.neck_term = false;
    const double a0 = 0.1 * kRadius;
    const double a_max = sdem::max_neck_radius(nial_nial(), kRadius);
    const double ratio[] = {0.2, 0.3, 0.5, 0.7, a_max / kRadius};
    const double t_full[] = {29.4, 324, 6.34e3, 4.38e4, 2.62e5};
    const double t_coble[] = {32.8, 380, 8.14e3, 6.13e4, 4.05e5};
    for (int i = 0; i < 5; ++i) {
        EXPECT_NEAR(full.time(a0, ratio[i] * kRadius), t_full[i], 0.01 * t_full[i]) << ratio[i];
        EXPECT_NEAR(coble.time(a0, ratio[i] * kRadius), t_coble[i], 0.01 * t_coble[i]) << ratio[i];
    }
    // Series and polynomial forms of H agree where both are accurate.
    const double x = 0.49999;
    const double poly =
        std::pow(x, 5.0) / 5 - std::pow(x, 4.0) / 4 + x * x * x / 3 - x * x / 2 + x - std::log1p(x);
    EXPECT_NEAR(TwoSphereSintering::h_integral(x), poly, 1e-12 * poly);
}

// η(a) du/dt = F_sint(a) + P with a = sqrt(4 R* u), integrated in time by classical RK4 with the
// law functions; returns the times at which a reaches each target (linear interpolation in a).
std::vector<double> integrate_neck_ode(const sdem::SinteringConfig& cfg, double d_eff, double load, double a0,
                                       const std::vector<double>& targets, bool neck_term = true) {
    auto rate = [&](double u) {
        const double a = sdem::neck_radius_from_overlap(kRStar, u);
        const double f = sdem::sintering_force(cfg, kRStar, neck_term ? a : 0.0) + load;
        return f / sdem::neck_viscosity(a, d_eff);
    };
    std::vector<double> times;
    double u = a0 * a0 / (4.0 * kRStar), t = 0.0;
    std::size_t next = 0;
    while (next < targets.size()) {
        const double dt = 2e-3 * u / rate(u);
        const double k1 = rate(u), k2 = rate(u + 0.5 * dt * k1), k3 = rate(u + 0.5 * dt * k2),
                     k4 = rate(u + dt * k3);
        const double u_new = u + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        const double a_old = sdem::neck_radius_from_overlap(kRStar, u),
                     a_new = sdem::neck_radius_from_overlap(kRStar, u_new);
        while (next < targets.size() && a_new >= targets[next]) {
            times.push_back(t + dt * (targets[next] - a_old) / (a_new - a_old));
            ++next;
        }
        u = u_new;
        t += dt;
    }
    return times;
}

TEST(SinteringTwoSpheres, FreeSinteringWithTheLawFunctionsFollowsTheClosedForm) {
    const auto cfg = nial_nial();
    const auto pair = nial_pair();
    const double a0 = 0.1 * kRadius;
    const std::vector<double> targets = {0.2 * kRadius, 0.3 * kRadius, 0.5 * kRadius, 0.7 * kRadius,
                                         sdem::max_neck_radius(cfg, kRadius)};
    const auto times = integrate_neck_ode(cfg, pair.d_eff, 0.0, a0, targets);
    ASSERT_EQ(times.size(), targets.size());
    for (std::size_t i = 0; i < targets.size(); ++i) {
        const double exact = pair.time(a0, targets[i]);
        EXPECT_NEAR(times[i], exact, 1e-4 * exact) << targets[i] / kRadius;
    }
    EXPECT_NEAR(times[0], 29.4, 0.01 * 29.4);
    EXPECT_NEAR(times[1], 324.0, 0.01 * 324.0);
}

// Without the a-term the law is Coble's a^6 ∝ t: d ln a / d ln t -> 1/6 once a ≫ a0. With it the
// exponent is 1/6 (1 + O(a/b)), b = 4 r̄ (1 − cos Ψ/2) / sin Ψ/2 = 1.49 r, still close at small a.
TEST(SinteringTwoSpheres, GrowthExponentIsOneSixthAtSmallNecks) {
    const auto cfg = nial_nial();
    const auto pair = nial_pair();
    const double a0 = 1e-3 * kRadius;
    const std::vector<double> targets = {0.01 * kRadius, 0.011 * kRadius, 0.05 * kRadius, 0.055 * kRadius};
    auto slope = [&](const std::vector<double>& t, std::size_t i) {
        return std::log(targets[i + 1] / targets[i]) / std::log(t[i + 1] / t[i]);
    };
    const auto coble = integrate_neck_ode(cfg, pair.d_eff, 0.0, a0, targets, false);
    EXPECT_NEAR(slope(coble, 0), 1.0 / 6.0, 1e-4);
    EXPECT_NEAR(slope(coble, 2), 1.0 / 6.0, 1e-4);
    const auto full = integrate_neck_ode(cfg, pair.d_eff, 0.0, a0, targets, true);
    EXPECT_NEAR(slope(full, 0), 1.0 / 6.0, 0.002 / 6.0);  // a/b ≈ 0.007
    EXPECT_NEAR(slope(full, 2), 1.0 / 6.0, 0.01 / 6.0);   // a/b ≈ 0.035
    EXPECT_NEAR(pair.exponent(a0, 0.01 * kRadius), 1.0 / 6.0, 0.002 / 6.0);
}

// The engine's view: advance_neck with the real Hertz spring and backward Euler, inertia-free
// (each step solves F_M − F_sint = P for u^{n+1}), steps dt = h (t + t0). The closed form
// neglects the elastic overlap; starting in equilibrium at a0 = a(u0) it only misses the slow
// change of u_e with F_sint, well below 1 %.
struct PairRun {
    std::vector<double> t, a, u;
    double t_equilibrium = -1.0;
};

PairRun run_pair(const sdem::SinteringConfig& cfg, double load, double a0, double t_end) {
    const double temperature = 1400.0 + kCelsius;
    // The design's tables C.3 and C.4 are for r̄ = R* in Eq. 7 (driving_force_radius = "effective").
    auto pair = sdem::make_neck_pair(cfg, e_star_nial(), temperature, kRStar, kRadius);
    pair.r_bar = kRStar;
    const double u0 = a0 * a0 / (4.0 * kRStar);
    const double f0 = sdem::sintering_force(cfg, kRStar, a0) + load;
    sdem::NeckState state{u0 - hertz_overlap(pair.e_star, kRStar, f0), a0};
    const double t0 = std::pow(a0, 6.0) / (8.0 * kRadius * pair.d_eff / kPi * f0);  // a0 / (da/dt)
    PairRun run;
    run.t.push_back(0.0);
    run.a.push_back(a0);
    run.u.push_back(u0);
    double t = 0.0, u = u0;
    while (t < t_end) {
        const double dt = 1e-3 * (t + t0);
        auto residual = [&](double uu) {
            return sdem::advance_neck(cfg, pair, uu, dt, state).force.total - load;
        };
        // Bracket: at u = u_v^n the spring is slack, so the residual is −F_sint − P < 0.
        double lo = state.viscous_overlap, hi = std::max(u, lo) + 1e-12;
        double f_lo = residual(lo), f_hi = residual(hi);
        while (f_hi <= 0.0) {
            hi = lo + 2.0 * (hi - lo);
            f_hi = residual(hi);
        }
        // Illinois regula falsi to round-off.
        int side = 0;
        double x = hi;
        for (int it = 0; it < 200 && hi - lo > 4e-16 * hi; ++it) {
            x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
            if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
            const double fx = residual(x);
            if (fx == 0.0) break;
            if (fx < 0.0) {
                lo = x, f_lo = fx;
                if (side == -1) f_hi *= 0.5;
                side = -1;
            } else {
                hi = x, f_hi = fx;
                if (side == 1) f_lo *= 0.5;
                side = 1;
            }
        }
        u = x;
        const auto step = sdem::advance_neck(cfg, pair, u, dt, state);
        state = step.state;
        t += dt;
        run.t.push_back(t);
        run.a.push_back(state.neck_radius);
        run.u.push_back(u);
        if (step.equilibrium) {
            run.t_equilibrium = t;
            break;
        }
    }
    return run;
}

// Linear interpolation of y(x) on increasing x.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
    std::size_t i = 1;
    while (i + 1 < x.size() && x[i] < at) ++i;
    return y[i - 1] + (y[i] - y[i - 1]) * (at - x[i - 1]) / (x[i] - x[i - 1]);
}

TEST(SinteringTwoSpheres, FreeSinteringThroughAdvanceNeckReachesAmaxOnTime) {
    const auto cfg = nial_nial();
    const auto pair = nial_pair();
    const double a0 = 0.1 * kRadius;
    const auto run = run_pair(cfg, 0.0, a0, 1e6);
    ASSERT_GT(run.t_equilibrium, 0.0);
    // Times to reach a/r = 0.2, 0.3, 0.5, 0.7 and a_max, against the closed form and design C.3.
    const double ratio[] = {0.2, 0.3, 0.5, 0.7};
    const double design[] = {29.4, 324, 6.34e3, 4.38e4};
    for (int i = 0; i < 4; ++i) {
        const double t = interpolate(run.a, run.t, ratio[i] * kRadius);
        EXPECT_NEAR(t, pair.time(a0, ratio[i] * kRadius), 0.01 * t) << ratio[i];
        EXPECT_NEAR(t, design[i], 0.01 * design[i]) << ratio[i];
    }
    const double a_max = sdem::max_neck_radius(cfg, kRadius);
    EXPECT_NEAR(run.t_equilibrium, pair.time(a0, a_max), 0.01 * run.t_equilibrium);
    EXPECT_NEAR(run.t_equilibrium, 2.62e5, 0.01 * 2.62e5);
    EXPECT_EQ(run.a.back(), a_max);
}

// Design C.4: P = 2 mN from a0 = 0.1 r.
TEST(SinteringTwoSpheres, PressureAssistedPairMatchesTheDesignTable) {
    const auto cfg = nial_nial();
    const double load = 2e-3;
    const auto pair = nial_pair(load);
    const double a0 = 0.1 * kRadius;
    const auto run = run_pair(cfg, load, a0, 1900.0);
    const double t[] = {60, 300, 900, 1800};
    const double a_design[] = {0.434, 0.567, 0.682, 0.765};
    const double u_design[] = {0.094, 0.161, 0.232, 0.293};
    for (int i = 0; i < 4; ++i) {
        const double a = interpolate(run.t, run.a, t[i]);
        const double u = interpolate(run.t, run.u, t[i]);
        const double a_exact = pair.radius(a0, t[i]);
        EXPECT_NEAR(a, a_exact, 0.01 * a_exact) << t[i];
        EXPECT_NEAR(a / kRadius, a_design[i], 0.01 * a_design[i]) << t[i];
        EXPECT_NEAR(u / kRadius, u_design[i], 0.01 * u_design[i]) << t[i];
        EXPECT_NEAR(a_exact / kRadius, a_design[i], 0.01 * a_design[i]) << t[i];
    }
}

// --- Neck state: irreversibility, the a_max stop, mixed pairs, freezing --------------------------

TEST(SinteringNeck, RadiusNeverShrinksAndStartsAtTheOverlapPresent) {
    const auto cfg = nial_nial();
    const auto pair = sdem::make_neck_pair(cfg, e_star_nial(), 1673.15, kRStar, kRadius);
    EXPECT_EQ(pair.r_bar, 2.0 * kRStar);  // the default r̄ of Eq. 7: 2R*, r for equal spheres
    const double u0 = 4e-8;
    auto s = sdem::advance_neck(cfg, pair, u0, 1e-3, sdem::NeckState{});
    EXPECT_DOUBLE_EQ(s.state.neck_radius, std::sqrt(4.0 * kRStar * u0));
    const double a = s.state.neck_radius;
    s = sdem::advance_neck(cfg, pair, 0.5 * u0, 1e-3, s.state);  // unloading
    EXPECT_EQ(s.state.neck_radius, a);
    s = sdem::advance_neck(cfg, pair, -1e-9, 1e-3, s.state);  // even apart: the neck holds, in tension
    EXPECT_EQ(s.state.neck_radius, a);
    EXPECT_LT(s.force.maxwell, 0.0);
    EXPECT_EQ(s.force.sintering, sdem::sintering_force(cfg, 2.0 * kRStar, a));
    EXPECT_EQ(s.force.total, s.force.maxwell - s.force.sintering);
    // The floor keeps η finite at zero overlap.
    const auto f = sdem::advance_neck(cfg, pair, 0.0, 1e-3, sdem::NeckState{});
    EXPECT_EQ(f.state.neck_radius, sdem::kNeckFloorFraction * kRadius);
    EXPECT_LT(f.viscosity, kInf);
}

sdem::SinteringConfig with_elasticity(sdem::SinteringConfig c, sdem::NeckElasticity model) {
    c.neck_elasticity = model;
    return c;
}

TEST(SinteringNeck, ConvenienceOverloadEqualsThePairForm) {
    for (const auto model : {sdem::NeckElasticity::Hertz, sdem::NeckElasticity::Disc}) {
        const auto cfg = with_elasticity(nial_nial(), model);
        const sdem::NeckState st{1e-8, 0.2 * kRadius};
        const auto a = sdem::advance_neck(cfg, e_star_nial(), 1673.15, kRStar, kRadius, 3e-8, 1e-2, st);
        const auto b = sdem::advance_neck(
            cfg, sdem::make_neck_pair(cfg, e_star_nial(), 1673.15, kRStar, kRadius), 3e-8, 1e-2, st);
        EXPECT_EQ(a.force.total, b.force.total);
        EXPECT_EQ(a.state.viscous_overlap, b.state.viscous_overlap);
        // The step is backward Euler with η(a^{n+1}) and the model's spring.
        const auto m =
            model == sdem::NeckElasticity::Hertz
                ? sdem::maxwell_backward_euler(e_star_nial(), kRStar, a.viscosity, 3e-8, 1e-8, 1e-2)
                : sdem::maxwell_backward_euler_linear(2.0 * e_star_nial() * 0.2 * kRadius, a.viscosity, 3e-8,
                                                      1e-8, 1e-2);
        EXPECT_EQ(a.force.maxwell, m.force);
        EXPECT_EQ(a.viscosity, sdem::neck_viscosity(0.2 * kRadius, sdem::effective_diffusion(cfg, 1673.15)));
    }
}

// Design C.5: push a pair past u(a_max). F_sint -> 0, u_v frozen, F_M continuous, then the neck's
// spring (Hertz, or the disc 2 E* a_max) on u − u_v: the neck → bond switch has no force jump.
void expect_amax_stops_the_flow_with_a_continuous_maxwell_force(sdem::NeckElasticity model) {
    const auto cfg = with_elasticity(nial_nial(), model);
    const auto pair = sdem::make_neck_pair(cfg, e_star_nial(), 1673.15, kRStar, kRadius);
    ASSERT_EQ(pair.elasticity, model);
    const double a_max = sdem::max_neck_radius(cfg, kRadius);
    const double dt = 1.0, v = 1e-9;  // approach at 1 nm/s
    const double eta = sdem::neck_viscosity(a_max, pair.d_eff);
    double u = std::pow(0.99 * a_max, 2.0) / (4.0 * kRStar);
    const double x0 = model == sdem::NeckElasticity::Hertz ? hertz_overlap(pair.e_star, kRStar, eta * v)
                                                           : eta * v / (2.0 * pair.e_star * 0.99 * a_max);
    sdem::NeckState state{u - x0, 0.99 * a_max};  // steady flow
    std::vector<double> fm;
    sdem::NeckStep last;
    int switch_step = -1;
    for (int n = 0; n < 200 && switch_step < 0; ++n) {
        u += v * dt;
        last = sdem::advance_neck(cfg, pair, u, dt, state);
        fm.push_back(last.force.maxwell);
        if (last.equilibrium) {
            switch_step = n;
        } else {
            EXPECT_GT(last.force.sintering, 0.0);
            EXPECT_LT(last.state.neck_radius, a_max);
        }
        state = last.state;
    }
    ASSERT_GT(switch_step, 5);
    EXPECT_EQ(state.neck_radius, a_max);
    EXPECT_EQ(last.force.sintering, 0.0);
    EXPECT_EQ(last.force.total, last.force.maxwell);
    // No jump in F_M at the switch: its increment there is like its neighbours'.
    const std::size_t k = fm.size() - 1;
    const double typical = std::abs(fm[k - 1] - fm[k - 2]);
    EXPECT_LT(std::abs(fm[k] - fm[k - 1]), 2.0 * typical + 1e-6 * fm[k]);
    // The call after the switch, at the same overlap, returns the same force exactly.
    const auto again = sdem::advance_neck(cfg, pair, u, dt, state);
    EXPECT_TRUE(again.equilibrium);
    EXPECT_EQ(again.force.maxwell, last.force.maxwell);
    EXPECT_EQ(again.state.viscous_overlap, state.viscous_overlap);
    // Afterwards: u_v frozen, Hertz on u − u_v, in compression and in tension.
    const double uv = state.viscous_overlap;
    for (double du : {1e-7, 0.0, -1e-7, -3e-7, -1e-6}) {
        const auto s = sdem::advance_neck(cfg, pair, u + du, dt, state);
        EXPECT_TRUE(s.equilibrium);
        EXPECT_EQ(s.state.viscous_overlap, uv);
        EXPECT_EQ(s.state.neck_radius, a_max);
        EXPECT_EQ(s.force.sintering, 0.0);
        EXPECT_EQ(s.force.maxwell,
                  sdem::neck_normal_spring(model, pair.e_star, kRStar, a_max, u + du - uv).force);
        if (model == sdem::NeckElasticity::Hertz) {
            EXPECT_EQ(s.force.maxwell, sdem::signed_hertz(pair.e_star, kRStar, u + du - uv));
        } else {
            EXPECT_NEAR(s.force.maxwell, 2.0 * pair.e_star * a_max * (u + du - uv),
                        1e-12 * 2.0 * pair.e_star * a_max * std::abs(u + du - uv));
        }
        EXPECT_EQ(s.viscous_rate, 0.0);
        state = s.state;
    }
}

TEST(SinteringNeck, AmaxStopsTheFlowWithAContinuousMaxwellForceHertz) {
    expect_amax_stops_the_flow_with_a_continuous_maxwell_force(sdem::NeckElasticity::Hertz);
}

TEST(SinteringNeck, AmaxStopsTheFlowWithAContinuousMaxwellForceDisc) {
    expect_amax_stops_the_flow_with_a_continuous_maxwell_force(sdem::NeckElasticity::Disc);
}

// Equilibrium is a state, not a comparison: a neck radius stored relative to r_i + r_j reads
// back one ulp below a_max for some radii, and a two-phase neck loses a / a_max in cooling. With
// the flag set neither reopens the flow; without it the same state takes a viscous step (the leak
// the flag closes).
TEST(SinteringNeck, EquilibriumIsKeptWhenTheRadiusReadsBackBelowAmax) {
    const auto cfg = nial_nial();
    const auto pair = sdem::make_neck_pair(cfg, e_star_nial(), 1673.15, kRStar, kRadius);
    const double a_max = sdem::max_neck_radius(cfg, kRadius);
    // The storage round trip of the engine, (a_max / rsum) rsum, misses a_max for some sums.
    int below = 0;
    for (int k = 0; k < 1000; ++k) {
        const double rsum = kRadius * (1.0 + 1e-3 * k);
        below += (a_max * (1.0 / rsum)) * rsum < a_max;
    }
    EXPECT_GT(below, 0);
    const double u = std::pow(a_max, 2.0) / (4.0 * kRStar) - 1e-9;  // a(u) below a_max, loaded
    for (const double a : {std::nextafter(a_max, 0.0), 0.996 * a_max}) {
        const sdem::NeckState kept{1e-7, a, true};
        const auto s = sdem::advance_neck(cfg, pair, u, 1.0, kept);
        EXPECT_TRUE(s.equilibrium);
        EXPECT_TRUE(s.state.equilibrium);
        EXPECT_EQ(s.state.viscous_overlap, kept.viscous_overlap);
        EXPECT_EQ(s.state.neck_radius, a);
        EXPECT_EQ(s.force.sintering, 0.0);
        EXPECT_EQ(s.viscous_rate, 0.0);
        EXPECT_EQ(s.viscosity, kInf);
        EXPECT_EQ(s.force.maxwell,
                  sdem::cohesive_bond_normal(pair.elasticity, pair.e_star, kRStar, a, u, kept.viscous_overlap)
                      .force);
        const sdem::NeckState compared{1e-7, a, false};  // equilibrium decided afresh from a >= a_max
        const auto leak = sdem::advance_neck(cfg, pair, u, 1.0, compared);
        EXPECT_FALSE(leak.equilibrium);
        EXPECT_GT(leak.state.viscous_overlap, kept.viscous_overlap);
        EXPECT_GT(leak.force.sintering, 0.0);
    }
    // The switching step sets the flag and a = a_max exactly.
    const auto enter = sdem::advance_neck(cfg, pair, 1.01 * std::pow(a_max, 2.0) / (4.0 * kRStar), 1.0,
                                          sdem::NeckState{1e-7, 0.9 * a_max, false});
    EXPECT_TRUE(enter.state.equilibrium);
    EXPECT_EQ(enter.state.neck_radius, a_max);
}

TEST(SinteringNeck, MixedPairHasNoDrivingForceAndItsOwnAmax) {
    const auto cfg = nial_alumina();
    const double e_star = sdem::effective_young_modulus(183e9, 0.34, 404e9, 0.232);
    EXPECT_NEAR(e_star, 139.4e9, 0.05e9);  // docs/sintering-model.md A.1
    const auto s = sdem::advance_neck(cfg, e_star, 1673.15, kRStar, kRadius, 3e-8, 1e-2, {1e-8, 0.0});
    EXPECT_EQ(s.force.sintering, 0.0);
    EXPECT_EQ(s.force.total, s.force.maxwell);
    EXPECT_GT(s.force.maxwell, 0.0);
    EXPECT_NEAR(sdem::max_neck_radius(cfg, kRadius), kRadius * std::sin(67.5 * kPi / 180.0), 1e-20);
}

TEST(SinteringNeck, ColdNeckIsFrozen) {
    const auto cfg = with_elasticity(nial_nial(), sdem::NeckElasticity::Hertz);
    const sdem::NeckState st{1e-8, 0.2 * kRadius};
    // D_eff = 0 at T = 0: η infinite, u_v exactly frozen.
    const auto frozen = sdem::advance_neck(cfg, e_star_nial(), 0.0, kRStar, kRadius, 3e-8, 1e3, st);
    EXPECT_EQ(frozen.state.viscous_overlap, 1e-8);
    EXPECT_EQ(frozen.force.maxwell, sdem::signed_hertz(e_star_nial(), kRStar, 3e-8 - 1e-8));
    // Room temperature: finite but negligible flow over a long step.
    const auto cold = sdem::advance_neck(cfg, e_star_nial(), 293.0, kRStar, kRadius, 3e-8, 1e3, st);
    EXPECT_GE(cold.state.viscous_overlap, 1e-8);
    EXPECT_LT(cold.state.viscous_overlap - 1e-8, 1e-30);
}

// --- Activation above the onset ---------------------------------------------------------------

// s(T) = smoothstep((T − T_on)/ΔT): 0 up to the onset, 1/2 halfway, 1 from T_on + ΔT, slope 0 at
// both ends (numerically: the difference quotient over 1e-4 ΔT is below 1e-3 / ΔT there); ΔT = 0
// switches at the onset. F_sint scales with s, η with 1/s through the D the law is given.
TEST(SinteringActivation, SmoothstepAboveTheOnsetScalesTheDrivingForce) {
    auto cfg = nial_nial();
    cfg.onset_temperature = 1273.0;
    cfg.activation_range = 50.0;
    EXPECT_EQ(sdem::activation_fraction(cfg, 1000.0), 0.0);
    EXPECT_EQ(sdem::activation_fraction(cfg, 1273.0), 0.0);
    EXPECT_DOUBLE_EQ(sdem::activation_fraction(cfg, 1298.0), 0.5);
    EXPECT_DOUBLE_EQ(sdem::activation_fraction(cfg, 1283.0), 0.2 * 0.2 * (3.0 - 0.4));
    EXPECT_EQ(sdem::activation_fraction(cfg, 1323.0), 1.0);
    EXPECT_EQ(sdem::activation_fraction(cfg, 1673.0), 1.0);
    const double h = 5e-3;
    EXPECT_LT(sdem::activation_fraction(cfg, 1273.0 + h) / h, 1e-3 / 50.0);
    EXPECT_LT((1.0 - sdem::activation_fraction(cfg, 1323.0 - h)) / h, 1e-3 / 50.0);
    for (double t = 1273.0; t < 1323.0; t += 1.0)
        EXPECT_LE(sdem::activation_fraction(cfg, t), sdem::activation_fraction(cfg, t + 1.0));
    cfg.activation_range = 0.0;
    EXPECT_EQ(sdem::activation_fraction(cfg, 1273.0), 0.0);
    EXPECT_EQ(sdem::activation_fraction(cfg, 1273.001), 1.0);
    // The law at s = 0.3: F_sint and the viscosity of D = 0.3 D_eff.
    const double d = sdem::effective_diffusion(cfg, 1290.0);
    const auto full = sdem::make_neck_constants(cfg, d);
    const auto part = sdem::make_neck_constants(cfg, 0.3 * d, 0.3);
    EXPECT_DOUBLE_EQ(sdem::sintering_force(part, kRadius, 0.2 * kRadius),
                     0.3 * sdem::sintering_force(full, kRadius, 0.2 * kRadius));
    EXPECT_DOUBLE_EQ(sdem::neck_viscosity(part, 0.2 * kRadius),
                     sdem::neck_viscosity(full, 0.2 * kRadius) / 0.3);
    // At the onset (s = 0) a fresh neck is frozen and carries the Hertz force of the contact it
    // replaces, with either spring, and no driving force.
    const auto frozen = sdem::make_neck_constants(cfg, 0.0, 0.0);
    for (const auto model : {sdem::NeckElasticity::Hertz, sdem::NeckElasticity::Disc}) {
        cfg.neck_elasticity = model;
        const sdem::NeckPair pair = sdem::make_neck_pair(cfg, e_star_nial(), 1273.0, kRStar, kRadius);
        const auto s = sdem::advance_neck(frozen, pair, 3e-8, 0.1, sdem::NeckState{});
        const double hertz = sdem::signed_hertz(e_star_nial(), kRStar, 3e-8);
        EXPECT_NEAR(s.force.maxwell, hertz, 1e-12 * hertz);
        EXPECT_EQ(s.force.sintering, 0.0);
        EXPECT_EQ(s.viscosity, kInf);
    }
}

// --- Bond after sintering -------------------------------------------------------------------

TEST(SinteringBond, CohesiveBondIsHertzAboutTheFrozenViscousOverlap) {
    const double e = e_star_nial(), uv = 2e-7;
    for (double u : {3e-7, 2e-7, 1.5e-7, 0.0, -1e-7}) {  // tension for u < u_v, even apart
        const auto b = sdem::cohesive_bond_normal(e, kRStar, u, uv);
        const double x = u - uv;
        const double exact =
            (x < 0 ? -1.0 : 1.0) * 4.0 / 3.0 * e * std::sqrt(kRStar) * std::pow(std::abs(x), 1.5);
        EXPECT_NEAR(b.force, exact, 1e-14 * std::abs(exact)) << u;
        EXPECT_EQ(b.force, sdem::signed_hertz(e, kRStar, x));
        EXPECT_EQ(b.stiffness, 2.0 * e * std::sqrt(kRStar * std::abs(x)));
        if (u < uv) {
            EXPECT_LT(b.force, 0.0);
        }
    }
    EXPECT_EQ(sdem::cohesive_bond_normal(e, kRStar, uv, uv).force, 0.0);
}

// --- One elastic neck (docs/sintering.md) ------------------------------------------------------

constexpr sdem::NeckElasticity kModels[] = {sdem::NeckElasticity::Hertz, sdem::NeckElasticity::Disc};

TEST(NeckElasticity, DiscSpringsAreTheRigidPunchOnAHalfSpace) {
    // A rigid partner (E = inf) leaves one half-space: Boussinesq's punch P = 2 a E/(1 − ν^2) δ and
    // Mindlin's no-slip Q = 8 G a/(2 − ν) δ (Johnson, Contact Mechanics, 1985, ch. 3).
    const double e = 183e9, nu = 0.34, g = e / (2.0 * (1.0 + nu)), a = 1.3e-6;
    const double es = sdem::effective_young_modulus(e, nu, kInf, 0.3),
                 gs = sdem::effective_shear_modulus(e, nu, kInf, 0.3);
    const auto n = sdem::neck_normal_spring(sdem::NeckElasticity::Disc, es, kRStar, a, 2e-9);
    EXPECT_NEAR(n.stiffness, 2.0 * a * e / (1.0 - nu * nu), 1e-12 * n.stiffness);
    EXPECT_NEAR(n.force, n.stiffness * 2e-9, 1e-15 * n.force);
    const double kt = sdem::neck_tangential_stiffness(sdem::NeckElasticity::Disc, gs, kRStar, a, 2e-9);
    EXPECT_NEAR(kt, 8.0 * g * a / (2.0 - nu), 1e-12 * kt);
    EXPECT_EQ(kt, sdem::bonded_tangential_stiffness(gs, a));
    // Tension: the same spring.
    EXPECT_EQ(sdem::neck_normal_spring(sdem::NeckElasticity::Disc, es, kRStar, a, -2e-9).force, -n.force);
}

TEST(NeckElasticity, StiffnessRatioIsTheClosedFormOfEitherModel) {
    // k_t/k_n = 4 G*/E* for both models, whatever a and x: for like materials
    // 4 G*/E* = 2 (1 − ν)/(2 − ν) (0.795 for NiAl, 0.869 for Al2O3); for the mixed pair the
    // ratio of the composite moduli.
    struct Pair {
        double e1, nu1, e2, nu2, like;  // like: the closed form 2(1 − ν)/(2 − ν), or 0
    };
    const Pair pairs[] = {{183e9, 0.34, 183e9, 0.34, 2.0 * 0.66 / 1.66},
                          {404e9, 0.232, 404e9, 0.232, 2.0 * 0.768 / 1.768},
                          {183e9, 0.34, 404e9, 0.232, 0.0}};
    for (const Pair& c : pairs) {
        const double es = sdem::effective_young_modulus(c.e1, c.nu1, c.e2, c.nu2);
        const double gs = sdem::effective_shear_modulus(c.e1, c.nu1, c.e2, c.nu2);
        const double g1 = c.e1 / (2 * (1 + c.nu1)), g2 = c.e2 / (2 * (1 + c.nu2));
        const double closed = 4.0 / ((2 - c.nu1) / g1 + (2 - c.nu2) / g2) *
                              ((1 - c.nu1 * c.nu1) / c.e1 + (1 - c.nu2 * c.nu2) / c.e2);
        if (c.like > 0.0) {
            EXPECT_NEAR(closed, c.like, 1e-14);
        }
        for (const auto model : kModels)
            for (double x : {1e-9, -3e-8, 2e-7})
                for (double a : {0.05 * kRadius, 0.9 * kRadius}) {
                    const double kn = sdem::neck_normal_spring(model, es, kRStar, a, x).stiffness;
                    const double kt = sdem::neck_tangential_stiffness(model, gs, kRStar, a, x);
                    EXPECT_NEAR(kt / kn, closed, 1e-14) << int(model) << " " << x << " " << a;
                }
    }
    // The Hertz springs are those of the Hertz contact of radius sqrt(R* |x|), not of the neck.
    const double es = e_star_nial();
    EXPECT_EQ(sdem::neck_normal_spring(sdem::NeckElasticity::Hertz, es, kRStar, 1e-6, 4e-9).stiffness,
              sdem::signed_hertz_stiffness(es, kRStar, 4e-9));
    EXPECT_EQ(sdem::neck_normal_spring(sdem::NeckElasticity::Hertz, es, kRStar, 1e-6, -4e-9).force,
              sdem::signed_hertz(es, kRStar, -4e-9));
}

// Work done on a bond along a path t in [0, 1] -> (u, s) (overlap, tangential displacement of j
// relative to i), by the trapezoidal rule on n steps; the shear spring is the engine's incremental
// law with v_t dt = ds.
struct PathWork {
    double normal = 0.0, shear = 0.0;
    double normal_end = 0.0;
    sdem::Vec3 shear_force{};
};
template <class Path>
PathWork work_along(sdem::NeckElasticity model, double a, double uv, int n, Path&& path) {
    const double es = e_star_nial(), gs = sdem::effective_shear_modulus(183e9, 0.34, 183e9, 0.34);
    PathWork w;
    auto [u0, s0] = path(0.0);
    double f_old = sdem::cohesive_bond_normal(model, es, kRStar, a, u0, uv).force;
    for (int k = 1; k <= n; ++k) {
        const auto [u1, s1] = path(double(k) / n);
        const double f_new = sdem::cohesive_bond_normal(model, es, kRStar, a, u1, uv).force;
        // u > 0 approaching and F > 0 repulsive: the work done on the bond is F du.
        w.normal += 0.5 * (f_old + f_new) * (u1 - u0);
        const double kt = sdem::neck_tangential_stiffness(model, gs, kRStar, a, u1 - uv);
        const sdem::Vec3 f_t_old = w.shear_force;
        const sdem::Vec3 ds = s1 - s0;
        sdem::bonded_tangential_force(kt, ds, 1.0, w.shear_force);
        // The history is the force on i along the motion of j: the bond resists ds with −F_t on j.
        w.shear += 0.5 * sdem::dot(f_t_old + w.shear_force, ds);
        f_old = f_new;
        u0 = u1;
        s0 = s1;
    }
    w.normal_end = f_old;
    return w;
}

TEST(NeckElasticity, ElasticEnergyIsTheWorkOfTheBondForce) {
    const double es = e_star_nial(), a = 0.4 * kRadius, uv = 3e-8, amp = 2e-9;
    const double gs = sdem::effective_shear_modulus(183e9, 0.34, 183e9, 0.34);
    for (const auto model : kModels) {
        // Open path from the stress-free bond to x = amp and s = (amp, −amp/2, 0): the work done is
        // the energy at the end.
        const int n = 4000;
        const PathWork open = work_along(model, a, uv, n, [&](double t) {
            return std::pair{uv + amp * t, sdem::Vec3{amp * t, -0.5 * amp * t, 0.0}};
        });
        const double e_n = sdem::neck_normal_energy(model, es, kRStar, a, amp);
        const double kt = sdem::neck_tangential_stiffness(model, gs, kRStar, a, amp);
        // Disc: linear, so the trapezoids are exact; Hertz: O(1/n^2) of the x^{5/2} integral.
        const double tol = model == sdem::NeckElasticity::Disc ? 1e-12 : 1e-6;
        EXPECT_NEAR(open.normal, e_n, tol * e_n) << int(model);
        if (model == sdem::NeckElasticity::Disc) {
            // A constant shear spring: F_t = k_t s and the work is |F_t|^2/(2 k_t) = k_t |s|^2/2.
            EXPECT_NEAR(open.shear, sdem::shear_spring_energy(kt, open.shear_force), 1e-12 * open.shear);
            EXPECT_NEAR(open.shear, 0.5 * kt * 1.25 * amp * amp, 1e-12 * open.shear);
        }
        // Closed path through tension and compression (x: 0 → −amp → +amp → 0) while s goes round a
        // circle: it ends where it began, with no net work and no force left.
        const PathWork loop = work_along(model, a, uv, n, [&](double t) {
            const double ph = 2.0 * kPi * t;
            return std::pair{uv - amp * std::sin(ph),
                             sdem::Vec3{amp * (1.0 - std::cos(ph)), amp * std::sin(ph), 0.0}};
        });
        EXPECT_NEAR(loop.normal, 0.0, 1e-9 * e_n) << int(model);
        EXPECT_NEAR(loop.normal_end, 0.0, 1e-12 * es * a * amp) << int(model);
        if (model == sdem::NeckElasticity::Disc) {
            EXPECT_NEAR(loop.shear, 0.0, 1e-9 * e_n);
            EXPECT_LT(sdem::norm(loop.shear_force), 1e-12 * kt * amp);
        }
    }
    // The Hertz energy is 2/5 F x = 8/15 E* sqrt(R*) |x|^{5/2}, the disc's E* a x^2.
    const double h = 8.0 / 15.0 * es * std::sqrt(kRStar) * std::pow(amp, 2.5);
    EXPECT_NEAR(sdem::neck_normal_energy(sdem::NeckElasticity::Hertz, es, kRStar, a, -amp), h, 1e-12 * h);
    EXPECT_NEAR(sdem::neck_normal_energy(sdem::NeckElasticity::Disc, es, kRStar, a, -amp), es * a * amp * amp,
                1e-15 * es * a * amp * amp);
}

TEST(NeckElasticity, LinearMaxwellStepIsBackwardEulerOfTheSpringDashpotSeries) {
    // Constant u: the elastic part decays as x^{n+1} = x^n c/(k + c), c = η/dt, and the residual
    // k x^{n+1} − η (u_v^{n+1} − u_v^n)/dt of the implicit equation vanishes.
    const double k = 2.0 * e_star_nial() * 0.3 * kRadius, eta = 5e4, dt = 0.01, u = 4e-8;
    double uv = 1e-8;
    double x = u - uv;
    for (int n = 0; n < 20; ++n) {
        const auto s = sdem::maxwell_backward_euler_linear(k, eta, u, uv, dt);
        const double c = eta / dt;
        EXPECT_NEAR(u - s.viscous_overlap, x * c / (k + c), 1e-9 * x);
        EXPECT_NEAR(s.force - eta * (s.viscous_overlap - uv) / dt, 0.0, 1e-6 * k * x);
        EXPECT_NEAR(s.viscous_rate, s.force / eta, 1e-15 * std::abs(s.viscous_rate));
        EXPECT_EQ(s.stiffness, k);
        EXPECT_NEAR(s.algorithmic_stiffness, k * c / (k + c), 1e-12 * k);
        x = u - s.viscous_overlap;
        uv = s.viscous_overlap;
    }
    // Frozen (η = inf): u_v kept to the bit; no resistance (η = 0): all viscous, no force.
    const auto frozen = sdem::maxwell_backward_euler_linear(k, kInf, u, 1e-8, dt);
    EXPECT_EQ(frozen.viscous_overlap, 1e-8);
    EXPECT_EQ(frozen.force, k * (u - 1e-8));
    const auto free = sdem::maxwell_backward_euler_linear(k, 0.0, u, 1e-8, dt);
    EXPECT_EQ(free.viscous_overlap, u);
    EXPECT_EQ(free.force, 0.0);
}

TEST(NeckElasticity, FreshDiscNeckCarriesTheForceOfTheFrictionalContact) {
    // A virgin neck (a = 0 stored) at overlap u: with the dashpot frozen (T = 0) F_M is the Hertz
    // force F_H(u) of the frictional contact it replaces, with u_v = 2u/3 (a = sqrt(4 R* u)).
    const auto cfg = with_elasticity(nial_nial(), sdem::NeckElasticity::Disc);
    for (double u : {1e-9, 3e-8, 2e-7}) {
        const auto s = sdem::advance_neck(cfg, e_star_nial(), 0.0, kRStar, kRadius, u, 1e-3, {});
        const double fh = sdem::signed_hertz(e_star_nial(), kRStar, u);
        EXPECT_NEAR(s.force.maxwell, fh, 1e-12 * fh) << u;
        EXPECT_NEAR(s.state.viscous_overlap, 2.0 * u / 3.0, 1e-14 * u);
        EXPECT_EQ(s.state.neck_radius, std::sqrt(4.0 * kRStar * u));
    }
    // The Hertz model starts at u_v = 0, with the same force.
    const auto h = sdem::advance_neck(with_elasticity(nial_nial(), sdem::NeckElasticity::Hertz),
                                      e_star_nial(), 0.0, kRStar, kRadius, 3e-8, 1e-3, {});
    EXPECT_EQ(h.force.maxwell, sdem::signed_hertz(e_star_nial(), kRStar, 3e-8));
    EXPECT_EQ(h.state.viscous_overlap, 0.0);
}

// --- Tangential laws ------------------------------------------------------------------------

TEST(SinteringTangential, ViscousShearLaw) {
    // c_t = η_t π a^2 (2R*)^2 / (8 D): a = 1 µm, R* = 2.5 µm, D = 1e-29, η_t = 0.01
    //     = 0.01 π 1e-12 * 2.5e-11 / 8e-29 = 9.817477e3 N s/m.
    const double c =
        sdem::viscous_tangential_coefficient(sdem::kDefaultTangentialViscosityRatio, 1e-6, kRStar, 1e-29);
    EXPECT_NEAR(c, 0.01 * kPi * 1e-12 * 2.5e-11 / 8e-29, 1e-12 * c);
    EXPECT_NEAR(c, 9.817477e3, 1e-3);
    const sdem::Vec3 v{1e-9, -2e-9, 0.0};
    const auto f = sdem::viscous_tangential_force(0.01, 1e-6, kRStar, 1e-29, v);
    // Along v_t: i is dragged along by j.
    EXPECT_DOUBLE_EQ(f.x, c * 1e-9);
    EXPECT_DOUBLE_EQ(f.y, -c * 2e-9);
    EXPECT_EQ(f.z, 0.0);
    EXPECT_EQ(sdem::viscous_tangential_coefficient(0.01, 1e-6, kRStar, 0.0), kInf);
}

TEST(SinteringTangential, BondedSpringIsIncrementalWithoutSlip) {
    const double g_star = 20e9, a = 1e-6;
    EXPECT_EQ(sdem::bonded_tangential_stiffness(g_star, a), 8.0 * g_star * a);
    sdem::Vec3 history{};
    const sdem::Vec3 v{0.0, 3e-6, 0.0};
    for (int n = 0; n < 10; ++n) sdem::bonded_tangential_force(g_star, a, v, 1e-3, history);
    // F = k_t Σ v dt = 1.6e5 * 3e-8 = 4.8e-3 N, with no Coulomb cap however large.
    EXPECT_NEAR(history.y, 1.6e5 * 3e-8, 1e-15);
    const auto f = sdem::bonded_tangential_force(g_star, a, -1.0 * v, 1e-2, history);
    EXPECT_NEAR(f.y, 0.0, 1e-15);
    EXPECT_EQ(f.x, 0.0);
}

}  // namespace
