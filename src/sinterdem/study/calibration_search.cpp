#include <algorithm>
#include <cmath>
#include <exception>
#include <vector>

#include <fmt/format.h>

#include "sinterdem/study/calibration.hpp"

namespace sdem::calibration {

namespace {

constexpr double kTradeOffCosine = 0.95;

// The first points an NLopt method asks for, recorded by a dry run that answers 0 and stops
// after LIMIT points.
struct PointRecorder {
    std::vector<std::vector<double>> points;
    std::size_t limit = 0;
    nlopt_opt opt = nullptr;
};

double record_point(unsigned n, const double* u, double*, void* data) {
    auto* r = static_cast<PointRecorder*>(data);
    r->points.emplace_back(u, u + n);
    if (r->points.size() >= r->limit) nlopt_force_stop(r->opt);
    return 0.0;
}

}  // namespace

double Calibration::objective_thunk(unsigned n, const double* u, double*, void* self) {
    auto* c = static_cast<Calibration*>(self);
    try {
        return c->evaluate(std::vector<double>(u, u + n), c->phase_).objective;
    } catch (...) {
        c->error_ = std::current_exception();
        nlopt_force_stop(c->current_);
        return 0.0;
    }
}

void Calibration::optimize() {
    const unsigned n = static_cast<unsigned>(s_.parameters.size());
    std::vector<double> u(n), lb(n, 0.0), ub(n, 1.0);
    for (unsigned i = 0; i < n; ++i) u[i] = s_.parameters[i].start;
    const int budget = o_.budget.value_or(s_.budget);
    int local_budget = budget;
    nlopt_srand(20240501);  // fixed seed: a stochastic method would repeat its sequence
    auto make = [&](nlopt_algorithm algorithm, int maxeval, bool global, nlopt_func f, void* data) {
        nlopt_opt opt = nlopt_create(algorithm, n);
        nlopt_set_lower_bounds(opt, lb.data());
        nlopt_set_upper_bounds(opt, ub.data());
        nlopt_set_min_objective(opt, f, data);
        nlopt_set_maxeval(opt, maxeval);
        nlopt_set_xtol_abs1(opt, s_.xtol);
        if (!global) {
            std::vector<double> step(n);
            for (unsigned i = 0; i < n; ++i) step[i] = std::min(0.25, std::max(u[i], 1.0 - u[i]) / 2.0);
            nlopt_set_initial_step(opt, step.data());
        }
        return opt;
    };
    auto run_method = [&](nlopt_algorithm algorithm, int maxeval, bool global) {
        phase_ = global ? "global" : "local";
        if (jobs_ > 1) {
            // The first 2n + 1 points of BOBYQA (its first quadratic model: the start and a step
            // either way along each axis) and of DIRECT-L (the centre and a third either way along
            // each axis) do not depend on the values found there: a dry run with the same settings
            // names them, and they are run ahead.
            PointRecorder r;
            r.limit = std::min<std::size_t>(static_cast<std::size_t>(maxeval), 2 * n + 1);
            r.opt = make(algorithm, maxeval, global, &record_point, &r);
            std::vector<double> u0 = u;
            double f0 = 0.0;
            nlopt_optimize(r.opt, u0.data(), &f0);
            nlopt_destroy(r.opt);
            prefetch(r.points, phase_);
        }
        nlopt_opt opt = make(algorithm, maxeval, global, &Calibration::objective_thunk, this);
        current_ = opt;
        double f = 0.0;
        nlopt_optimize(opt, u.data(), &f);
        nlopt_destroy(opt);
        current_ = nullptr;
        if (error_) std::rethrow_exception(error_);
        u = evals_[best_].u;
    };
    if (s_.method == "global") {
        const int global_budget = std::max(1, budget / 2);
        local_budget = budget - global_budget;
        run_method(NLOPT_GN_DIRECT_L, global_budget, true);
    }
    if (local_budget > 0) run_method(NLOPT_LN_BOBYQA, local_budget, false);
}

void Calibration::sensitivity() {
    // Forward differences in the normalized space at the best point (backward where the step would
    // leave [0, 1]); extra runs beyond the budget.
    const Evaluation best = evals_[best_];
    const std::size_t n = s_.parameters.size();
    jac_.assign(n, {});
    dvalue_.assign(n, {});
    phase_ = "sensitivity";
    std::vector<std::vector<double>> points(n, best.u);
    std::vector<double> steps(n);
    for (std::size_t i = 0; i < n; ++i) {
        steps[i] = best.u[i] + s_.sensitivity_step <= 1.0 ? s_.sensitivity_step : -s_.sensitivity_step;
        points[i][i] += steps[i];
    }
    prefetch(points, phase_);
    for (std::size_t i = 0; i < n; ++i) {
        const double h = steps[i];
        const Evaluation e = evaluate(points[i], phase_);
        for (std::size_t k = 0; k < e.residuals.size(); ++k)
            jac_[i].push_back((e.residuals[k] - best.residuals[k]) / h);
        for (std::size_t k = 0; k < e.values.size(); ++k)
            dvalue_[i].push_back((e.values[k] - best.values[k]) / h);
    }
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            double dot = 0.0, ni = 0.0, nj = 0.0;
            for (std::size_t k = 0; k < jac_[i].size(); ++k) {
                dot += jac_[i][k] * jac_[j][k];
                ni += jac_[i][k] * jac_[i][k];
                nj += jac_[j][k] * jac_[j][k];
            }
            if (ni == 0.0 || nj == 0.0) {
                warnings_.push_back(
                    fmt::format("the targets do not depend on {}: it is not determined by them",
                                s_.parameters[ni == 0.0 ? i : j].key));
                continue;
            }
            const double cosine = dot / std::sqrt(ni * nj);
            if (std::fabs(cosine) > kTradeOffCosine)
                warnings_.push_back(
                    fmt::format("{} and {} trade off against each other (|cos| = {:.3f} between their "
                                "effects on the targets): "
                                "the targets fix a combination of the two, not each",
                                s_.parameters[i].key, s_.parameters[j].key, std::fabs(cosine)));
        }
}

}  // namespace sdem::calibration
