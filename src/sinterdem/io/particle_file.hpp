// Particle files (docs/interface.md §3, [particles] file): CSV with a header row naming the columns
// id,material,x,y,z,radius (required) and vx,vy,vz / wx,wy,wz (optional, each triple complete).
// Columns are found by header name, in any order; blank lines and lines starting with '#' are
// skipped. Fields are plain (no CSV quoting). Errors name the file and the line.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sinterdem/io/case.hpp"

namespace sdem {

// Reads the particle file at `path`; throws InputError when it is unreadable or invalid.
std::vector<ParticleRecord> read_particle_file(const std::string& path);

// Same, for file contents already in memory; `path` names the file in messages.
std::vector<ParticleRecord> parse_particle_file(std::string_view text, const std::string& path);

}  // namespace sdem
