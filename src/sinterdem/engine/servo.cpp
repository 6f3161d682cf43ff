// The pressure servo of the walls (Simulation::update_servos, docs/design.md, "Pressure servo"),
// the walls' pressure targets and areas, and holding the walls at a stage change.
#include "sinterdem/engine/simulation.hpp"

#include <algorithm>

#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/deterministic_sum.hpp"
#include "sinterdem/engine/servo.hpp"

namespace sdem {

void Simulation::hold_walls() {
    for (auto& w : walls_) {
        w.control = WallControl{};
        w.velocity = Vec3{};
        w.radial_velocity = 0.0;
        w.servo_integral = w.servo_stiffness = w.servo_damping = 0.0;
    }
}

double Simulation::wall_pressure_area(const Wall& w) const {
    if (w.is_plane()) {
        if (w.area > 0.0) return w.area;
        for (const auto& c : walls_)
            if (!c.is_plane()) return kPi * c.radius * c.radius;
        return 0.0;
    }
    double lo = 0.0, hi = 0.0;
    axial_extent(w.normal, lo, hi);
    return 2.0 * kPi * w.radius * std::max(hi - lo, 0.0);
}

double Simulation::wall_pressure_target(const Wall& w) const {
    if (w.control.mode != WallControl::Mode::Pressure) return 0.0;
    const double f = w.control.ramp_time ? std::clamp((time_ - stage_t0_) / *w.control.ramp_time, 0.0, 1.0)
                                         : stage_fraction();
    return w.control.pressure_start + (w.control.pressure_end - w.control.pressure_start) * f;
}

void Simulation::update_servos(double dt) {
    double mean_r = 0.0;
    for (auto& w : walls_) {
        if (w.control.mode != WallControl::Mode::Pressure) continue;
        if (mean_r == 0.0) {
            mean_r = deterministic_sum<double>(p_.size(), [&](std::size_t i) { return p_.radius[i]; }) /
                     std::max<double>(1.0, static_cast<double>(p_.size()));
        }
        const double tau = servo_time_;
        const double target = wall_pressure_target(w) * wall_pressure_area(w);
        const double error = target - w.normal_force;
        const double max_speed = kServoMaxStep * mean_r / tau;
        // A wall that lost its contacts keeps what it last saw: closing the gap at full speed would
        // hit a stiff (bonded) packing far too hard.
        if (w.stiffness > 0.0) {
            w.servo_stiffness = w.stiffness;
            w.servo_damping = w.damping;
        }
        // Without contacts there is no creep to follow: a kept integral would carry the wall away.
        if (w.contacts == 0) w.servo_integral = 0.0;
        double speed = 0.0;
        if (w.servo_stiffness > 0.0) {
            const double rho = w.servo_damping / (w.servo_stiffness * tau);
            const double beta = std::min(kServoIntegralGain * (1.0 + rho), kServoIntegralMax);
            w.servo_integral =
                std::clamp(w.servo_integral + beta * error * dt / (w.servo_stiffness * tau * tau), -max_speed,
                           max_speed);
            // Out of contact no damper acts: the wall closes in on the springs' estimate alone.
            const double springs = w.servo_stiffness * tau / kServoGain;
            const double per_step =
                w.contacts > 0 ? std::max(springs, w.servo_damping / kServoDampedGain) : springs;
            speed = std::clamp(error / per_step + w.servo_integral, -max_speed, max_speed);
        } else if (error > 0.0) {
            speed = max_speed;
        }
        // Planes advance along their normal (towards the particles); cylinders shrink.
        if (w.is_plane())
            w.velocity = speed * w.normal;
        else
            w.radial_velocity = -speed;
    }
}

void Simulation::refresh_servo_time() {
    servo_time_ = time_step_bounds().automatic(kServoTimeFraction);
}

}  // namespace sdem
