// `sinterdem calibrate CASE --spec CALIB.toml --out DIR`: fits case keys (any --set key, within
// bounds) so that the runs match measured targets (history.csv values or curves, summary.json
// values), with NLopt's derivative-free methods over a normalized parameter space. Every run is
// cached under DIR/runs/ by the hash of what it was run with, so --resume repeats no finished run.
// With --jobs J > 1 the runs whose points are known ahead (the first points of each optimizer
// phase, the sensitivity runs) go J at a time, each in its own process; the table and the report
// are the same for any J.
// The spec file, the objective and the outputs are described in docs/calibration.md.
#pragma once

#include <optional>
#include <string>

namespace sdem {

struct CalibrateOptions {
    std::string case_path;
    std::string spec_path;
    std::string out_dir;
    std::optional<int> threads;  // passed to every run
    std::optional<int> budget;   // --budget: overrides [optimizer].budget
    std::optional<int> jobs;     // --jobs: runs at once; default max(1, cores / threads per run)
    bool force = false;
    bool resume = false;
    bool quiet = false;
};

// Returns the exit code: 0 done; 1 a run failed or the plots could not be made; 130 / 143
// interrupted (the folder is resumable). Bad input throws InputError, before any run where it can
// be known then, else (a summary path the runs do not write) after the first run.
int run_calibration(const CalibrateOptions& options);

}  // namespace sdem
