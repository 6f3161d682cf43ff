// Runs a case through all its stages and writes the outputs of docs/interface.md §4 under the run folder.
#pragma once

#include <optional>
#include <string>

#include "sinterdem/io/case.hpp"

namespace sdem {

struct RunOptions {
    std::string out_dir;
    std::optional<int> threads;  // overrides [simulation].threads
    bool force = false;
    bool resume = false;
    bool quiet = false;  // no progress lines
};

// Returns the process exit code; throws InputError / RuntimeFailure for the caller to report.
int run_case(const Case& c, const RunOptions& options);

}  // namespace sdem
