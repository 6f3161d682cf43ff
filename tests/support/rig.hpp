// Test rig: builds a typed Case in C++ (no TOML) and drives a Simulation with a fixed time step.
//
//     sdem::Case c = rig::base_case();
//     c.materials.push_back(rig::material("steel", 7800.0, 200e9, 0.3));
//     c.materials.push_back(rig::rigid_material("rigid"));
//     c.interactions.push_back(rig::restitution("steel", "rigid", 0.5, 0.3));
//     c.particles.records.push_back(rig::particle(1, "steel", {0, 0, 1.1e-3}, 1e-3, {0, 0, -0.5}));
//     c.walls.push_back(rig::plane("floor", "rigid", {0, 0, 0}, {0, 0, 1}));
//     sdem::Simulation sim(c);
//     rig::run_for(sim, 1e-5, 5e-8, [&](const sdem::Simulation& s) { ... });
//
// All quantities SI. Particles are re-ordered at neighbour rebuilds: look them up by id
// (rig::state_of, or sim.index_of) after every step, never keep an index.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <omp.h>

#include "sinterdem/core/constants.hpp"
#include "sinterdem/core/vec3.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/io/case.hpp"

namespace rig {

using sdem::Vec3;

// --- Case building -------------------------------------------------------------------------

// One stage at the reference temperature (no thermal expansion), its walls fixed.
inline sdem::StageConfig stage(std::string name, double duration, double temperature = 293.0) {
    sdem::StageConfig s;
    s.name = std::move(name);
    s.duration = duration;
    s.temperature_start = s.temperature_end = temperature;
    return s;
}

// An empty case the engine accepts: no mass scaling, no gravity, one long stage.
inline sdem::Case base_case(double stage_duration = 1.0) {
    sdem::Case c;
    c.path = "<rig>";
    c.simulation.mass_scaling = 1.0;
    c.simulation.gravity = Vec3{};
    c.stages.push_back(stage("rig", stage_duration));
    c.output.snapshots = false;
    return c;
}

inline sdem::MaterialConfig material(std::string name, double density, double young_modulus,
                                     double poisson_ratio) {
    sdem::MaterialConfig m;
    m.name = std::move(name);
    m.density = density;
    m.young_modulus = young_modulus;
    m.poisson_ratio = poisson_ratio;
    return m;
}

// A rigid wall material (E = +inf contributes nothing to E* and G*).
inline sdem::MaterialConfig rigid_material(std::string name) {
    return material(std::move(name), 1.0, std::numeric_limits<double>::infinity(), 0.3);
}

// Interaction given by its coefficient of restitution (mapped to a damping ratio by the engine).
inline sdem::InteractionConfig restitution(std::string a, std::string b, double e, double friction = 0.0) {
    sdem::InteractionConfig ic;
    ic.material_a = std::move(a);
    ic.material_b = std::move(b);
    ic.restitution = e;
    ic.friction = friction;
    return ic;
}

// Interaction given by its damping ratio (0: purely elastic).
inline sdem::InteractionConfig damping_ratio(std::string a, std::string b, double zeta,
                                             double friction = 0.0) {
    sdem::InteractionConfig ic;
    ic.material_a = std::move(a);
    ic.material_b = std::move(b);
    ic.damping_ratio = zeta;
    ic.friction = friction;
    return ic;
}

inline sdem::ParticleRecord particle(std::int64_t id, std::string material, Vec3 position, double radius,
                                     Vec3 velocity = {}, Vec3 angular_velocity = {}) {
    sdem::ParticleRecord p;
    p.id = id;
    p.material = std::move(material);
    p.position = position;
    p.radius = radius;
    p.velocity = velocity;
    p.angular_velocity = angular_velocity;
    return p;
}

// Plane through point; particles live on the side the normal points to.
inline sdem::WallConfig plane(std::string name, std::string material, Vec3 point, Vec3 normal) {
    sdem::WallConfig w;
    w.type = sdem::WallConfig::Type::Plane;
    w.name = std::move(name);
    w.material = std::move(material);
    w.point = point;
    const double len = sdem::norm(normal);
    w.normal = (1.0 / len) * normal;
    return w;
}

// Cylinder around the axis through point; particles live inside.
inline sdem::WallConfig cylinder(std::string name, std::string material, Vec3 point, Vec3 axis,
                                 double radius) {
    sdem::WallConfig w;
    w.type = sdem::WallConfig::Type::Cylinder;
    w.name = std::move(name);
    w.material = std::move(material);
    w.point = point;
    const double len = sdem::norm(axis);
    w.axis = (1.0 / len) * axis;
    w.radius = radius;
    return w;
}

inline double sphere_mass(double density, double radius) {
    return density * 4.0 / 3.0 * sdem::kPi * radius * radius * radius;
}

// The paper's Table 1, one column per pair of [interaction.sintering] (onset temperatures are not
// in the paper: 0 here; the callers that need one set it).
inline sdem::SinteringConfig table1_nial_nial() {
    sdem::SinteringConfig c;
    c.atomic_volume = 1.20e-29;
    c.diffusion_prefactor = 2.55e-5;
    c.activation_enthalpy = 185e3;
    c.grain_boundary_width = 0.5e-9;
    c.dihedral_angle = 147.0;
    c.surface_energy = 1.57;
    return c;
}
inline sdem::SinteringConfig table1_alumina_alumina() {
    sdem::SinteringConfig c;
    c.atomic_volume = 8.47e-30;
    c.diffusion_prefactor = 9.751;
    c.activation_enthalpy = 389e3;
    c.grain_boundary_width = 0.5e-9;
    c.dihedral_angle = 127.0;
    c.surface_energy = 1.28;
    return c;
}
inline sdem::SinteringConfig table1_nial_alumina() {
    sdem::SinteringConfig c;
    c.atomic_volume = 9.01e-30;
    c.diffusion_prefactor = 3e-2;
    c.activation_enthalpy = 280e3;
    c.grain_boundary_width = 0.5e-9;
    c.dihedral_angle = 135.0;
    c.driving_force = false;  // adhesive contact: no F_sint (paper Section 2.2)
    return c;
}

// --- State access --------------------------------------------------------------------------

struct ParticleState {
    Vec3 x, v, w, f, t;
    double radius = 0.0, mass = 0.0;
};

// Current state of the particle with this id (throws if there is none).
inline ParticleState state_of(const sdem::Simulation& sim, std::int64_t id) {
    const std::int64_t i = sim.index_of(id);
    if (i < 0) throw std::out_of_range("rig::state_of: no particle with id " + std::to_string(id));
    const sdem::Particles& p = sim.particles();
    const auto k = static_cast<std::size_t>(i);
    return {p.x[k], p.v[k], p.w[k], p.f[k], p.t[k], p.radius[k], p.mass[k]};
}

// --- Driving -------------------------------------------------------------------------------

// Sets the OpenMP thread count for a scope. Runs of a few particles are dominated by the
// barriers of the parallel loops, which stall when the machine is busy; results do not depend
// on the thread count.
class ThreadScope {
  public:
    explicit ThreadScope(int threads) : saved_(omp_get_max_threads()) { omp_set_num_threads(threads); }
    ~ThreadScope() { omp_set_num_threads(saved_); }
    ThreadScope(const ThreadScope&) = delete;
    ThreadScope& operator=(const ThreadScope&) = delete;

  private:
    int saved_;
};

// Advances sim by round(duration / dt) steps of dt and calls on_step(sim) after every step. If
// on_step returns bool, returning false stops the run there. Returns the number of steps taken.
template <class OnStep>
std::uint64_t run_for(sdem::Simulation& sim, double duration, double dt, OnStep&& on_step) {
    const auto n = static_cast<std::uint64_t>(std::llround(duration / dt));
    for (std::uint64_t k = 0; k < n; ++k) {
        sim.advance(dt);
        if constexpr (std::is_same_v<std::invoke_result_t<OnStep&, const sdem::Simulation&>, bool>) {
            if (!on_step(std::as_const(sim))) return k + 1;
        } else {
            on_step(std::as_const(sim));
        }
    }
    return n;
}

inline std::uint64_t run_for(sdem::Simulation& sim, double duration, double dt) {
    return run_for(sim, duration, dt, [](const sdem::Simulation&) {});
}

// Steps until done(sim) is true (checked after every step) or max_duration has passed; returns
// whether done was reached.
template <class Done>
bool run_until(sdem::Simulation& sim, double max_duration, double dt, Done&& done) {
    bool reached = false;
    run_for(sim, max_duration, dt, [&](const sdem::Simulation& s) {
        reached = done(s);
        return !reached;
    });
    return reached;
}

}  // namespace rig
