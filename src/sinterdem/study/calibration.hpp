// The calibration of `sinterdem calibrate` (study/calibrate.hpp): its state and steps, whose
// definitions lie in the files named after them (calibrate.cpp: checks and the run as a whole;
// calibration_runs.cpp: the cached runs; calibration_search.cpp: the optimizer and the
// sensitivity; calibration_report.cpp: the table and the report).
#pragma once

#include <nlopt.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "sinterdem/driver/run.hpp"
#include "sinterdem/io/case_reader.hpp"
#include "sinterdem/output/run_folder.hpp"
#include "sinterdem/study/calibrate.hpp"
#include "sinterdem/study/calibration_score.hpp"
#include "sinterdem/study/calibration_spec.hpp"

namespace sdem::calibration {

namespace fs = std::filesystem;

// Thrown when a signal stops the calibration between runs; CODE is the exit code.
struct Interrupted {
    int code;
};

class Calibration {
  public:
    Calibration(const CalibrateOptions& o, Spec spec) : o_(o), s_(std::move(spec)), dir_(o.out_dir) {}

    int run();

  private:
    // The overrides of a run at physical values X.
    std::vector<std::string> overrides_for(const std::vector<double>& x) const {
        std::vector<std::string> out = s_.overrides;
        for (std::size_t i = 0; i < x.size(); ++i)
            out.push_back(fmt::format("{}={}", s_.parameters[i].key, x[i]));
        return out;
    }

    Case case_for(const std::vector<std::string>& overrides) const {
        Case c = read_case(o_.case_path, overrides, "calibrate");
        if (s_.stop_after) {
            const auto it = std::find_if(c.stages.begin(), c.stages.end(),
                                         [&](const StageConfig& st) { return st.name == *s_.stop_after; });
            c.stages.erase(it + 1, c.stages.end());
        }
        return c;
    }

    // A point: its physical values, the overrides of its run and the hash that names it.
    struct Point {
        std::vector<double> x;
        std::vector<std::string> overrides;
        std::string hash;
    };
    Point point_at(const std::vector<double>& u) const;
    RunOptions run_options(const fs::path& run_dir) const;

    void validate();
    void prefetch(const std::vector<std::vector<double>>& points, const std::string& phase);
    Evaluation evaluate(const std::vector<double>& u, const std::string& phase);
    void write_table();
    void write_record(const Evaluation& e);
    std::optional<Evaluation> read_record(const std::string& hash, const std::vector<double>& u);
    void optimize();
    void sensitivity();
    void write_report(int plots);

    static double objective_thunk(unsigned n, const double* u, double* grad, void* self);

    const CalibrateOptions& o_;
    Spec s_;
    fs::path dir_;
    std::optional<RunFolder> folder_;
    std::string case_text_;
    std::vector<Evaluation> evals_;
    std::map<std::string, std::size_t> seen_;  // hash -> first evaluation
    int runs_done_ = 0, cache_hits_ = 0;
    int jobs_ = 1;
    int case_threads_ = 0;              // [simulation].threads of the case
    std::set<std::string> prefetched_;  // hashes run ahead this time (they count as new runs)
    bool columns_checked_ = false;
    std::exception_ptr error_;
    nlopt_opt current_ = nullptr;
    std::string phase_ = "local";
    std::size_t best_ = 0;
    // Sensitivity at the optimum: d residual / d u per parameter, and d value / d u per target.
    std::vector<std::vector<double>> jac_, dvalue_;
    std::vector<std::string> warnings_;
};

}  // namespace sdem::calibration
