// Checks of a particle file's particles against the case around them: inside the walls, not
// heavily overlapping each other, a periodic box large enough for them. These catch set-ups that
// would blow up in the first steps (a punch normal pointing the wrong way, radii written as
// diameters, a duplicated row, a die narrower than the packing).
#pragma once

#include "sinterdem/io/case.hpp"

namespace sdem {

// The largest initial overlap accepted, as a fraction of the radius of the smaller partner
// (the particle itself against a wall). Twice the elastic overlap of any practical pressure and
// above what sintering leaves in a fully dense specimen (about 0.3), yet below what a radius given
// as a diameter (overlap = the new radius) or a duplicated row produces.
inline constexpr double kMaxInitialOverlap = 0.5;

// Throws InputError naming the particle file and line of the first offending particle (in file
// order): a centre behind a plane wall or outside a cylinder, an overlap with a wall or another
// particle above kMaxInitialOverlap, or (naming the case file's domain.max) a periodic length
// not above twice the largest diameter, below which a pair could touch in two images. Radii are
// those of the file (at the reference temperature); periodic axes use the minimum image.
// `case_file` names the case in messages about walls and the domain.
void check_particle_placement(const Case& c);

}  // namespace sdem
