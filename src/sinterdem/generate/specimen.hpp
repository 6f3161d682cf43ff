// Specimen generation for [particles.generate] (docs/interface.md §3) and its quality metrics.
//
// Procedure (docs/specimen-generation.md explains the choices):
//   1. sizes: per phase, diameters drawn from its distribution by volume (stratified), the
//      particle counts split so that each phase gets its volume fraction;
//   2. container: a die keeps the case's cylinder radius and gets the height at which the solid
//      volume fills it to the target relative density; a periodic box is scaled isotropically to
//      that volume;
//   3. insertion: random, non-overlapping, grid-based, largest particles first, into the
//      container enlarged by 1/g0 (done as: radii shrunk by g0, container final), with the phases
//      mixed at random by volume and balanced over a coarse voxel grid;
//   4. compaction: the enlarged container contracts homogeneously (radii grow back to 1 in the
//      final container: the same geometry up to scale) in a frictionless, strongly damped DEM
//      run without gravity;
//   5. relaxation until the unbalanced forces and the motion are negligible.
// Deterministic for [simulation].seed, whatever the number of threads.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sinterdem/io/case.hpp"

namespace sdem {

class RunFolder;

struct GeneratedSpecimen {
    // Ids 0..count-1 (in random order of size and phase), radii at the materials' reference
    // temperature, at rest.
    std::vector<ParticleRecord> particles;
    // The input case ready to run the specimen: particles.records = particles, particles.generate
    // cleared (particles.file is left for the caller, which knows where specimen.csv goes), the
    // die's upper plane at the packed height, or the box's domain scaled.
    Case updated_case;
    // specimen_quality() of the result plus the generation's own figures ("generation").
    nlohmann::json quality;
};

// Builds the specimen of c.particles.generate; throws InputError if the case cannot hold it
// (no die walls, a box too small for the particles, ...). VERBOSE: progress and the quality on
// stderr.
GeneratedSpecimen generate_specimen(const Case& c, bool verbose);

// Quality of a specimen in the container of case C (a die: its cylinder between the plane
// facing along the axis and the one facing against it; a box: the periodic domain): relative
// density, overlaps, coordination number, fabric tensor eigenvalues, phase volume fraction in
// slabs along each axis of the container, and the achieved size distribution of each material
// (d10/d50/d90 by volume), against the request of c.particles.generate when it is set (or of
// REQUEST when given).
nlohmann::json specimen_quality(const std::vector<ParticleRecord>& particles, const Case& c,
                                const GenerateConfig* request = nullptr);

// A few lines for stderr that sum up a quality object.
std::string quality_summary(const nlohmann::json& quality);

// specimen.csv (the particle-file format of docs/interface.md §3: id,material,x,y,z,radius; round-trip
// doubles, so a reload gives the same bits) and specimen.vtu (radius, material index, id).
std::string specimen_csv(const std::vector<ParticleRecord>& particles);
std::string specimen_vtu(const std::vector<ParticleRecord>& particles, const Case& c);

// Records and writes specimen.csv and specimen.vtu in the run folder.
void write_specimen_files(RunFolder& folder, const std::vector<ParticleRecord>& particles, const Case& c);

}  // namespace sdem
