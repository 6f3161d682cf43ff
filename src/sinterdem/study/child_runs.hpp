// Runs of a case for the studies: in this process, or each in a child process of its own, several
// at once, passing a signal on to them.
#pragma once

#include <string>
#include <vector>

#include "sinterdem/driver/run.hpp"
#include "sinterdem/io/case.hpp"

namespace sdem {

// Runs C; a checkpoint that cannot be resumed (damaged) starts the run afresh.
int run_resuming(const Case& c, RunOptions ro);

// A run for a child process, and the progress line printed when it starts.
struct ProcessRun {
    Case c;
    RunOptions options;
    std::string announce;
};

// Runs each in its own process, at most JOBS at once, started in the order given; returns their
// exit codes (-1: not started, a signal came first). A signal stops the starting of runs and is
// passed on to the running ones, which stop at their checkpoints.
std::vector<int> run_processes(const std::vector<ProcessRun>& runs, int jobs, bool quiet);

}  // namespace sdem
