#include "sinterdem/study/calibration_spec.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "sinterdem/core/error.hpp"
#include "sinterdem/io/toml_guard.hpp"

namespace sdem::calibration {

namespace fs = std::filesystem;

[[noreturn]] void bad(const Spec& s, int line, const std::string& key, const std::string& message) {
    throw InputError(input_error_message(s.path, line, key, message));
}

namespace {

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

}  // namespace

Spec read_spec(const std::string& path) {
    Spec s;
    s.path = path;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(input_error_message(path, 0, "", "the calibration spec cannot be read"));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const toml::table root = parse_toml(text, path);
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

}  // namespace sdem::calibration
