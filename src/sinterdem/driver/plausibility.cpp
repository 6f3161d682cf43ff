#include "sinterdem/driver/plausibility.hpp"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

namespace sdem {

std::vector<std::string> plausibility_warnings(const Case& c, std::optional<double> time_step) {
    std::vector<std::string> out;
    double hottest = -std::numeric_limits<double>::infinity(), total = 0.0;
    for (const StageConfig& st : c.stages) {
        const double low = std::min(st.temperature_start, st.temperature_end);
        hottest = std::max({hottest, st.temperature_start, st.temperature_end});
        total += st.duration;
        if (low < kLowestPlausibleTemperature)
            out.push_back(
                fmt::format("stage '{}' goes down to {:.6g} K, below {:.0f} K: temperatures are in kelvin "
                            "(a value in degrees Celsius needs + 273.15)",
                            st.name, low, kLowestPlausibleTemperature));
    }
    if (!c.stages.empty())
        for (const InteractionConfig& ia : c.interactions)
            if (ia.sintering && !(hottest > ia.sintering->onset_temperature))
                out.push_back(fmt::format(
                    "the sintering onset_temperature {:.6g} K of the interaction of '{}' and '{}' is not "
                    "exceeded by "
                    "any stage temperature (at most {:.6g} K): no neck of this pair will ever form",
                    ia.sintering->onset_temperature, ia.material_a, ia.material_b, hottest));
    if (time_step && *time_step > 0.0) {
        const double dt = *time_step, steps = total / dt;
        if (steps > kMostPlausibleSteps)
            out.push_back(
                fmt::format("the run needs about {:.3g} steps of {:.3g} s for {:.6g} s of process, more than "
                            "{:.0e}: check the time step, the stiffest material's young_modulus and the "
                            "smallest radius for a unit mistake",
                            steps, dt, total, kMostPlausibleSteps));
        for (const StageConfig& st : c.stages)
            if (dt > st.duration)
                out.push_back(
                    fmt::format("the time step {:.3g} s is longer than stage '{}' ({:.6g} s), which is then "
                                "a single step: check the time step, density, young_modulus and "
                                "mass_scaling for a unit mistake",
                                dt, st.name, st.duration));
    }
    return out;
}

}  // namespace sdem
