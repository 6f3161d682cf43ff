// What `sinterdem check` reports about a valid case, as data: the resolved case, the automatic
// time step where it can be known before the run, the plausibility warnings and the counts.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "sinterdem/io/case.hpp"

namespace sdem {

struct CaseCheck {
    std::string resolved_toml;          // case_to_toml: what `check` prints on stdout
    std::optional<double> time_step;    // [s]: the given one, or the automatic one of the particles
    std::vector<std::string> warnings;  // driver/plausibility.hpp
    std::size_t materials = 0, particles = 0, walls = 0, stages = 0;
};

// The check of case C (already validated by the reader). The automatic step needs the particles,
// so a generated specimen (none yet) leaves it unknown, as does a case the engine cannot set up
// (the run reports why).
CaseCheck check_case(const Case& c);

}  // namespace sdem
