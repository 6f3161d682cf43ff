// The calibration spec (docs/calibration.md): the parameters to fit, within their bounds and on
// their scales, the targets to match, and the optimizer's settings; read and checked by read_spec.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace sdem::calibration {

constexpr double kDefaultRelativeTolerance = 0.01;  // of |value|, or of the curve's largest |value|
constexpr int kDefaultBudget = 60;

struct Parameter {
    std::string key;
    double min = 0.0, max = 0.0;
    bool log = false;
    double start = 0.0;  // normalized
    int line = 0;
};

struct CurvePoint {
    double time = 0.0, value = 0.0;
};

struct SummaryStep {
    std::string key;  // a member name, or empty for an index
    std::size_t index = 0;
};

struct Target {
    enum Kind { kPoint, kCurve, kSummary } kind = kPoint;
    std::string label;
    std::string column;  // kPoint, kCurve
    double time = 0.0;   // kPoint
    std::string summary;
    std::vector<SummaryStep> path;  // kSummary
    double value = 0.0;             // kPoint, kSummary
    std::string file;               // kCurve
    std::vector<CurvePoint> curve;  // kCurve
    double weight = 1.0, tolerance = 0.0;
    int line = 0;
};

struct Spec {
    std::string path;
    std::vector<Parameter> parameters;
    std::vector<Target> targets;
    std::optional<std::string> stop_after;
    std::vector<std::string> overrides;
    std::string method = "local";
    int budget = kDefaultBudget;
    double xtol = 1e-4;
    bool sensitivity = true;
    double sensitivity_step = 0.02;
};

// The spec at PATH; throws InputError naming the line and key of what is wrong.
Spec read_spec(const std::string& path);

// An input error in spec S at LINE, naming KEY.
[[noreturn]] void bad(const Spec& s, int line, const std::string& key, const std::string& message);

// A parameter's physical value at normalized U in [0, 1] (clamped), and back.
double to_physical(const Parameter& p, double u);
double to_normalized(const Parameter& p, double x);

}  // namespace sdem::calibration
