#include "sinterdem/driver/stepper.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include <fmt/format.h>

#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/driver/time_step_control.hpp"
#include "sinterdem/generate/specimen.hpp"

namespace sdem {

namespace {

// How often the automatic time step is re-evaluated (steps), as in the run (driver/run.cpp).
constexpr std::uint64_t kTimeStepRefresh = 100;

Case case_to_simulate(const Case& c, bool verbose) {
    if (!c.particles.generate) return c;
    return generate_specimen(c, verbose).updated_case;
}

}  // namespace

Stepper::Stepper(const Case& c, bool verbose) : sim_(case_to_simulate(c, verbose)) {
    const Case& cs = sim_.config();
    explicit_dt_ = cs.simulation.time_step.value_or(0.0);
    dt_ = explicit_dt_ > 0.0 ? explicit_dt_ : sim_.critical_time_step();
    if (!(dt_ > 0.0) || !std::isfinite(dt_))
        throw InputError(
            input_error_message(cs.path, cs.line_of("simulation.time_step"), "simulation.time_step",
                                "the automatic time step could not be estimated (no particles?); "
                                "give a value in seconds"));
    if (cs.stages.empty()) {
        finished_ = true;
        return;
    }
    sim_.begin_stage(0, 0.0);
    stage_end_ = cs.stages[0].duration;
}

std::uint64_t Stepper::step(std::uint64_t n) {
    std::uint64_t taken = 0;
    while (taken < n && !finished_ && pending_interrupt() == 0) {
        const std::uint64_t before = sim_.steps();
        step_once();
        if (sim_.steps() != before) ++taken;  // ending a stage without a step takes none
    }
    return taken;
}

bool Stepper::run_to_end_of(std::size_t k) {
    while (!finished_ && stage_ <= k) {
        if (pending_interrupt() != 0) return false;
        step_once();
    }
    return true;
}

void Stepper::step_once() {
    const double remaining = stage_end_ - sim_.time();
    // A stage already at its end (zero duration, or a step that landed on it) ends without a step.
    if (remaining <= 1e-12 * std::max(1.0, std::abs(stage_end_))) {
        end_stage();
        return;
    }
    if (sim_.steps() % kTimeStepRefresh == 0) refresh_time_step();
    // The last step of a stage is shortened (or a near-multiple stretched by < 1e-6) so the stage
    // ends exactly on time.
    const bool last = remaining <= dt_ * (1.0 + 1e-6);
    sim_.advance(last ? remaining : dt_, true);
    if (last) end_stage();
}

void Stepper::end_stage() {
    const auto& stages = sim_.config().stages;
    sim_.set_time(stage_end_);
    const std::size_t ended = stage_;
    // The callback sees the state of the stage's end; the next stage begins after it, also when it
    // throws (the error then goes on to the caller, and stepping can go on).
    std::exception_ptr error;
    if (on_stage_end) {
        try {
            on_stage_end(ended);
        } catch (...) {
            error = std::current_exception();
        }
    }
    if (stage_ + 1 < stages.size()) {
        ++stage_;
        sim_.begin_stage(stage_, stage_end_);
        stage_end_ = stage_end_ + stages[stage_].duration;
    } else {
        finished_ = true;
    }
    if (error) std::rethrow_exception(error);
}

// The run's refresh (driver/time_step_control.hpp), so the stepper takes the run's steps.
void Stepper::refresh_time_step() {
    dt_ = refreshed_time_step(sim_, dt_, explicit_dt_, warned_above_bound_);
}

}  // namespace sdem
