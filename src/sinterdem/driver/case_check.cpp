#include "sinterdem/driver/case_check.hpp"

#include <exception>

#include "sinterdem/driver/plausibility.hpp"
#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/io/case_writer.hpp"

namespace sdem {

CaseCheck check_case(const Case& c) {
    CaseCheck r;
    r.resolved_toml = case_to_toml(c);
    r.time_step = c.simulation.time_step;
    if (!r.time_step && !c.particles.records.empty()) {
        try {
            r.time_step = Simulation(c).critical_time_step();
        } catch (const std::exception&) {
            // The run itself reports what the engine cannot set up.
        }
    }
    r.warnings = plausibility_warnings(c, r.time_step);
    r.materials = c.materials.size();
    r.particles = c.particles.records.size();
    r.walls = c.walls.size();
    r.stages = c.stages.size();
    return r;
}

}  // namespace sdem
