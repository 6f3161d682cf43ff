// The columns of history.csv (docs/interface.md), in their order: the runner writes them as the
// header, calibrate checks its targets' columns against them.
#pragma once

#include <string>
#include <vector>

namespace sdem {

// WALLS: the walls' names, in the simulation's order; CRACKS: the case records cracks
// (CrackLog::enabled), which adds broken_bonds.
inline std::vector<std::string> history_columns(const std::vector<std::string>& walls, bool cracks) {
    std::vector<std::string> c{"time",
                               "step",
                               "stage",
                               "temperature",
                               "relative_density",
                               "sxx",
                               "syy",
                               "szz",
                               "sxy",
                               "sxz",
                               "syz",
                               "sxx_sint",
                               "syy_sint",
                               "szz_sint",
                               "sxx_ve",
                               "syy_ve",
                               "szz_ve",
                               "kinetic_energy",
                               "contacts",
                               "necks",
                               "time_step",
                               "elastic_energy",
                               "kinetic_elastic_ratio",
                               "unbalanced_force_ratio"};
    for (const std::string& w : walls) {
        c.push_back(w + "_pressure");
        c.push_back(w + "_position");
    }
    c.push_back("rve");
    if (cracks) c.push_back("broken_bonds");
    return c;
}

}  // namespace sdem
