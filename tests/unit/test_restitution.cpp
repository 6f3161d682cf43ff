// Restitution calibration of the Hertz + u^{1/4} dashpot normal law (contact/restitution.hpp).
// The library uses a closed form; these tests check it against direct integrations of the
// equation of motion, dimensionless (RK4) and dimensional (velocity Verlet).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "sinterdem/contact/restitution.hpp"
#include "sinterdem/core/constants.hpp"

namespace {

using sdem::damping_ratio_from_restitution;
using sdem::restitution_from_damping_ratio;

// --- Dimensionless impact s'' = -(s^{3/2} + a s^{1/4} s'), a = 2 zeta sqrt(3/2), s(0)=0, s'(0)=1.
// With w = s^{1/4} and a new time phi, d tau = w^3 d phi, the right-hand side is polynomial:
//     dw/dphi = v/4,   dv/dphi = -w^4 (w^5 + a v),
// so fixed-step RK4 keeps its fourth order even at s = 0, where s^{1/4} is singular in tau.
struct PhaseState {
    double w, v;
};

PhaseState phase_rhs(PhaseState y, double a) {
    const double w4 = y.w * y.w * y.w * y.w;
    return {0.25 * y.v, -w4 * (w4 * y.w + a * y.v)};
}

PhaseState rk4_step(PhaseState y, double h, double a) {
    const PhaseState k1 = phase_rhs(y, a);
    const PhaseState k2 = phase_rhs({y.w + 0.5 * h * k1.w, y.v + 0.5 * h * k1.v}, a);
    const PhaseState k3 = phase_rhs({y.w + 0.5 * h * k2.w, y.v + 0.5 * h * k2.v}, a);
    const PhaseState k4 = phase_rhs({y.w + h * k3.w, y.v + h * k3.v}, a);
    return {y.w + h / 6.0 * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w),
            y.v + h / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v)};
}

// Contact ends where the (unclipped) force changes sign, or at w = 0 without the clip; the event
// is located by bisecting the length of the last RK4 step, which keeps the fourth order.
double rk4_restitution(double zeta, double h0, bool clip) {
    const double a = 2.0 * zeta * std::sqrt(1.5);
    // Heavy damping shrinks the peak overlap ~ a^{-1/5}: scale the step with it.
    const double h = h0 * std::min(1.0, std::pow(1.25 / a, 0.2));
    const auto ended = [&](PhaseState y) {
        if (clip) return y.v < 0.0 && y.w * y.w * y.w * y.w * y.w + a * y.v <= 0.0;
        return y.w <= 0.0;
    };
    PhaseState y{0.0, 1.0};
    for (int step = 0; step < 10000000; ++step) {
        const PhaseState next = rk4_step(y, h, a);
        if (ended(next)) {
            double lo = 0.0, hi = h;
            for (int it = 0; it < 100; ++it) {
                const double mid = 0.5 * (lo + hi);
                (ended(rk4_step(y, mid, a)) ? hi : lo) = mid;
            }
            return -rk4_step(y, hi, a).v;
        }
        y = next;
    }
    return std::nan("");
}

// --- Dimensional binary impact of two spheres on a line, plain velocity Verlet.
struct Sphere {
    double radius, density, young, poisson;
    double mass() const { return density * 4.0 / 3.0 * sdem::kPi * radius * radius * radius; }
};

double verlet_restitution(const Sphere& p1, const Sphere& p2, double v0, double zeta) {
    const double m1 = p1.mass(), m2 = p2.mass();
    const double m_red = m1 * m2 / (m1 + m2);
    const double r_red = p1.radius * p2.radius / (p1.radius + p2.radius);
    const double e_red =
        1.0 / ((1.0 - p1.poisson * p1.poisson) / p1.young + (1.0 - p2.poisson * p2.poisson) / p2.young);
    const double k_hertz = 4.0 / 3.0 * e_red * std::sqrt(r_red);

    // Normal force on sphere 2 (pushed towards +x); u overlap, du = du/dt (> 0 approaching).
    const auto force = [&](double u, double du) {
        if (u <= 0.0) return 0.0;
        const double stiffness = 2.0 * e_red * std::sqrt(r_red * u);
        const double c_n = 2.0 * zeta * std::sqrt(m_red * stiffness);
        return std::max(0.0, k_hertz * u * std::sqrt(u) + c_n * du);
    };

    // Time step from the impact time scale T = (m*/(K v0^{1/2}))^{2/5}; contact lasts ~3 T.
    const double time_scale = std::pow(m_red / (k_hertz * std::sqrt(v0)), 0.4);
    const double dt = time_scale / 20000.0;

    // Sphere 1 at rest, sphere 2 approaching from the right; start a few steps before touching.
    double x1 = 0.0, v1 = 0.0;
    double x2 = p1.radius + p2.radius + 10.0 * v0 * dt, v2 = -v0;
    double f = 0.0;
    bool touched = false;
    for (long step = 0; step < 100000000L; ++step) {
        x1 += v1 * dt - 0.5 * f / m1 * dt * dt;
        x2 += v2 * dt + 0.5 * f / m2 * dt * dt;
        // The damping needs the new velocity; use the explicit predictor v + a dt.
        const double v1_pred = v1 - f / m1 * dt;
        const double v2_pred = v2 + f / m2 * dt;
        const double u = p1.radius + p2.radius - (x2 - x1);
        const double f_new = force(u, v1_pred - v2_pred);
        v1 -= 0.5 * (f + f_new) / m1 * dt;
        v2 += 0.5 * (f + f_new) / m2 * dt;
        f = f_new;
        if (u > 0.0) touched = true;
        if (touched && u <= 0.0) return (v2 - v1) / v0;
    }
    return std::nan("");
}

constexpr double kZetaSamples[] = {1e-6, 1e-3, 0.01, 0.05, 0.1, 0.2, 0.5, 0.9, 0.9128709291752769,
                                   0.92, 1.0,  2.0,  5.0,  20.0};

}  // namespace

TEST(Restitution, ElasticLimitIsExact) {
    EXPECT_EQ(restitution_from_damping_ratio(0.0), 1.0);
    EXPECT_EQ(damping_ratio_from_restitution(1.0), 0.0);
}

TEST(Restitution, RejectsOutOfRangeArguments) {
    EXPECT_THROW(restitution_from_damping_ratio(-0.1), std::invalid_argument);
    EXPECT_THROW(restitution_from_damping_ratio(std::nan("")), std::invalid_argument);
    EXPECT_THROW(damping_ratio_from_restitution(0.0), std::invalid_argument);
    EXPECT_THROW(damping_ratio_from_restitution(-0.5), std::invalid_argument);
    EXPECT_THROW(damping_ratio_from_restitution(1.0 + 1e-12), std::invalid_argument);
    EXPECT_THROW(damping_ratio_from_restitution(std::nan("")), std::invalid_argument);
}

TEST(Restitution, RoundTripFromRestitution) {
    for (int i = 1; i <= 100; ++i) {
        const double e = 0.01 * i;
        const double zeta = damping_ratio_from_restitution(e);
        EXPECT_GE(zeta, 0.0);
        EXPECT_NEAR(restitution_from_damping_ratio(zeta), e, 1e-12) << "e = " << e;
    }
    // Also far outside the everyday range.
    for (double e : {1e-300, 1e-12, 1e-6, 0.999999, 1.0 - 1e-12}) {
        const double zeta = damping_ratio_from_restitution(e);
        EXPECT_NEAR(restitution_from_damping_ratio(zeta) / e, 1.0, 1e-10) << "e = " << e;
    }
}

TEST(Restitution, MonotonicDecreasingInDampingRatio) {
    double previous = restitution_from_damping_ratio(0.0);
    for (int i = 1; i <= 5000; ++i) {
        const double zeta = 0.002 * i;  // through the b = 1 branch switch at zeta = 0.9129
        const double e = restitution_from_damping_ratio(zeta);
        EXPECT_LT(e, previous) << "zeta = " << zeta;
        EXPECT_GT(e, 0.0);
        previous = e;
    }
}

TEST(Restitution, TabulatedValues) {
    // The table quoted in restitution.hpp.
    EXPECT_NEAR(restitution_from_damping_ratio(0.05), 0.8467762577, 1e-10);
    EXPECT_NEAR(restitution_from_damping_ratio(0.1), 0.7246735458, 1e-10);
    EXPECT_NEAR(restitution_from_damping_ratio(0.2), 0.5454021501, 1e-10);
    EXPECT_NEAR(restitution_from_damping_ratio(0.5), 0.2731515266, 1e-10);
    EXPECT_NEAR(restitution_from_damping_ratio(1.0), 0.1195831087, 1e-10);
    // Critical point of the equivalent linear oscillator, b = 1: e = exp(-2).
    EXPECT_NEAR(restitution_from_damping_ratio(std::sqrt(5.0 / 6.0)), std::exp(-2.0), 1e-15);
}

TEST(Restitution, MatchesStepHalvedRk4OfDimensionlessOde) {
    for (double zeta : kZetaSamples) {
        const double coarse = rk4_restitution(zeta, 0.01, true);
        const double fine = rk4_restitution(zeta, 0.005, true);
        // Fourth order: halving the step changes e by far less than the tolerance.
        EXPECT_LT(std::abs(coarse - fine), 1e-9) << "zeta = " << zeta;
        EXPECT_NEAR(restitution_from_damping_ratio(zeta), fine, 1e-9) << "zeta = " << zeta;
    }
}

TEST(Restitution, AntypovElliottUnclippedLimit) {
    // Published exact result for the same spring-dashpot without the clip (attraction kept, contact
    // ends at u = 0): Antypov & Elliott, EPL 94 (2011) 50004, e = exp(-pi b / sqrt(1 - b^2)) with
    // b = sqrt(6/5) zeta < 1. Checks the integrator and the damping normalisation; the clip must
    // then make e larger.
    for (double zeta : {0.05, 0.1, 0.2, 0.5, 0.8}) {
        const double b = std::sqrt(1.2) * zeta;
        const double published = std::exp(-sdem::kPi * b / std::sqrt(1.0 - b * b));
        EXPECT_NEAR(rk4_restitution(zeta, 0.005, false), published, 1e-9) << "zeta = " << zeta;
        EXPECT_GT(restitution_from_damping_ratio(zeta), published + 1e-3) << "zeta = " << zeta;
    }
}

TEST(Restitution, DimensionalVerletIsVelocityAndMaterialIndependent) {
    // Steel spheres of 1 mm diameter at 0.1 m/s; unequal alumina spheres of 5 and 3 um at 3 m/s.
    const Sphere steel{0.5e-3, 7850.0, 210e9, 0.30};
    const Sphere alumina_a{2.5e-6, 3950.0, 380e9, 0.22};
    const Sphere alumina_b{1.5e-6, 3950.0, 380e9, 0.22};
    for (double e : {0.05, 0.3, 0.6, 0.9}) {
        const double zeta = damping_ratio_from_restitution(e);
        EXPECT_NEAR(verlet_restitution(steel, steel, 0.1, zeta), e, 1e-4) << "steel, e = " << e;
        EXPECT_NEAR(verlet_restitution(alumina_a, alumina_b, 3.0, zeta), e, 1e-4) << "alumina, e = " << e;
    }
}

TEST(Restitution, InverseIsFastEnoughForSetUp) {
    // Called once per material pair; the budget is 5 ms a call.
    const auto start = std::chrono::steady_clock::now();
    double sum = 0.0;
    constexpr int kCalls = 1000;
    for (int i = 0; i < kCalls; ++i) sum += damping_ratio_from_restitution(0.001 + 0.998 * i / kCalls);
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
    EXPECT_GT(sum, 0.0);
    EXPECT_LT(elapsed.count() / kCalls, 5e-3);
}
