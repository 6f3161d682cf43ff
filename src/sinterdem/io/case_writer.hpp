// Writing the resolved case (docs/interface.md §4, case.toml): every default filled in, re-readable by
// parse_case into an identical Case.
#pragma once

#include <string>

#include "sinterdem/io/case.hpp"

namespace sdem {

// The case as TOML text. The particle file is written as an absolute path; an automatic time
// step or mass scaling is written as "auto", a chosen one as its number.
std::string case_to_toml(const Case& c);

}  // namespace sdem
