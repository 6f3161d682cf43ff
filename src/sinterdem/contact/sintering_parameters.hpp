// The parameters of the sintering laws of one pair of materials (contact/sintering.hpp), as the
// case's [interaction.sintering] table gives them (docs/case-reference.md; io/case.hpp reads them
// as SinteringConfig). SI units; the dihedral angle in degrees as in the file.
#pragma once

#include <cstdint>

namespace sdem {

// Elastic model of a sintered neck (contact/sintering.hpp; docs/sintering.md, "One elastic neck"):
// the normal and the shear spring of a neck and of the bond it leaves, k_n and k_t.
//   Hertz: the paper's Hertz spring on the elastic overlap x = u − u_v with Mindlin's matching
//          no-slip shear spring, k_n = 2 E* sqrt(R* |x|), k_t = 8 G* sqrt(R* |x|);
//   Disc:  a bonded disc of the neck radius a, k_n = 2 E* a, k_t = 8 G* a.
// Case key neck_elasticity = "disc" (default) | "hertz" of [interaction.sintering].
enum class NeckElasticity : unsigned char { Hertz, Disc };

struct SinteringParameters {
    double onset_temperature = 0.0;     // K
    double atomic_volume = 0.0;         // m^3
    double diffusion_prefactor = 0.0;   // m^2/s
    double activation_enthalpy = 0.0;   // J/mol
    double grain_boundary_width = 0.0;  // m
    double dihedral_angle = 0.0;        // degrees, (0, 180]
    double surface_energy = 0.0;        // J/m^2 (may be absent when driving_force = false)
    bool driving_force = true;
    // Radius r̄ in Eq. 7 (added key driving_force_radius, docs/sintering.md): the radius of the equal
    // spheres of the two-sphere model the equation comes from, 2R* = 2 r_i r_j / (r_i + r_j) (the
    // default, "harmonic"), R* (the effective radius, "effective") or r_min (the authors' code, "min").
    enum class DrivingForceRadius : std::uint8_t { Harmonic, Effective, Min };
    DrivingForceRadius driving_force_radius = DrivingForceRadius::Harmonic;
    // η_t of the viscous shear law of a neck, F_t = −η_t π a² (2R*)² / (8 D_eff) v_t (docs/sintering-model.md
    // B.2; added key tangential_viscosity_ratio, >= 0, default MUSEN's 0.01).
    double tangential_viscosity_ratio = 0.01;
    // Springs of the neck and of its bond (added key neck_elasticity = "disc" | "hertz").
    NeckElasticity neck_elasticity = NeckElasticity::Disc;
    // Width ΔT [K] of the activation above onset_temperature (added key activation_range, >= 0):
    // D_eff and F_sint are switched on by the smoothstep s((T − T_on)/ΔT) (docs/sintering.md,
    // "Activation"); 0 switches them on at once at the onset.
    double activation_range = 50.0;
};

}  // namespace sdem
