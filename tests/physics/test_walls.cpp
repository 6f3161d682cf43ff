// Moving cylinders through the engine: a prescribed radial velocity, thermal expansion of the die
// on top of it, and the radial pressure servo (an isostatic preload presses the die this way).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sinterdem/core/constants.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "support/rig.hpp"

namespace {

using sdem::Vec3;

constexpr double kR = 1e-4;  // particle radius [m]

// One NiAl particle on the axis of a die of radius r_die (no contact: only the wall moves).
sdem::Case lone_particle_in_die(double r_die) {
    sdem::Case c = rig::base_case();
    c.materials.push_back(rig::material("NiAl", 5910.0, 183e9, 0.34));
    c.materials.push_back(rig::rigid_material("steel"));
    c.interactions.push_back(rig::damping_ratio("NiAl", "NiAl", 0.3));
    c.interactions.push_back(rig::damping_ratio("NiAl", "steel", 0.3));
    c.particles.records.push_back(rig::particle(1, "NiAl", {0, 0, 0}, kR));
    c.walls.push_back(rig::cylinder("die", "steel", {0, 0, -kR}, {0, 0, 1}, r_die));
    return c;
}

const sdem::Wall& die(const sdem::Simulation& sim) {
    return sim.walls().at(0);
}

TEST(MovingDie, RadialVelocityMovesTheRadiusAtConstantTemperature) {
    rig::ThreadScope one(1);
    const double r0 = 3.0 * kR, v = -1e-3;  // m/s, closing
    sdem::Case c = lone_particle_in_die(r0);
    sdem::WallControl closing;
    closing.mode = sdem::WallControl::Mode::Velocity;
    closing.radial_velocity = v;
    c.stages[0].walls["die"] = closing;
    sdem::Simulation sim(c);
    const double dt = 1e-3;
    rig::run_for(sim, 0.1, dt);
    EXPECT_NEAR(die(sim).radius, r0 + v * sim.time(), 1e-12 * r0);
    EXPECT_LT(die(sim).radius, r0 - 0.9e-4);
}

TEST(MovingDie, ThermalExpansionActsOnTheMovedRadius) {
    rig::ThreadScope one(1);
    const double r0 = 3.0 * kR, v = -1e-3, alpha = 10.7e-6;
    sdem::Case c = lone_particle_in_die(r0);
    c.walls[0].thermal_expansion = alpha;
    c.stages[0] = rig::stage("heating", 0.1);
    c.stages[0].temperature_end = 1293.0;  // 1000 K of heating over the stage
    sdem::WallControl closing;
    closing.mode = sdem::WallControl::Mode::Velocity;
    closing.radial_velocity = v;
    c.stages[0].walls["die"] = closing;
    sdem::Simulation sim(c);
    rig::run_for(sim, 0.05, 1e-3);
    const double t = sim.time();
    const double temperature = 293.0 + 1000.0 * t / 0.1;
    EXPECT_NEAR(sim.temperature(), temperature, 1e-9);
    EXPECT_NEAR(die(sim).radius, (r0 + v * t) * (1.0 + alpha * (temperature - 293.0)), 1e-12 * r0);
}

// A central sphere and a ring of six around it in one plane: the pressure-controlled die closes
// on the ring until its normal force is the target pressure times its lateral area over the
// specimen height (2 pi R_die 2 r). In equilibrium every ring particle carries the same radial
// force, so the die pressure must reach the target exactly, whatever the packing's stiffness.
TEST(MovingDie, RadialPressureServoReachesTheTarget) {
    rig::ThreadScope one(1);
    sdem::Case c = rig::base_case();
    c.materials.push_back(rig::material("NiAl", 5910.0, 183e9, 0.34));
    c.materials.push_back(rig::rigid_material("steel"));
    c.interactions.push_back(rig::damping_ratio("NiAl", "NiAl", 0.7));
    c.interactions.push_back(rig::damping_ratio("NiAl", "steel", 0.7));
    c.simulation.mass_scaling = 1.0;
    c.particles.records.push_back(rig::particle(0, "NiAl", {0, 0, 0}, kR));
    for (int k = 0; k < 6; ++k) {
        const double phi = sdem::kPi * k / 3.0;
        c.particles.records.push_back(
            rig::particle(k + 1, "NiAl", {2.0 * kR * std::cos(phi), 2.0 * kR * std::sin(phi), 0}, kR));
    }
    const double r_die = 3.02 * kR;  // a 2 % gap: the servo must first close it
    c.walls.push_back(rig::cylinder("die", "steel", {0, 0, -kR}, {0, 0, 1}, r_die));
    const double p = 20e6;
    sdem::WallControl pressure;
    pressure.mode = sdem::WallControl::Mode::Pressure;
    pressure.pressure_start = pressure.pressure_end = p;
    c.stages[0].walls["die"] = pressure;
    sdem::Simulation sim(c);
    const double dt = sim.critical_time_step();
    rig::run_for(sim, 40000 * dt, dt);
    const sdem::Wall& w = die(sim);
    const double area = 2.0 * sdem::kPi * w.radius * 2.0 * kR;
    EXPECT_NEAR(sim.wall_pressure_area(w), area, 1e-9 * area);
    EXPECT_EQ(w.contacts, 6);
    EXPECT_NEAR(w.normal_force / (p * area), 1.0, 1e-3);
    EXPECT_LT(w.radius, 3.0 * kR);  // it closed the gap and pressed the ring in
}

// ramp_time: the target pressure ramps over the first ramp_time seconds, then holds its end value.
TEST(MovingDie, PressureRampOverPartOfTheStageThenHold) {
    rig::ThreadScope one(1);
    sdem::Case c = lone_particle_in_die(30.0 * kR);  // the servo closes in, but never reaches it
    // Masses scaled so that 1 ms steps are stable and the servo's speed cap (set by the contact
    // dynamics, 1e-3 radii per servo time) keeps the die far from the particle.
    c.simulation.mass_scaling = 1e12;
    c.stages[0] = rig::stage("press", 10.0);
    sdem::WallControl pressure;
    pressure.mode = sdem::WallControl::Mode::Pressure;
    pressure.pressure_start = 0.0;
    pressure.pressure_end = 30e6;
    pressure.ramp_time = 4.0;
    c.stages[0].walls["die"] = pressure;
    sdem::Simulation sim(c);
    rig::run_for(sim, 2.0, 1e-3);
    EXPECT_NEAR(sim.wall_pressure_target(die(sim)), 30e6 * sim.time() / 4.0, 1e-6);
    rig::run_for(sim, 4.0, 1e-3);
    EXPECT_GT(sim.time(), 4.0);
    EXPECT_EQ(sim.wall_pressure_target(die(sim)), 30e6);
}

// The diagnostic of inertia in a creeping packing: velocities that are an affine field (a mean
// velocity plus a velocity gradient times the position) carry no fluctuating kinetic energy; a
// velocity that is not affine does, exactly its own kinetic energy about the affine fit.
TEST(Diagnostics, AffineFlowHasNoFluctuatingKineticEnergy) {
    rig::ThreadScope one(1);
    sdem::Case c = rig::base_case();
    c.materials.push_back(rig::material("NiAl", 5910.0, 183e9, 0.34));
    c.interactions.push_back(rig::damping_ratio("NiAl", "NiAl", 0.3));
    const Vec3 v0{1e-3, -2e-3, 5e-4};
    const double rate = 0.05;  // 1/s: uniaxial compression along z with radial expansion
    int id = 0;
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
            for (int k = 0; k < 4; ++k) {
                const Vec3 x{3.0 * kR * a, 3.0 * kR * b, 3.0 * kR * k};  // apart: no contacts
                const Vec3 v = v0 + Vec3{0.5 * rate * x.x, 0.5 * rate * x.y, -rate * x.z};
                c.particles.records.push_back(rig::particle(id++, "NiAl", x, kR, v));
            }
    {
        sdem::Simulation sim(c);
        EXPECT_GT(sim.kinetic_energy(), 0.0);
        EXPECT_LT(sim.fluctuating_kinetic_energy(), 1e-12 * sim.kinetic_energy());
    }
    // One particle moves off the field by w: the fluctuation is that of a single outlier in a
    // least-squares fit, between (1 - 1/n - leverage) and 1 times m w^2 / 2.
    const Vec3 w{0, 0, 1e-4};
    c.particles.records[5].velocity += w;
    sdem::Simulation sim(c);
    const double m = rig::sphere_mass(5910.0, kR);
    const double e = sim.fluctuating_kinetic_energy() / (0.5 * m * sdem::norm2(w));
    EXPECT_LE(e, 1.0 + 1e-9);
    EXPECT_GT(e, 0.8);
}

// One sphere between a fixed floor and a pressure-controlled punch, stepped far below its critical
// step, so that the contact dampers answer the punch's motion within a step tens of times more
// than the springs (C / (K dt) > 20, as in a quasi-static run with scaled masses). The servo must
// hold the force at the target without losing the contact (a servo that counts only the springs
// chatters here: contact lost and regained every other step), and must follow the sphere while it
// contracts in cooling, where only the integral part carries the punch's speed.
TEST(PressureServo, HoldsTheForceOnAHeavilyDampedContactAndFollowsAContraction) {
    rig::ThreadScope one(1);
    const double force = 0.1, area = 1e-8;  // N, m^2: the punch presses with force / area
    sdem::Case c = rig::base_case();
    sdem::MaterialConfig nial = rig::material("NiAl", 5910.0, 183e9, 0.34);
    nial.thermal_expansion = 11.5e-6;
    c.materials.push_back(nial);
    c.materials.push_back(rig::rigid_material("steel"));
    c.interactions.push_back(rig::damping_ratio("NiAl", "NiAl", 0.3));
    c.interactions.push_back(rig::damping_ratio("NiAl", "steel", 0.3));
    c.particles.records.push_back(rig::particle(1, "NiAl", {0, 0, kR}, kR));
    c.walls.push_back(rig::plane("floor", "steel", {0, 0, 0}, {0, 0, 1}));
    sdem::WallConfig punch = rig::plane("punch", "steel", {0, 0, 2.0 * kR + 1e-8}, {0, 0, -1});
    punch.area = area;
    c.walls.push_back(punch);
    sdem::WallControl pressure;
    pressure.mode = sdem::WallControl::Mode::Pressure;
    pressure.pressure_start = pressure.pressure_end = force / area;
    const double dt = 1.5e-9;  // ~ sqrt(m / k) / 100 at the target force
    c.stages[0] = rig::stage("hold", 30000 * dt);
    c.stages[0].walls["punch"] = pressure;
    sdem::StageConfig cooling = rig::stage("cooling", 30000 * dt, 393.0);
    cooling.temperature_end = 293.0;  // the sphere shrinks by 1.15e-7 m in radius, its overlap
    cooling.walls["punch"] = pressure;
    c.stages.push_back(cooling);
    c.stages[0].temperature_start = c.stages[0].temperature_end = 393.0;
    sdem::Simulation sim(c);
    const sdem::Wall& w = sim.walls().at(1);

    rig::run_for(sim, 15000 * dt, dt);  // close in and settle
    ASSERT_GT(w.contacts, 0);
    const double rho = w.damping / (w.stiffness * dt);
    EXPECT_GT(rho, 20.0) << "the dampers must dominate the one-step response for this test to mean anything";
    double lo = 1e9, hi = -1e9;
    int lost = 0;
    const auto record = [&](const sdem::Simulation&) {
        lo = std::min(lo, w.normal_force / force);
        hi = std::max(hi, w.normal_force / force);
        lost += w.contacts == 0;
    };
    rig::run_for(sim, 15000 * dt, dt, record);  // rest of the hold
    std::printf("    rho %.1f; hold: force / target in [%.6f, %.6f], contact lost %d times\n", rho, lo, hi,
                lost);
    EXPECT_EQ(lost, 0);
    EXPECT_GT(lo, 0.999);
    EXPECT_LT(hi, 1.001);

    sim.begin_stage(1, sim.time());
    rig::run_for(sim, 5000 * dt, dt);  // the integral takes up the contraction rate
    lo = 1e9, hi = -1e9, lost = 0;
    rig::run_for(sim, 25000 * dt, dt, record);
    std::printf("    cooling: force / target in [%.6f, %.6f], contact lost %d times, punch speed %.3g m/s\n",
                lo, hi, lost, -w.velocity.z);
    EXPECT_EQ(lost, 0);
    EXPECT_GT(lo, 0.99);
    EXPECT_LT(hi, 1.01);
    // The punch follows the top of the sphere, which comes down by twice the shrinkage rate.
    const double rate = 2.0 * kR * 11.5e-6 * 100.0 / (30000 * dt);
    EXPECT_NEAR(-w.velocity.z, rate, 0.02 * rate);
}

}  // namespace
