// Analytic walls: planes (particles on the side the normal points to) and cylinders (particles
// inside). A wall is a contact partner of infinite radius and mass: the particle–wall contact uses
// the same law as a particle pair with R* = r and m* = m (contact/hertz_mindlin.hpp).
#pragma once

#include <string>

#include "sinterdem/core/vec3.hpp"
#include "sinterdem/io/case.hpp"

namespace sdem {

struct Wall {
    WallConfig::Type type = WallConfig::Type::Plane;
    std::string name;
    Vec3 point{};                    // a point on the plane, or on the cylinder axis [m]
    Vec3 normal{0, 0, 1};            // plane normal, or cylinder axis (unit)
    double radius = 0.0;             // cylinder radius at the current temperature [m]
    double mechanical_radius = 0.0;  // cylinder radius before thermal expansion [m]
    double thermal_expansion = 0.0;  // 1/K (cylinder radius follows T)
    double reference_temperature = 293.0;
    int material = 0;
    double area = 0.0;  // m^2, area a pressure acts on (planes)

    // Motion in the current stage.
    WallControl control;
    Vec3 velocity{};               // m/s
    double radial_velocity = 0.0;  // m/s (cylinders)
    // Pressure servo state (engine/simulation.cpp, update_servos): its integral term [m/s] and the
    // contact stiffness K [N/m] and damping C [N s/m] it last saw.
    double servo_integral = 0.0;
    double servo_stiffness = 0.0;
    double servo_damping = 0.0;

    // Reaction of the last force evaluation.
    Vec3 force{};               // total force exerted by the particles on the wall [N]
    double normal_force = 0.0;  // sum of the normal contact forces pushing the wall back [N]
    double stiffness = 0.0;     // sum of normal contact stiffnesses [N/m]
    double damping = 0.0;       // sum of normal contact damping coefficients [N s/m]
    double contact_mass = 0.0;  // sum of the (scaled) masses of the particles touching it [kg]
    int contacts = 0;

    bool is_plane() const { return type == WallConfig::Type::Plane; }
};

struct WallContactGeometry {
    double overlap = 0.0;     // u = r - h [m]
    double lever = 0.0;       // distance from the particle centre to the contact point [m]
    Vec3 n{};                 // unit normal from the particle towards the wall
    Vec3 surface_velocity{};  // velocity of the wall surface at the contact point [m/s]
};

// Geometry of a particle (centre x, radius r) against a wall; overlap <= 0 means no contact.
inline WallContactGeometry wall_contact(const Wall& w, const Vec3& x, double r) {
    WallContactGeometry g;
    if (w.is_plane()) {
        const double h = dot(x - w.point, w.normal);
        g.overlap = r - h;
        g.lever = h;
        g.n = -w.normal;
        g.surface_velocity = w.velocity;
    } else {
        const Vec3 rel = x - w.point;
        const Vec3 radial = rel - dot(rel, w.normal) * w.normal;
        const double rho = norm(radial);
        // On the axis any radial direction is as good; pick one deterministically.
        Vec3 e = rho > 0.0 ? (1.0 / rho) * radial : Vec3{1, 0, 0};
        if (rho == 0.0 && std::abs(w.normal.x) > 0.9) e = {0, 1, 0};
        const double h = w.radius - rho;
        g.overlap = r - h;
        g.lever = h;
        g.n = e;
        g.surface_velocity = w.velocity + w.radial_velocity * e;
    }
    return g;
}

}  // namespace sdem
