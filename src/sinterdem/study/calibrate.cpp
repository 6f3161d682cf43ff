#include "sinterdem/study/calibrate.hpp"

#include <nlopt.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"
#include "sinterdem/driver/checkpoint.hpp"
#include "sinterdem/driver/run.hpp"
#include "sinterdem/io/case_reader.hpp"
#include "sinterdem/output/atomic_file.hpp"
#include "sinterdem/output/csv.hpp"
#include "sinterdem/output/run_folder.hpp"
#include "sinterdem/study/report_tool.hpp"

namespace sdem {

namespace fs = std::filesystem;

namespace {

constexpr double kDefaultRelativeTolerance = 0.01;  // of |value|, or of the curve's largest |value|
constexpr int kDefaultBudget = 60;
constexpr double kTradeOffCosine = 0.95;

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

// One evaluated point: what the run gave and where it is.
struct Evaluation {
    std::vector<double> u, x;       // normalized and physical parameter values
    std::vector<double> values;     // per target: the simulated value (curves: RMS deviation)
    std::vector<double> residuals;  // every scaled residual sqrt(w) (sim - value) / tolerance
    double objective = 0.0;
    std::string hash, phase;
    bool cached = false;
};

struct Interrupted {
    int code;
};

[[noreturn]] void bad(const Spec& s, int line, const std::string& key, const std::string& message) {
    throw InputError(input_error_message(s.path, line, key, message));
}

int line_of(const toml::node& n) {
    return static_cast<int>(n.source().begin.line);
}

double number_at(const Spec& s, const toml::table& t, const std::string& key, const std::string& shown) {
    const toml::node* n = t.get(key);
    if (!n) bad(s, line_of(t), shown, "missing; expected a number");
    const auto v = n->value<double>();
    if (!v || !std::isfinite(*v) || n->is_boolean()) bad(s, line_of(*n), shown, "expected a finite number");
    return *v;
}

std::string string_at(const Spec& s, const toml::table& t, const std::string& key, const std::string& shown) {
    const toml::node* n = t.get(key);
    if (!n) return {};
    const auto v = n->value<std::string>();
    if (!v || v->empty()) bad(s, line_of(*n), shown, "expected a non-empty string");
    return *v;
}

void only_keys(const Spec& s, const toml::table& t, const std::string& where,
               std::initializer_list<const char*> keys) {
    for (const auto& [k, v] : t) {
        const std::string name(k.str());
        if (std::none_of(keys.begin(), keys.end(), [&](const char* a) { return name == a; })) {
            std::string list;
            for (const char* a : keys) list += fmt::format("{}{}", list.empty() ? "" : ", ", a);
            bad(s, line_of(v), where + "." + name, "unknown key; expected one of " + list);
        }
    }
}

// "snapshots.sintering.macro_stress.total[0][0]": member names joined by dots (a name with dots
// or brackets in double quotes), each followed by any number of [INDEX].
std::vector<SummaryStep> parse_summary_path(const Spec& s, int line, const std::string& shown,
                                            const std::string& p) {
    std::vector<SummaryStep> out;
    std::size_t i = 0;
    const std::string expected =
        "expected a summary.json path such as snapshots.sintering.macro_stress.total[0][0]";
    while (i < p.size()) {
        std::string name;
        if (p[i] == '"') {
            const auto end = p.find('"', i + 1);
            if (end == std::string::npos)
                bad(s, line, shown, "an unterminated quote in '" + p + "'; " + expected);
            name = p.substr(i + 1, end - i - 1);
            i = end + 1;
        } else {
            while (i < p.size() && p[i] != '.' && p[i] != '[') name += p[i++];
        }
        if (name.empty()) bad(s, line, shown, "an empty member name in '" + p + "'; " + expected);
        out.push_back({name, 0});
        while (i < p.size() && p[i] == '[') {
            const auto end = p.find(']', i);
            const std::string digits =
                end == std::string::npos ? std::string() : p.substr(i + 1, end - i - 1);
            if (digits.empty() || digits.size() > 9 ||
                digits.find_first_not_of("0123456789") != std::string::npos)
                bad(s, line, shown, "a bad index in '" + p + "'; " + expected);
            out.push_back({"", static_cast<std::size_t>(std::stoul(digits))});
            i = end + 1;
        }
        if (i < p.size()) {
            if (p[i] != '.' || i + 1 == p.size())
                bad(s, line, shown, "unexpected '" + p.substr(i) + "'; " + expected);
            ++i;
        }
    }
    if (out.empty()) bad(s, line, shown, expected);
    return out;
}

std::vector<CurvePoint> read_curve(const Spec& s, int line, const std::string& shown, const fs::path& file) {
    std::ifstream in(file);
    if (!in) bad(s, line, shown, fmt::format("the curve file {} cannot be read", file.string()));
    std::vector<CurvePoint> out;
    std::string text;
    int n = 0;
    while (std::getline(in, text)) {
        ++n;
        if (!text.empty() && text.back() == '\r') text.pop_back();
        if (text.find_first_not_of(" \t") == std::string::npos) continue;
        const auto comma = text.find(',');
        const std::string expected = "expected a row 'time,value' of two finite numbers";
        if (n == 1 && (text.find("time") != std::string::npos)) {
            if (comma == std::string::npos || text.substr(comma + 1).find("value") == std::string::npos)
                throw InputError(input_error_message(file.string(), n, "header",
                                                     "expected the header 'time,value', got '" + text + "'"));
            continue;
        }
        CurvePoint p;
        std::size_t used_t = 0, used_v = 0;
        bool ok = comma != std::string::npos && text.find(',', comma + 1) == std::string::npos;
        try {
            if (ok) {
                const std::string a = text.substr(0, comma), b = text.substr(comma + 1);
                p.time = std::stod(a, &used_t);
                p.value = std::stod(b, &used_v);
                ok = a.find_first_not_of(" \t", used_t) == std::string::npos &&
                     b.find_first_not_of(" \t", used_v) == std::string::npos && std::isfinite(p.time) &&
                     std::isfinite(p.value);
            }
        } catch (const std::exception&) {
            ok = false;
        }
        if (!ok)
            throw InputError(input_error_message(file.string(), n, "row", expected + ", got '" + text + "'"));
        if (p.time < 0.0)
            throw InputError(
                input_error_message(file.string(), n, "time", "expected a time >= 0 s, got " + text));
        if (!out.empty() && p.time <= out.back().time)
            throw InputError(
                input_error_message(file.string(), n, "time",
                                    fmt::format("expected times increasing row by row, got {} after {}",
                                                p.time, out.back().time)));
        out.push_back(p);
    }
    if (out.empty()) bad(s, line, shown, fmt::format("the curve file {} has no rows", file.string()));
    return out;
}

Spec read_spec(const std::string& path) {
    Spec s;
    s.path = path;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(input_error_message(path, 0, "", "the calibration spec cannot be read"));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    toml::table root;
    try {
        root = toml::parse(text, std::string_view(path));
    } catch (const toml::parse_error& e) {
        throw InputError(input_error_message(path, static_cast<int>(e.source().begin.line), "",
                                             fmt::format("TOML syntax error: {}", e.description())));
    }
    only_keys(s, root, "", {"parameter", "target", "run", "optimizer"});
    const fs::path dir = fs::path(path).parent_path();

    const toml::array* params = root.get_as<toml::array>("parameter");
    if (!params || params->empty() || !params->is_array_of_tables())
        bad(s, 1, "parameter", "expected at least one [[parameter]] table");
    std::set<std::string> keys;
    for (std::size_t k = 0; k < params->size(); ++k) {
        const toml::table& t = *params->get(k)->as_table();
        const std::string where = fmt::format("parameter[{}]", k);
        only_keys(s, t, where, {"key", "min", "max", "scale"});
        Parameter p;
        p.line = line_of(t);
        p.key = string_at(s, t, "key", where + ".key");
        if (p.key.empty()) bad(s, p.line, where + ".key", "missing; expected a --set key");
        if (!keys.insert(p.key).second) bad(s, p.line, where + ".key", "'" + p.key + "' is fitted twice");
        p.min = number_at(s, t, "min", where + ".min");
        p.max = number_at(s, t, "max", where + ".max");
        if (!(p.min < p.max))
            bad(s, p.line, where + ".min",
                fmt::format("expected min < max, got min = {} and max = {}", p.min, p.max));
        const std::string scale = string_at(s, t, "scale", where + ".scale");
        if (!scale.empty() && scale != "linear" && scale != "log")
            bad(s, line_of(*t.get("scale")), where + ".scale",
                "expected \"linear\" or \"log\", got \"" + scale + "\"");
        p.log = scale == "log";
        if (p.log && p.min <= 0.0)
            bad(s, p.line, where + ".min", fmt::format("scale = \"log\" needs min > 0, got {}", p.min));
        s.parameters.push_back(p);
    }

    const toml::array* targets = root.get_as<toml::array>("target");
    if (!targets || targets->empty() || !targets->is_array_of_tables())
        bad(s, 1, "target", "expected at least one [[target]] table");
    for (std::size_t k = 0; k < targets->size(); ++k) {
        const toml::table& t = *targets->get(k)->as_table();
        const std::string where = fmt::format("target[{}]", k);
        only_keys(s, t, where, {"column", "time", "value", "file", "summary", "weight", "tolerance", "name"});
        Target g;
        g.line = line_of(t);
        g.column = string_at(s, t, "column", where + ".column");
        g.summary = string_at(s, t, "summary", where + ".summary");
        g.file = string_at(s, t, "file", where + ".file");
        if (g.column.empty() == g.summary.empty())
            bad(s, g.line, where, "expected either a history.csv 'column' or a summary.json 'summary' path");
        if (!g.summary.empty()) {
            g.kind = Target::kSummary;
            if (t.contains("time") || t.contains("file"))
                bad(s, g.line, where, "a 'summary' target takes a 'value' only, no 'time' or 'file'");
            g.path = parse_summary_path(s, g.line, where + ".summary", g.summary);
            g.value = number_at(s, t, "value", where + ".value");
            g.label = g.summary;
        } else if (!g.file.empty()) {
            g.kind = Target::kCurve;
            if (t.contains("time") || t.contains("value"))
                bad(s, g.line, where,
                    "a curve target ('file') takes its times and values from the file, no 'time' "
                    "or 'value'");
            const fs::path f = fs::path(g.file).is_absolute() ? fs::path(g.file) : dir / g.file;
            g.curve = read_curve(s, line_of(*t.get("file")), where + ".file", f);
            g.label = fmt::format("{}({})", g.column, fs::path(g.file).filename().string());
        } else {
            g.kind = Target::kPoint;
            g.time = number_at(s, t, "time", where + ".time");
            g.value = number_at(s, t, "value", where + ".value");
            g.label = fmt::format("{}@{}", g.column, g.time);
        }
        if (const std::string name = string_at(s, t, "name", where + ".name"); !name.empty()) g.label = name;
        if (t.contains("weight")) {
            g.weight = number_at(s, t, "weight", where + ".weight");
            if (!(g.weight > 0.0))
                bad(s, g.line, where + ".weight", fmt::format("expected > 0, got {}", g.weight));
        }
        if (t.contains("tolerance")) {
            g.tolerance = number_at(s, t, "tolerance", where + ".tolerance");
            if (!(g.tolerance > 0.0))
                bad(s, g.line, where + ".tolerance", fmt::format("expected > 0, got {}", g.tolerance));
        } else {
            double scale = std::fabs(g.value);
            for (const CurvePoint& p : g.curve) scale = std::max(scale, std::fabs(p.value));
            g.tolerance = kDefaultRelativeTolerance * scale;
            if (!(g.tolerance > 0.0))
                bad(s, g.line, where + ".tolerance",
                    "the target value is 0, so the default tolerance (1 % of it) is 0; give a tolerance > 0");
        }
        for (const Target& other : s.targets)
            if (other.label == g.label) bad(s, g.line, where, "two targets are both named '" + g.label + "'");
        s.targets.push_back(std::move(g));
    }

    if (const toml::node* r = root.get("run")) {
        const toml::table* t = r->as_table();
        if (!t) bad(s, line_of(*r), "run", "expected a table [run]");
        only_keys(s, *t, "run", {"stop_after", "overrides"});
        const std::string stop = string_at(s, *t, "stop_after", "run.stop_after");
        if (!stop.empty()) s.stop_after = stop;
        if (const toml::node* o = t->get("overrides")) {
            const toml::array* a = o->as_array();
            if (!a) bad(s, line_of(*o), "run.overrides", "expected an array of \"KEY=VALUE\" strings");
            for (const toml::node& e : *a) {
                const auto v = e.value<std::string>();
                if (!v) bad(s, line_of(e), "run.overrides", "expected an array of \"KEY=VALUE\" strings");
                s.overrides.push_back(*v);
            }
        }
    }
    if (const toml::node* r = root.get("optimizer")) {
        const toml::table* t = r->as_table();
        if (!t) bad(s, line_of(*r), "optimizer", "expected a table [optimizer]");
        only_keys(s, *t, "optimizer", {"method", "budget", "xtol", "sensitivity", "sensitivity_step"});
        if (t->contains("method")) {
            s.method = string_at(s, *t, "method", "optimizer.method");
            if (s.method != "local" && s.method != "global")
                bad(s, line_of(*t->get("method")), "optimizer.method",
                    "expected \"local\" or \"global\", got \"" + s.method + "\"");
        }
        if (t->contains("budget")) {
            const auto b = t->get("budget")->value<std::int64_t>();
            if (!b || *b < 1 || *b > 100000)
                bad(s, line_of(*t->get("budget")), "optimizer.budget", "expected an integer 1..100000");
            s.budget = static_cast<int>(*b);
        }
        if (t->contains("xtol")) {
            s.xtol = number_at(s, *t, "xtol", "optimizer.xtol");
            if (!(s.xtol > 0.0 && s.xtol < 1.0))
                bad(s, line_of(*t->get("xtol")), "optimizer.xtol",
                    "expected 0 < xtol < 1 (normalized space)");
        }
        if (t->contains("sensitivity")) {
            const auto b = t->get("sensitivity")->value<bool>();
            if (!b || !t->get("sensitivity")->is_boolean())
                bad(s, line_of(*t->get("sensitivity")), "optimizer.sensitivity", "expected true or false");
            s.sensitivity = *b;
        }
        if (t->contains("sensitivity_step")) {
            s.sensitivity_step = number_at(s, *t, "sensitivity_step", "optimizer.sensitivity_step");
            if (!(s.sensitivity_step > 0.0 && s.sensitivity_step <= 0.5))
                bad(s, line_of(*t->get("sensitivity_step")), "optimizer.sensitivity_step",
                    "expected 0 < sensitivity_step <= 0.5 (normalized space)");
        }
    }
    return s;
}

double to_physical(const Parameter& p, double u) {
    u = std::clamp(u, 0.0, 1.0);
    if (p.log) return std::exp(std::log(p.min) + u * (std::log(p.max) - std::log(p.min)));
    return p.min + u * (p.max - p.min);
}

double to_normalized(const Parameter& p, double x) {
    if (p.log) return (std::log(x) - std::log(p.min)) / (std::log(p.max) - std::log(p.min));
    return (x - p.min) / (p.max - p.min);
}

std::string hex64(std::uint64_t h) {
    return fmt::format("{:016x}", h);
}

std::uint64_t fnv1a(std::string_view text) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char ch : text) {
        h ^= ch;
        h *= 1099511628211ull;
    }
    return h;
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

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

// Runs C; a checkpoint that cannot be resumed (damaged) starts the run afresh.
int run_resuming(const Case& c, RunOptions ro) {
    try {
        return run_case(c, ro);
    } catch (const InputError&) {
        if (!ro.resume) throw;
        ro.resume = false;
        ro.force = true;
        return run_case(c, ro);
    }
}

// Starts C in a child process of its own process group (a terminal's Ctrl-C reaches it only as
// passed on by the parent, once) and returns its id; the child exits with the run's code.
pid_t start_run_process(const Case& c, const RunOptions& ro) {
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0)
        throw RuntimeFailure(
            fmt::format("cannot start a process for the run in {}: {}", ro.out_dir, std::strerror(errno)));
    if (pid == 0) {
        ::setpgid(0, 0);
        int code = kExitRuntime;
        try {
            code = run_resuming(c, ro);
        } catch (const InputError& e) {
            fmt::print(stderr, "sinterdem: {}\n", e.what());
            code = kExitInput;
        } catch (const std::exception& e) {
            fmt::print(stderr, "sinterdem: the run in {} failed: {}\n", ro.out_dir, e.what());
        }
        std::fflush(nullptr);
        ::_exit(code);
    }
    ::setpgid(pid, pid);
    return pid;
}

// A run for a child process, and the progress line printed when it starts.
struct ProcessRun {
    Case c;
    RunOptions options;
    std::string announce;
};

// Runs each in its own process, at most JOBS at once, started in the order given; returns their
// exit codes (-1: not started, a signal came first). A signal stops the starting of runs and is
// passed on to the running ones, which stop at their checkpoints.
std::vector<int> run_processes(const std::vector<ProcessRun>& runs, int jobs, bool quiet) {
    std::vector<int> codes(runs.size(), -1);
    std::map<pid_t, std::size_t> running;
    std::size_t next = 0;
    bool passed_on = false;
    for (;;) {
        while (!pending_interrupt() && static_cast<int>(running.size()) < jobs && next < runs.size()) {
            if (!quiet) fmt::print(stderr, "{}", runs[next].announce);
            running[start_run_process(runs[next].c, runs[next].options)] = next;
            ++next;
        }
        if (running.empty()) break;
        bool reaped = false;
        for (auto it = running.begin(); it != running.end();) {
            int status = 0;
            const pid_t r = ::waitpid(it->first, &status, WNOHANG);
            if (r == it->first || (r < 0 && errno == ECHILD)) {
                codes[it->second] = r < 0                 ? kExitRuntime
                                    : WIFEXITED(status)   ? WEXITSTATUS(status)
                                    : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                                          : kExitRuntime;
                it = running.erase(it);
                reaped = true;
            } else {
                ++it;
            }
        }
        if (const int signal = pending_interrupt(); signal && !passed_on) {
            for (const auto& [pid, k] : running) ::kill(pid, signal);
            passed_on = true;
        }
        if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return codes;
}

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
    void score(const fs::path& run_dir, Evaluation& e);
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

void Calibration::validate() {
    // The case, the overrides and every parameter key resolve before any run: each key at both of
    // its bounds, so that a key the reader does not know or whose value is not a number stops here.
    const Case base = read_case(o_.case_path, s_.overrides, "calibrate");
    case_threads_ = base.simulation.threads;
    if (s_.stop_after && std::none_of(base.stages.begin(), base.stages.end(),
                                      [&](const StageConfig& st) { return st.name == *s_.stop_after; })) {
        std::string names;
        for (const StageConfig& st : base.stages)
            names += fmt::format("{}'{}'", names.empty() ? "" : ", ", st.name);
        bad(s_, 0, "run.stop_after",
            fmt::format("the case has no stage '{}'; expected one of {}", *s_.stop_after, names));
    }
    for (Parameter& p : s_.parameters) {
        std::optional<double> now;
        try {
            now = case_number(o_.case_path, s_.overrides, p.key, "calibrate");
            for (double bound : {p.min, p.max}) {
                std::vector<std::string> ov = s_.overrides;
                ov.push_back(fmt::format("{}={}", p.key, bound));
                (void)read_case(o_.case_path, ov, "calibrate");
            }
        } catch (const InputError& e) {
            bad(s_, p.line, "parameter.key", fmt::format("'{}' cannot be fitted: {}", p.key, e.what()));
        }
        // The start: the case's value, or the middle of the range when the case has none inside it.
        p.start =
            now && *now >= p.min && *now <= p.max && (!p.log || *now > 0.0) ? to_normalized(p, *now) : 0.5;
    }
    double end = 0.0;
    for (const StageConfig& st : case_for(s_.overrides).stages) end += st.duration;
    std::set<std::string> columns{"time",
                                  "temperature",
                                  "relative_density",
                                  "sxx",
                                  "syy",
                                  "szz",
                                  "sxy",
                                  "sxz",
                                  "syz",
                                  "sxx_sint",
                                  "syy_sint",
                                  "szz_sint",
                                  "sxx_ve",
                                  "syy_ve",
                                  "szz_ve",
                                  "kinetic_energy",
                                  "contacts",
                                  "necks",
                                  "step",
                                  "time_step",
                                  "elastic_energy",
                                  "kinetic_elastic_ratio",
                                  "unbalanced_force_ratio"};
    for (const WallConfig& w : base.walls) {
        columns.insert(w.name + "_pressure");
        columns.insert(w.name + "_position");
    }
    for (const Target& g : s_.targets) {
        if (g.kind == Target::kSummary) continue;
        if (!columns.count(g.column)) {
            std::string list;
            for (const std::string& c : columns) list += fmt::format("{}{}", list.empty() ? "" : ", ", c);
            bad(s_, g.line, "target.column",
                fmt::format("history.csv has no column '{}'; expected one of {}", g.column, list));
        }
        const double last = g.kind == Target::kPoint ? g.time : g.curve.back().time;
        if (last > end * (1.0 + 1e-12))
            bad(s_, g.line, g.kind == Target::kPoint ? "target.time" : "target.file",
                fmt::format("the target reaches t = {} s but the runs end at t = {} s{}", last, end,
                            s_.stop_after ? " (run.stop_after = '" + *s_.stop_after + "')" : ""));
    }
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

void Calibration::score(const fs::path& run_dir, Evaluation& e) {
    const History h = read_history(run_dir / "history.csv");
    nlohmann::json summary;
    bool have_summary = false;
    e.values.clear();
    e.residuals.clear();
    e.objective = 0.0;
    for (const Target& g : s_.targets) {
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
            const double v = summary_value(summary, g, s_);
            e.values.push_back(v);
            e.residuals.push_back(sw * (v - g.value) / g.tolerance);
            continue;
        }
        if (!h.columns.count(g.column))
            bad(s_, g.line, "target.column",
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

void Calibration::write_record(const Evaluation& e) {
    nlohmann::json j;
    j["parameters"] = nlohmann::json::object();
    for (std::size_t i = 0; i < e.x.size(); ++i) j["parameters"][s_.parameters[i].key] = e.x[i];
    j["values"] = e.values;
    j["residuals"] = e.residuals;
    j["objective"] = e.objective;
    const std::string rel = "runs/" + e.hash + ".json";
    folder_->record(rel);
    write_file_atomically(folder_->path(rel), j.dump(2) + "\n");
}

std::optional<Evaluation> Calibration::read_record(const std::string& hash, const std::vector<double>& u) {
    const fs::path p = dir_ / "runs" / (hash + ".json");
    std::error_code ec;
    if (!fs::exists(p, ec)) return std::nullopt;
    std::ifstream in(p);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.contains("objective") || !j.contains("values") || !j.contains("residuals"))
        return std::nullopt;  // a damaged record: the run is scored again
    Evaluation e;
    e.u = u;
    e.hash = hash;
    e.values = j["values"].get<std::vector<double>>();
    e.residuals = j["residuals"].get<std::vector<double>>();
    e.objective = j["objective"].get<double>();
    if (e.values.size() != s_.targets.size()) return std::nullopt;
    return e;
}

Calibration::Point Calibration::point_at(const std::vector<double>& u) const {
    Point p;
    p.x.resize(u.size());
    for (std::size_t i = 0; i < u.size(); ++i) p.x[i] = to_physical(s_.parameters[i], u[i]);
    p.overrides = overrides_for(p.x);
    // The hash covers everything a run depends on: the case file's text, the overrides (the
    // spec's and the fitted values, printed exactly) and the stage the runs stop after.
    std::string key = case_text_ + "\n--\n" + fs::absolute(o_.case_path).lexically_normal().string() + "\n";
    for (const std::string& ov : p.overrides) key += ov + "\n";
    key += "stop_after=" + s_.stop_after.value_or("") + "\n";
    p.hash = hex64(fnv1a(key));
    return p;
}

RunOptions Calibration::run_options(const fs::path& run_dir) const {
    RunOptions ro;
    ro.out_dir = run_dir.string();
    ro.threads = o_.threads;
    ro.quiet = true;
    std::error_code ec;
    ro.resume = fs::exists(run_dir / kCheckpointPath, ec);
    ro.force = !ro.resume;
    return ro;
}

void Calibration::prefetch(const std::vector<std::vector<double>>& points, const std::string& phase) {
    // Points the optimizer is known to ask next are run ahead, jobs_ at once, into the cache;
    // evaluate() then reads them in the optimizer's order, so the table is the same for any jobs_.
    if (jobs_ < 2) return;
    std::vector<std::pair<Point, std::vector<double>>> todo;
    std::vector<ProcessRun> runs;
    std::set<std::string> queued;
    std::size_t row = evals_.size();
    for (const std::vector<double>& u : points) {
        Point p = point_at(u);
        if (seen_.count(p.hash) || !queued.insert(p.hash).second) continue;
        ++row;
        if (read_record(p.hash, u)) continue;
        const fs::path run_dir = dir_ / "runs" / p.hash;
        ProcessRun r{case_for(p.overrides), run_options(run_dir), ""};
        r.announce = fmt::format("sinterdem calibrate: run {} ({}{}) -> {}\n", row, phase,
                                 r.options.resume ? ", resumed" : "", run_dir.string());
        runs.push_back(std::move(r));
        todo.emplace_back(std::move(p), u);
    }
    if (todo.size() < 2) return;  // nothing to share: evaluate() runs it
    const std::vector<int> codes = run_processes(runs, jobs_, o_.quiet);
    for (std::size_t k = 0; k < todo.size(); ++k) {
        if (codes[k] != kExitOk) continue;  // evaluate() runs it again in turn and reports it
        Evaluation e;
        e.hash = todo[k].first.hash;
        e.u = todo[k].second;
        try {
            score(dir_ / "runs" / e.hash, e);
        } catch (const RuntimeFailure&) {
            continue;  // reported by evaluate() in turn
        }
        write_record(e);
        prefetched_.insert(e.hash);
    }
}

Evaluation Calibration::evaluate(const std::vector<double>& u, const std::string& phase) {
    const Point p = point_at(u);
    const std::vector<double>& x = p.x;
    const std::string& hash = p.hash;
    if (const auto it = seen_.find(hash); it != seen_.end()) {
        Evaluation e = evals_[it->second];
        e.phase = phase;
        e.cached = true;
        return e;  // the same point again this session: no new row
    }
    if (const int signal = pending_interrupt()) throw Interrupted{interrupt_exit_code(signal)};

    const fs::path run_dir = dir_ / "runs" / hash;
    std::optional<Evaluation> cached = read_record(hash, u);
    Evaluation e;
    if (cached && prefetched_.count(hash)) {
        e = *cached;  // run ahead this time
        ++runs_done_;
    } else if (cached) {
        e = *cached;
        e.cached = true;
        ++cache_hits_;
    } else {
        const Case c = case_for(p.overrides);
        const RunOptions ro = run_options(run_dir);
        const std::string announce =
            fmt::format("sinterdem calibrate: run {} ({}{}) -> {}\n", evals_.size() + 1, phase,
                        ro.resume ? ", resumed" : "", run_dir.string());
        int code = kExitOk;
        if (jobs_ > 1) {
            // In a process of its own, so that this one never starts OpenMP threads and can fork.
            code = run_processes({ProcessRun{c, ro, announce}}, 1, o_.quiet)[0];
            if (code < 0) throw Interrupted{interrupt_exit_code(pending_interrupt())};
            if (code == kExitInput)
                throw InputError(fmt::format("the run in {} stopped on bad input (above)", run_dir.string()));
        } else {
            if (!o_.quiet) fmt::print(stderr, "{}", announce);
            code = run_resuming(c, ro);
        }
        if (code == kExitSigint || code == kExitSigterm) throw Interrupted{code};
        if (code != kExitOk)
            throw RuntimeFailure(fmt::format("the run in {} exited with {}", run_dir.string(), code));
        ++runs_done_;
        e.hash = hash;
        e.u = u;
        score(run_dir, e);
        write_record(e);
    }
    e.x = x;
    e.phase = phase;
    seen_[hash] = evals_.size();
    evals_.push_back(e);
    if (e.objective < evals_[best_].objective) best_ = evals_.size() - 1;
    write_table();
    if (!o_.quiet)
        fmt::print(stderr, "sinterdem calibrate: run {}{}: objective {:.6g}\n", evals_.size(),
                   e.cached ? " (cached)" : "", e.objective);
    return e;
}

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

std::string md_number(double v) {
    return fmt::format("{:.6g}", v);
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

bool holds_results(const fs::path& dir) {
    std::error_code ec;
    for (const char* name : {RunFolder::kManifestName, "history.csv", "summary.json", "case.toml",
                             "snapshots", "calibration.csv", "runs"})
        if (fs::exists(fs::symlink_status(dir / name, ec))) return true;
    return false;
}

int Calibration::run() {
    validate();
    case_text_ = read_text(o_.case_path);
    // Runs at once: as many as the cores hold at the threads of each run (0: all cores).
    const int threads = o_.threads.value_or(case_threads_);
    const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    jobs_ = o_.jobs.value_or(threads == 0 ? 1 : std::max(1, cores / threads));
    std::error_code ec;
    if (o_.force && o_.resume) throw InputError("--force and --resume cannot be combined");
    if (fs::exists(dir_ / "history.csv", ec))
        throw InputError(
            fmt::format("{} holds a single run (history.csv); expected a new or a calibration folder "
                        "for --out",
                        dir_.string()));
    if (!o_.force && !o_.resume && holds_results(dir_))
        throw InputError(
            fmt::format("{} holds the results of another calibration; pass --resume to continue it or "
                        "--force to overwrite it",
                        dir_.string()));
    folder_.emplace(RunFolder::prepare(dir_, o_.force, o_.resume));
    fs::create_directories(dir_ / "runs");

    const InterruptScope interrupts;  // a signal between runs stops before the next one
    int code = kExitOk;
    try {
        optimize();
        if (s_.sensitivity) sensitivity();
    } catch (const Interrupted& i) {
        code = i.code;
    } catch (const RuntimeFailure& e) {
        fmt::print(stderr, "sinterdem: the calibration stopped: {}\n", e.what());
        code = kExitRuntime;
    }
    if (evals_.empty()) return code;
    write_table();
    const fs::path best_case = dir_ / "runs" / evals_[best_].hash / "case.toml";
    folder_->record("best.toml");
    write_file_atomically(folder_->path("best.toml"), read_text(best_case));
    if (code == kExitSigint || code == kExitSigterm) {
        if (!o_.quiet)
            fmt::print(
                stderr,
                "sinterdem calibrate: interrupted; continue with --resume (finished runs are cached)\n");
        write_report(kExitRuntime);
        return code;
    }
    int plots = kExitOk;
    write_report(kExitOk);  // calibration.json for the plots
    try {
        plots = run_report_script({"calibration", dir_.string()});
    } catch (const std::runtime_error& e) {
        fmt::print(stderr, "sinterdem: calibration.csv is written, but not the plots: {}\n", e.what());
        plots = kExitRuntime;
    }
    if (plots != kExitOk) write_report(plots);
    for (const std::string& w : warnings_) fmt::print(stderr, "sinterdem calibrate: WARNING: {}\n", w);
    if (!o_.quiet)
        fmt::print(stderr, "sinterdem calibrate: {} runs ({} cached); best objective {:.6g}; report in {}\n",
                   evals_.size(), cache_hits_, evals_[best_].objective, (dir_ / "calibration.md").string());
    if (code != kExitOk) return code;
    return plots == kExitOk ? kExitOk : kExitRuntime;
}

}  // namespace

int run_calibration(const CalibrateOptions& options) {
    if (options.budget && *options.budget < 1) throw InputError("--budget: expected at least 1 run");
    if (options.jobs && *options.jobs < 1) throw InputError("--jobs: expected at least 1 run at once");
    Calibration c(options, read_spec(options.spec_path));
    return c.run();
}

}  // namespace sdem
