// Constants of the pressure servo of the walls (engine/servo.cpp).
#pragma once

#include <cstdint>

namespace sdem {

// Servo of pressure-controlled walls (update_servos), proportional-integral on the force error e,
// in physical time: with T the servo's time (servo_time_, below),
//   v = e / max(K T / kServoGain, C / kServoDampedGain) + I,
//   dI/dt = min(kServoIntegralGain (1 + rho), kServoIntegralMax) e / (K T^2),
// never faster than kServoMaxStep mean particle radii per T; K and C are the sums of the normal
// stiffnesses and damping coefficients of the wall's contacts, rho = C / (K T). T is the
// automatic step at time_step_safety kServoTimeFraction (TimeStepBounds::automatic of the current
// contacts and masses, refreshed every kServoRefresh steps): a time of the packing's dynamics,
// set by its stiffness and (scaled) masses and not by the step the run takes. With the default
// time_step_safety (0.2) and the automatic step T is the step, and the law is the per-step law
// the servo was tuned with; a given time_step, a smaller safety or more mass scaling no longer
// make the wall slower or faster in physical time.
// Within a time T the force answers a wall speed v by K T v through the springs and at once by
// C v through the dampers, so the proportional part closes at most 0.05 of the error per T
// through the springs and 0.5 through the dampers (the latter also per step: the dampers answer
// within the step, whatever its length). With the masses of a quasi-static run scaled up, rho is
// 20-30: a proportional part on K alone then answered more than the whole error per step through
// the dampers, and the punch chattered (it lost and regained contact every other step). The
// dampers carry nothing in steady motion, so the integral, which takes up the creep rate of a
// sintering specimen (and its thermal contraction in cooling) so that the wall follows it without
// a lagging pressure, is scaled by K; its gain grows with rho because the dampers also carry its
// change. On the model F = K x + C dx/dt the loop is e'' + 2 zeta w e' + w^2 e = 0 with
// (w T)^2 = beta and 2 zeta w T = a + rho beta (a the proportional gain per T): zeta = 2 at
// rho = 0, 0.95 at rho = 25 (docs/design.md, "Pressure servo"). A step dt up to the stability
// limit (at most 5 T) keeps every gain per step below 0.25.
constexpr double kServoGain = 0.05;
constexpr double kServoDampedGain = 0.5;
constexpr double kServoIntegralGain = kServoGain * kServoGain / 16.0;
constexpr double kServoIntegralMax = 4e-3;
constexpr double kServoMaxStep = 1e-3;
constexpr double kServoTimeFraction = 0.2;
constexpr std::uint64_t kServoRefresh = 100;

}  // namespace sdem
