// Plausibility warnings: inputs that are valid but most likely not what the user meant (a unit
// mistake, a run that cannot end, a stage that is one step). They never stop a run: `run` prints
// them on stderr and lists them in summary.json ("warnings"), `check` prints them.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sinterdem/io/case.hpp"

namespace sdem {

// Below this a stage temperature looks like degrees Celsius typed for kelvin (K).
inline constexpr double kLowestPlausibleTemperature = 200.0;
// Above this many steps a run is taken for a unit mistake (time step, modulus, radius).
inline constexpr double kMostPlausibleSteps = 1e9;

// The warnings for case C run with the time step TIME_STEP (s; nullopt when it is not known yet,
// e.g. "auto" before a specimen is generated: then the step-count checks are left out).
// - a stage temperature below kLowestPlausibleTemperature;
// - a sintering interaction whose onset_temperature is not exceeded by any stage temperature
//   (necks form only above the onset, so none ever forms);
// - more than kMostPlausibleSteps steps estimated (total stage duration / time step);
// - a time step longer than a stage.
std::vector<std::string> plausibility_warnings(const Case& c, std::optional<double> time_step);

}  // namespace sdem
