// How well a run matches the calibration's targets: each target's simulated value read from the
// run's history.csv or summary.json, and the scaled residuals whose sum of squares is the objective.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sinterdem/study/calibration_spec.hpp"

namespace sdem::calibration {

// One evaluated point: what the run gave and where it is.
struct Evaluation {
    std::vector<double> u, x;       // normalized and physical parameter values
    std::vector<double> values;     // per target: the simulated value (curves: RMS deviation)
    std::vector<double> residuals;  // every scaled residual sqrt(w) (sim - value) / tolerance
    double objective = 0.0;
    std::string hash, phase;
    bool cached = false;
};

// Fills E's values, residuals and objective from the outputs of the run in RUN_DIR. Throws
// RuntimeFailure when the run's outputs cannot be read or give a target that is not a number, and
// InputError (bad) for a summary path or column the run does not write.
void score_run(const Spec& s, const std::filesystem::path& run_dir, Evaluation& e);

}  // namespace sdem::calibration
