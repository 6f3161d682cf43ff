#include "sinterdem/study/calibration_score.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"

namespace sdem::calibration {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> csv_fields(const std::string& line) {
    std::vector<std::string> out(1);
    bool quoted = false;
    for (char ch : line) {
        if (ch == '"')
            quoted = !quoted;
        else if (ch == ',' && !quoted)
            out.emplace_back();
        else if (ch != '\r')
            out.back() += ch;
    }
    return out;
}

// history.csv as its header and numeric columns (non-numbers read as NaN).
struct History {
    std::vector<std::string> names;
    std::map<std::string, std::vector<double>> columns;
};

History read_history(const fs::path& file) {
    History h;
    std::ifstream in(file);
    std::string line;
    if (!std::getline(in, line)) return h;
    h.names = csv_fields(line);
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        const auto f = csv_fields(line);
        for (std::size_t k = 0; k < h.names.size(); ++k) {
            double v = std::numeric_limits<double>::quiet_NaN();
            if (k < f.size()) {
                char* end = nullptr;
                v = std::strtod(f[k].c_str(), &end);
                if (end == f[k].c_str()) v = std::numeric_limits<double>::quiet_NaN();
            }
            h.columns[h.names[k]].push_back(v);
        }
    }
    return h;
}

double summary_value(const nlohmann::json& root, const Target& g, const Spec& s) {
    const nlohmann::json* cur = &root;
    std::string at;
    for (const SummaryStep& step : g.path) {
        if (!step.key.empty()) {
            if (!cur->is_object() || !cur->contains(step.key)) {
                std::string have;
                if (cur->is_object())
                    for (const auto& [k, v] : cur->items())
                        have += fmt::format("{}{}", have.empty() ? "" : ", ", k);
                bad(s, g.line, "target.summary",
                    fmt::format("summary.json of the first run has no '{}'{}{}",
                                at.empty() ? step.key : at + "." + step.key,
                                have.empty() ? "" : "; there is: ", have));
            }
            cur = &(*cur)[step.key];
            at = at.empty() ? step.key : fmt::format("{}.{}", at, step.key);
        } else {
            if (!cur->is_array() || step.index >= cur->size())
                bad(s, g.line, "target.summary",
                    fmt::format("summary.json of the first run has no '{}[{}]'{}", at, step.index,
                                cur->is_array() ? fmt::format(" (it has {} elements)", cur->size())
                                                : " (not an array)"));
            cur = &(*cur)[step.index];
            at += fmt::format("[{}]", step.index);
        }
    }
    if (!cur->is_number())
        bad(s, g.line, "target.summary", fmt::format("'{}' in summary.json is not a number", at));
    return cur->get<double>();
}

// Linear interpolation of column Y against T at time X (T increasing, X within it).
double interpolate(const std::vector<double>& t, const std::vector<double>& y, double x) {
    if (t.empty()) return std::numeric_limits<double>::quiet_NaN();
    if (x <= t.front()) return y.front();
    if (x >= t.back()) return y.back();
    const auto hi = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin());
    const std::size_t lo = hi - 1;
    if (t[hi] == t[lo]) return y[hi];
    const double f = (x - t[lo]) / (t[hi] - t[lo]);
    return y[lo] + f * (y[hi] - y[lo]);
}

}  // namespace

void score_run(const Spec& s, const fs::path& run_dir, Evaluation& e) {
    const History h = read_history(run_dir / "history.csv");
    nlohmann::json summary;
    bool have_summary = false;
    e.values.clear();
    e.residuals.clear();
    e.objective = 0.0;
    for (const Target& g : s.targets) {
        const double sw = std::sqrt(g.weight);
        if (g.kind == Target::kSummary) {
            if (!have_summary) {
                std::ifstream in(run_dir / "summary.json");
                summary = nlohmann::json::parse(in, nullptr, false);
                if (summary.is_discarded())
                    throw RuntimeFailure(
                        fmt::format("{} cannot be read", (run_dir / "summary.json").string()));
                have_summary = true;
            }
            const double v = summary_value(summary, g, s);
            e.values.push_back(v);
            e.residuals.push_back(sw * (v - g.value) / g.tolerance);
            continue;
        }
        if (!h.columns.count(g.column))
            bad(s, g.line, "target.column",
                fmt::format("history.csv of {} has no column '{}'", run_dir.string(), g.column));
        const std::vector<double>& t = h.columns.at("time");
        const std::vector<double>& y = h.columns.at(g.column);
        if (g.kind == Target::kPoint) {
            // The last row at or before the target's time (rows are in time order).
            std::size_t k = 0;
            while (k + 1 < t.size() && t[k + 1] <= g.time * (1.0 + 1e-12)) ++k;
            const double v = y.empty() ? std::numeric_limits<double>::quiet_NaN() : y[k];
            e.values.push_back(v);
            e.residuals.push_back(sw * (v - g.value) / g.tolerance);
        } else {
            double sq = 0.0;
            for (const CurvePoint& p : g.curve) {
                const double v = interpolate(t, y, p.time);
                sq += (v - p.value) * (v - p.value);
                e.residuals.push_back(sw * (v - p.value) / g.tolerance);
            }
            e.values.push_back(std::sqrt(sq / static_cast<double>(g.curve.size())));
        }
    }
    for (double r : e.residuals) e.objective += r * r;
    if (!std::isfinite(e.objective))
        throw RuntimeFailure(
            fmt::format("the run in {} gave a target that is not a number", run_dir.string()));
}

}  // namespace sdem::calibration
