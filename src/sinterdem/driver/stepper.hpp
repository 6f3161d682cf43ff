// A case's simulation stepped by the caller (the Python package's Simulation): the stages and the
// time step taken as `run_case` takes them (driver/run.hpp), so that the state at a stage end is
// the one the run's snapshot of that stage writes, but without output files, checkpoints or the
// guards on the outputs. Every step keeps each pair's force, so the state can be read at any time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/io/case.hpp"

namespace sdem {

class Stepper {
  public:
    // Builds the simulation of C, generating its specimen first when the case asks for one
    // (VERBOSE: the generator's progress lines). Throws InputError as `run` would.
    Stepper(const Case& c, bool verbose);

    const Simulation& simulation() const { return sim_; }
    // The case the simulation runs: a generated specimen's (particles filled in, punch placed).
    const Case& config() const { return sim_.config(); }
    double time_step() const { return dt_; }
    // The current stage (the number of stages once every stage has ended).
    std::size_t stage() const { return finished_ ? sim_.config().stages.size() : stage_; }
    bool finished() const { return finished_; }

    // Called after a stage ends, with its index, on the state the run's snapshot of it reads.
    std::function<void(std::size_t)> on_stage_end;

    // Takes up to N steps (ends of stages reached without a step count none), ending and beginning stages on
    // the way, and stops early when every stage has ended or a signal is pending (core/interrupt.hpp).
    // Returns the steps taken. Throws RuntimeFailure as the run does (a non-finite state, a step above the
    // stability limit).
    std::uint64_t step(std::uint64_t n);

    // Steps to the end of stage K (from the current one; stages before K end on the way). Returns
    // false when a signal stopped it first.
    bool run_to_end_of(std::size_t k);

  private:
    // One step of the current stage; ends it when the step lands on its end time.
    void step_once();
    void end_stage();
    void refresh_time_step();

    Simulation sim_;
    double explicit_dt_ = 0.0, dt_ = 0.0;
    bool warned_above_bound_ = false;  // the warning for a given step above the bound is given
    double stage_end_ = 0.0;           // end time of the current stage [s]
    std::size_t stage_ = 0;
    bool finished_ = false;
};

}  // namespace sdem
