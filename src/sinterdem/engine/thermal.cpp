// The stage program and the temperature: the ramp of a stage, the thermal expansion of the
// particles and the dies, and the sintering activation and D_eff tables of every pair of materials.
#include "sinterdem/engine/simulation.hpp"

#include <algorithm>

#include "sinterdem/contact/sintering.hpp"
#include "sinterdem/core/parallel.hpp"

namespace sdem {

void Simulation::begin_stage(std::size_t k, double t0) {
    stage_ = k;
    stage_t0_ = t0;
    const StageConfig& s = case_.stages[k];
    for (auto& w : walls_) {
        auto it = s.walls.find(w.name);
        w.control = it == s.walls.end() ? WallControl{} : it->second;
        w.velocity = Vec3{};
        w.radial_velocity = 0.0;
        // A servo that goes on into the next stage keeps its integral (the creep rate it follows).
        if (w.control.mode != WallControl::Mode::Pressure)
            w.servo_integral = w.servo_stiffness = w.servo_damping = 0.0;
        if (w.control.mode == WallControl::Mode::Velocity) {
            w.velocity = w.control.velocity;
            w.radial_velocity = w.control.radial_velocity;
        }
        // pressure = ["current", end]: the ramp starts from the reaction of the last force
        // evaluation, so releasing a fixed wall does not step its load (the servo gets a moving
        // target from what it holds). A checkpoint keeps the value taken here.
        if (w.control.mode == WallControl::Mode::Pressure && w.control.pressure_from_current) {
            const double area = wall_pressure_area(w);
            w.control.pressure_start = area > 0.0 ? w.normal_force / area : 0.0;
        }
    }
}

double Simulation::stage_fraction() const {
    const double d = case_.stages[stage_].duration;
    return std::clamp((time_ - stage_t0_) / d, 0.0, 1.0);
}

bool Simulation::update_temperature() {
    if (case_.stages.empty()) return false;
    const StageConfig& s = case_.stages[stage_];
    temperature_ = s.temperature_start + (s.temperature_end - s.temperature_start) * stage_fraction();
    // A cylinder's radius also moves with its servo or prescribed radial velocity: every step.
    for (auto& w : walls_)
        if (!w.is_plane())
            w.radius =
                w.mechanical_radius * (1.0 + w.thermal_expansion * (temperature_ - w.reference_temperature));
    // Radii, masses, inertias and the sintering kinetics change only with the temperature.
    if (temperature_ == applied_temperature_) return false;
    applied_temperature_ = temperature_;
    // The temperature is uniform, so "both partners hotter than the onset" is T > onset. Above it
    // the kinetics and the driving force rise with the activation s(T) (docs/sintering.md).
    for (std::size_t k = 0; k < sintering_.size(); ++k) {
        const SinteringConfig* sc = sintering_[k];
        sintering_active_[k] = sc && temperature_ > sc->onset_temperature;
        activation_[k] = sc ? activation_fraction(*sc, temperature_) : 0.0;
        d_eff_[k] =
            sc && activation_[k] > 0.0 ? activation_[k] * effective_diffusion(*sc, temperature_) : 0.0;
    }
    const std::size_t n = p_.size();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
        const int m = p_.material[i];
        const double r = growth_ * p_.radius0[i] * (1.0 + alpha_[m] * (temperature_ - t_ref_[m]));
        const double scale = p_.mass_scale[i];
        p_.radius[i] = r;
        p_.inv_mass[i] = 1.0 / (scale * p_.mass[i]);
        p_.inv_inertia[i] = 1.0 / (scale * 0.4 * p_.mass[i] * r * r);
    }
    return true;
}

void Simulation::set_radius_growth(double g) {
    growth_ = g;
    applied_temperature_ = -1.0;  // recompute the radii
    update_temperature();
    growth_since_build_ = -1.0;
}

double Simulation::max_radius_growth() const {
    const std::size_t n = p_.size();
    double max_dr = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max_dr) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) max_dr = std::max(max_dr, p_.radius[i] - p_.radius_at_build[i]);
    return max_dr;
}

void Simulation::update_thermal(Drift& drift) {
    // New radii (a temperature step) are measured again.
    if (update_temperature()) {
        growth_since_build_ = drift.max_dr = max_radius_growth();
        kin_fresh_ = false;
    }
}

}  // namespace sdem
