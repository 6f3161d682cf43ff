#include <string>
#include <string_view>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/output/csv.hpp"
#include "sinterdem/study/calibration.hpp"

namespace sdem::calibration {

namespace {

std::string md_number(double v) {
    return fmt::format("{:.6g}", v);
}

}  // namespace

void Calibration::write_table() {
    std::string csv;
    csv_append(csv, "run");
    csv_append(csv, "phase");
    csv_append(csv, "folder");
    for (const Parameter& p : s_.parameters) csv_append(csv, std::string_view(p.key));
    for (const Target& g : s_.targets) csv_append(csv, std::string_view(g.label));
    csv_append(csv, "objective");
    csv += '\n';
    for (std::size_t k = 0; k < evals_.size(); ++k) {
        const Evaluation& e = evals_[k];
        csv_append(csv, static_cast<int>(k + 1));
        csv_append(csv, std::string_view(e.phase));
        csv_append(csv, std::string_view("runs/" + e.hash));
        for (double v : e.x) csv_append(csv, v);
        for (double v : e.values) csv_append(csv, v);
        csv_append(csv, e.objective);
        csv += '\n';
    }
    folder_->record("calibration.csv");
    write_file_atomically(folder_->path("calibration.csv"), csv);
}

void Calibration::write_report(int plots) {
    const Evaluation& b = evals_[best_];
    nlohmann::json j;
    j["case"] = o_.case_path;
    j["spec"] = s_.path;
    j["method"] = s_.method;
    j["best_run"] = static_cast<int>(best_ + 1);
    j["best_folder"] = "runs/" + b.hash;
    j["parameters"] = nlohmann::json::array();
    for (std::size_t i = 0; i < s_.parameters.size(); ++i) {
        const Parameter& p = s_.parameters[i];
        j["parameters"].push_back({{"key", p.key},
                                   {"min", p.min},
                                   {"max", p.max},
                                   {"scale", p.log ? "log" : "linear"},
                                   {"start", to_physical(p, p.start)},
                                   {"best", b.x[i]}});
    }
    j["targets"] = nlohmann::json::array();
    for (std::size_t k = 0; k < s_.targets.size(); ++k) {
        const Target& g = s_.targets[k];
        nlohmann::json t = {
            {"label", g.label}, {"weight", g.weight}, {"tolerance", g.tolerance}, {"best", b.values[k]}};
        if (g.kind == Target::kSummary)
            t.update({{"kind", "summary"}, {"summary", g.summary}, {"value", g.value}});
        if (g.kind == Target::kPoint)
            t.update({{"kind", "point"}, {"column", g.column}, {"time", g.time}, {"value", g.value}});
        if (g.kind == Target::kCurve) {
            nlohmann::json pts = nlohmann::json::array();
            for (const CurvePoint& p : g.curve) pts.push_back({p.time, p.value});
            t.update({{"kind", "curve"}, {"column", g.column}, {"file", g.file}, {"curve", pts}});
        }
        j["targets"].push_back(t);
    }
    if (!jac_.empty()) {
        j["sensitivity"] = dvalue_;
        j["residual_jacobian"] = jac_;
    }
    j["warnings"] = warnings_;
    folder_->record("calibration.json");
    write_file_atomically(folder_->path("calibration.json"), j.dump(2) + "\n");

    std::string md = "# Calibration\n\n";
    md += fmt::format(
        "Case `{}`, spec `{}`; {} runs in `calibration.csv` ({} new this time, {} from the cache); "
        "method {}.\n\n",
        o_.case_path, s_.path, evals_.size(), runs_done_, cache_hits_,
        s_.method == "global" ? "NLopt DIRECT-L, then BOBYQA" : "NLopt BOBYQA");
    md += fmt::format("Best: run {} (`runs/{}`), objective {}. `best.toml` is its resolved case.\n\n",
                      best_ + 1, b.hash, md_number(b.objective));
    md += "## Fitted parameters\n\n| key | min | max | scale | start | fitted |\n|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < s_.parameters.size(); ++i) {
        const Parameter& p = s_.parameters[i];
        md += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", p.key, md_number(p.min), md_number(p.max),
                          p.log ? "log" : "linear", md_number(to_physical(p, p.start)), md_number(b.x[i]));
    }
    md += "\nThe same run from the case file: `sinterdem run CASE";
    for (const std::string& ov : overrides_for(b.x)) md += fmt::format(" --set '{}'", ov);
    md += "`.\n\n## Targets\n\n| target | measured | fitted | tolerance | weight |\n|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < s_.targets.size(); ++k) {
        const Target& g = s_.targets[k];
        if (g.kind == Target::kCurve)
            md += fmt::format("| `{}` | curve of {} points | RMS deviation {} | {} | {} |\n", g.label,
                              g.curve.size(), md_number(b.values[k]), md_number(g.tolerance),
                              md_number(g.weight));
        else
            md += fmt::format("| `{}` | {} | {} | {} | {} |\n", g.label, md_number(g.value),
                              md_number(b.values[k]), md_number(g.tolerance), md_number(g.weight));
    }
    if (!jac_.empty()) {
        md += fmt::format(
            "\n## Sensitivity at the optimum\n\nChange of each target per unit of each parameter in "
            "the normalized space (0 to 1 over its range, logarithmic for log scales), from one extra "
            "run per parameter at a step of {}:\n\n| target |",
            s_.sensitivity_step);
        for (const Parameter& p : s_.parameters) md += fmt::format(" d/d `{}` |", p.key);
        md += "\n|---|";
        for (std::size_t i = 0; i < s_.parameters.size(); ++i) md += "---|";
        md += "\n";
        for (std::size_t k = 0; k < s_.targets.size(); ++k) {
            md += fmt::format("| `{}`{} |", s_.targets[k].label,
                              s_.targets[k].kind == Target::kCurve ? " (RMS)" : "");
            for (std::size_t i = 0; i < s_.parameters.size(); ++i)
                md += fmt::format(" {} |", md_number(dvalue_[i][k]));
            md += "\n";
        }
    }
    if (!warnings_.empty()) {
        md += "\n## Warnings\n\n";
        for (const std::string& w : warnings_) md += fmt::format("- WARNING: {}\n", w);
    }
    md += "\n## Plots\n\n";
    if (plots == kExitOk) {
        md += "![objective](plots/calibration_objective.png)\n\n";
        for (std::size_t k = 0; k < s_.targets.size(); ++k)
            md += fmt::format("![{0}](plots/calibration_target_{1}.png)\n\n", s_.targets[k].label, k + 1);
    } else {
        md += "The plots could not be made (see the messages of the run).\n";
    }
    folder_->record("calibration.md");
    write_file_atomically(folder_->path("calibration.md"), md);
}

}  // namespace sdem::calibration
