// Effective elastic constants of a specimen held by walls, from a small-strain probe on a copy of
// the simulation (docs/design.md, "Elastic probe"). The run's own state is not touched.
//
// On the copy every wall is fixed and the particles relax to equilibrium from rest (the reference). Two
// probes follow, each from the reference and each at +e and -e: the axial one strains the
// specimen along the axis a (the die axis, or z in a box of planes), the lateral one equally along
// both directions across it (the die radius, or the x and y planes). Each strain is applied
// affinely to the particles and the walls together, then the particles relax again. The responses
// are the central differences
//   d_sigma = (sigma(+e) - sigma(-e)) / 2  (RVE stress, paper Eq. 18, tension positive),
//   d_eps   = sym(D) / 2, D the least-squares gradient of the centres' displacement between the two
//             states against their reference positions (the specimen's own strain: the compliance
//             of the wall contacts drops out).
// For a medium transversely isotropic about a (a die-pressed compact; isotropic as a special case),
// with e_z = a.d_eps.a, e_r = tr d_eps - e_z and likewise s_z, s_r:
//   s_z = C13 e_r + C33 e_z,   s_r = (C11 + C12) e_r + 2 C13 e_z,
// two equations per probe, four for the three unknowns S = C11 + C12, C13, C33 (least squares).
// The Young modulus and Poisson ratio for uniaxial stress along a (sigma_r = 0) follow:
//   E_a = C33 - 2 C13^2 / S,   nu_a = C13 / S.
// For an isotropic medium (C11 = C33 = lambda + 2 mu, C12 = C13 = lambda) these are E and nu, and
// S = C33 + C13: `isotropy` = S / (C33 + C13) is 1. The axial probe alone, read as isotropic
// (sigma_zz = (lambda + 2 mu) e, sigma_rr = lambda e in a rigid die), gives the values
// `*_axial_isotropic`; the lateral probe alone the values `*_lateral_isotropic`.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "sinterdem/core/vec3.hpp"
#include "sinterdem/io/case.hpp"

namespace sdem {

class Simulation;

struct ElasticProbeOptions {
    double strain = 1e-5;           // e, the amplitude of each probe strain
    double local_damping = 0.7;     // Cundall damping while relaxing (at least the case's)
    double tolerance = 1e-5;        // relaxed: unbalanced-force ratio (mean |net| / mean |contact|)
                                    // and kinetic / elastic energy below it, from rest
    std::size_t max_steps = 20000;  // per relaxation
    std::size_t check_every = 50;   // steps between tests of the tolerance
    // Makes each strained state from the relaxed reference REF: by default a copy of it with
    // Simulation::strain_affinely(G, origin). The walls strain a specimen they hold; a periodic
    // cell has none, so a caller that strains its box passes a function that does it.
    std::function<std::unique_ptr<Simulation>(const Simulation& ref, const Mat3& g, const Vec3& origin)>
        strained_copy;
};

struct ElasticProbeResult {
    double c33 = 0.0, c13 = 0.0, c11_plus_c12 = 0.0;  // Pa
    double young_modulus = 0.0, poisson_ratio = 0.0;  // along the axis, uniaxial stress
    double isotropy = 0.0;                            // S / (C33 + C13), 1 if isotropic
    double young_axial_isotropic = 0.0, poisson_axial_isotropic = 0.0;
    double young_lateral_isotropic = 0.0, poisson_lateral_isotropic = 0.0;
    Mat3 strain_axial, strain_lateral;  // d_eps of each probe
    Mat3 stress_axial, stress_lateral;  // d_sigma of each probe [Pa]
    Mat3 stress_reference;              // sigma of the relaxed reference [Pa]
    double worst_unbalanced = 0.0;      // largest force ratio a relaxation ended with
    std::size_t steps = 0;              // all steps of the five relaxations
    bool converged = true;              // every relaxation reached the tolerance
};

// Why the probe cannot run on this case's walls (empty: it can). It needs a cylinder with two
// planes facing each other along its axis, or three pairs of facing planes along x, y and z.
std::string elastic_probe_unsupported(const Case& c);

// The last stage at whose end the walls hold the specimen (Simulation::walls_hold_specimen read
// from the stage's controls at its end), or none.
std::optional<std::size_t> elastic_probe_stage(const Case& c);

// Runs the probe on a copy of SIM with time step DT.
ElasticProbeResult elastic_probe(const Simulation& sim, double dt, const ElasticProbeOptions& options = {});

// E and nu of a transversely isotropic medium from S = C11 + C12, C13 and C33 (above).
inline void uniaxial_constants(double s, double c13, double c33, double& young, double& poisson) {
    poisson = c13 / s;
    young = c33 - 2.0 * c13 * c13 / s;
}

}  // namespace sdem
