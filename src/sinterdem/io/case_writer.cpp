#include "sinterdem/io/case_writer.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "sinterdem/io/case_schema.hpp"

namespace sdem {

namespace {

toml::array vec(const Vec3& v) {
    return toml::array{v.x, v.y, v.z};
}

toml::array pair(double a, double b) {
    return toml::array{a, b};
}

toml::array doubles(const std::vector<double>& v) {
    toml::array a;
    for (double x : v) a.push_back(x);
    return a;
}

toml::table inline_table(toml::table t) {
    t.is_inline(true);
    return t;
}

bool is_token_char(char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '+' || ch == '.';
}

// toml++ prints doubles with max_digits10 digits (0.2 becomes 0.20000000000000001). Rewrites each
// float value to the shortest text that reads back to the same double; strings, keys and table
// headers are copied unchanged.
std::string shorten_floats(const std::string& in) {
    std::string out;
    out.reserve(in.size());
    std::size_t i = 0;
    const std::size_t n = in.size();
    bool line_start = true;
    int depth = 0;  // nesting of [ ] and { } inside values
    while (i < n) {
        const char ch = in[i];
        if (ch == '\n') {
            out += ch;
            ++i;
            line_start = true;
            continue;
        }
        if (line_start && (ch == ' ' || ch == '\t')) {
            out += ch;
            ++i;
            continue;
        }
        if (line_start && depth == 0 && ch == '[') {  // table header: copy the line
            std::size_t eol = in.find('\n', i);
            if (eol == std::string::npos) eol = n;
            out.append(in, i, eol - i);
            i = eol;
            continue;
        }
        line_start = false;
        if (ch == '#') {  // comment: copy the rest of the line
            std::size_t eol = in.find('\n', i);
            if (eol == std::string::npos) eol = n;
            out.append(in, i, eol - i);
            i = eol;
            continue;
        }
        if (ch == '"' || ch == '\'') {
            const bool triple = in.compare(i, 3, std::string(3, ch)) == 0;
            const std::size_t open = triple ? 3 : 1;
            std::size_t j = i + open;
            while (j < n) {
                if (ch == '"' && in[j] == '\\') {
                    j += 2;
                    continue;
                }
                if (in.compare(j, open, std::string(open, ch)) == 0) break;
                ++j;
            }
            j = std::min(n, j + open);
            out.append(in, i, j - i);
            i = j;
            continue;
        }
        if (ch == '[' || ch == '{') ++depth;
        if (ch == ']' || ch == '}') --depth;
        if (!is_token_char(ch)) {
            out += ch;
            ++i;
            continue;
        }
        std::size_t j = i;
        while (j < n && is_token_char(in[j])) ++j;
        const std::string token = in.substr(i, j - i);
        std::size_t k = j;
        while (k < n && (in[k] == ' ' || in[k] == '\t')) ++k;
        const bool is_key = k < n && in[k] == '=';
        double v = 0.0;
        bool is_float = false;
        if (!is_key && token.find_first_of(".eE") != std::string::npos) {
            auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
            is_float = ec == std::errc() && end == token.data() + token.size() && std::isfinite(v);
        }
        if (is_float) {
            std::string s = fmt::format("{}", v);
            if (s.find_first_of(".e") == std::string::npos) s += ".0";  // keep it a TOML float
            out += s;
        } else {
            out += token;
        }
        i = j;
    }
    return out;
}

// Whether key `k` of `c` holds the default of case.hpp.
template <class Config>
bool is_default(const schema::Key<Config>& k, const Config& c) {
    static const Config defaults{};
    const schema::Member<Config>& m = k.member;
    if (k.kind == schema::Kind::Choice) return k.get(c) == k.get(defaults);
    if (m.number) return c.*m.number == defaults.*m.number;
    if (m.boolean) return c.*m.boolean == defaults.*m.boolean;
    if (m.integer) return c.*m.integer == defaults.*m.integer;
    throw std::logic_error("case schema: no default comparison for key " + std::string(k.name));
}

// Inserts every key of `table` (of variant `variant`, when >= 0) that the writer does not write
// by hand, as its write policy says.
template <class Config>
void write_keys(toml::table& t, const schema::Table<Config>& table, const Config& c, int variant = -1) {
    using schema::Kind;
    for (const schema::Key<Config>& k : table.keys) {
        if (k.write == schema::Write::Hand || (variant >= 0 && !(k.variants >> variant & 1u))) continue;
        if (k.write == schema::Write::WhenNotDefault && is_default(k, c)) continue;
        const schema::Member<Config>& m = k.member;
        const std::string_view name = k.name;
        switch (k.kind) {
            case Kind::Number:
                if (m.number)
                    t.insert(name, c.*m.number);
                else if (const auto& v = c.*m.optional_number)
                    t.insert(name, *v);
                break;
            case Kind::NumberOrAuto:
                if (const auto& v = c.*m.optional_number)
                    t.insert(name, *v);
                else
                    t.insert(name, "auto");
                break;
            case Kind::Integer:
                if (m.integer)
                    t.insert(name, c.*m.integer);
                else
                    t.insert(name, static_cast<std::int64_t>(c.*m.unsigned_integer));
                break;
            case Kind::Boolean:
                t.insert(name, c.*m.boolean);
                break;
            case Kind::String:
                t.insert(name, c.*m.string);
                break;
            case Kind::Choice:
                t.insert(name, std::string(k.options[static_cast<std::size_t>(k.get(c))]));
                break;
            case Kind::Vec3:
                t.insert(name, vec(c.*m.vec3));
                break;
            case Kind::Booleans3: {
                const std::array<bool, 3>& b = c.*m.booleans;
                t.insert(name, toml::array{b[0], b[1], b[2]});
                break;
            }
            case Kind::Numbers:
                t.insert(name, doubles(c.*m.numbers));
                break;
            case Kind::Table:
            case Kind::TableArray:
                throw std::logic_error("case schema: key " + std::string(name) + " must be written by hand");
        }
    }
}

toml::table sintering_table(const SinteringConfig& s) {
    toml::table t;
    write_keys(t, schema::sintering_schema(), s);
    // Absent is read back as 0, which only a case without driving force may have.
    if (s.driving_force || s.surface_energy != 0.0) t.insert("surface_energy", s.surface_energy);
    return t;
}

toml::table size_table(const SizeDistributionConfig& d) {
    toml::table t;
    write_keys(t, schema::size_schema(), d, static_cast<int>(d.kind));
    return inline_table(std::move(t));
}

toml::table wall_control_table(const WallControl& w) {
    toml::table t;
    if (w.mode == WallControl::Mode::Pressure) {
        if (w.pressure_from_current) {
            toml::array a;
            a.push_back("current");
            a.push_back(w.pressure_end);
            t.insert("pressure", std::move(a));
        } else {
            t.insert("pressure", pair(w.pressure_start, w.pressure_end));
        }
        if (w.ramp_time) t.insert("ramp_time", *w.ramp_time);
    } else if (w.radial_velocity != 0.0)
        t.insert("radial_velocity", w.radial_velocity);
    else
        t.insert("velocity", vec(w.velocity));
    return inline_table(std::move(t));
}

}  // namespace

std::string case_to_toml(const Case& c) {
    toml::table root;

    toml::table s;
    write_keys(s, schema::simulation_schema(), c.simulation);
    root.insert("simulation", std::move(s));

    if (c.domain.present) {
        toml::table d;
        write_keys(d, schema::domain_schema(), c.domain);
        root.insert("domain", std::move(d));
    }

    toml::array materials;
    for (const MaterialConfig& m : c.materials) {
        toml::table t;
        write_keys(t, schema::material_schema(), m);
        materials.push_back(std::move(t));
    }
    root.insert("material", std::move(materials));

    toml::array interactions;
    for (const InteractionConfig& ia : c.interactions) {
        toml::table t;
        t.insert("materials", toml::array{ia.material_a, ia.material_b});
        write_keys(t, schema::interaction_schema(), ia);
        if (ia.sintering) t.insert("sintering", sintering_table(*ia.sintering));
        if (ia.bond) {
            toml::table b;
            write_keys(b, schema::bond_schema(), *ia.bond);
            t.insert("bond", std::move(b));
        }
        interactions.push_back(std::move(t));
    }
    if (!interactions.empty()) root.insert("interaction", std::move(interactions));

    toml::table particles;
    if (c.particles.generate) {
        const GenerateConfig& g = *c.particles.generate;
        toml::table t;
        write_keys(t, schema::generate_schema(), g);
        toml::array phases;
        for (const PhaseConfig& ph : g.phases) {
            toml::table p;
            write_keys(p, schema::phase_schema(), ph);
            p.insert("size", size_table(ph.size));
            phases.push_back(std::move(p));
        }
        t.insert("phase", std::move(phases));
        particles.insert("generate", std::move(t));
    } else if (!c.particles.file.empty()) {
        particles.insert("file",
                         c.particles.file);  // as the reader resolved it (absolute), or as the run names it
    }
    root.insert("particles", std::move(particles));

    toml::array walls;
    for (const WallConfig& w : c.walls) {
        toml::table t;
        write_keys(t, schema::wall_schema(), w, w.type == WallConfig::Type::Plane ? 0 : 1);
        walls.push_back(std::move(t));
    }
    if (!walls.empty()) root.insert("wall", std::move(walls));

    toml::array stages;
    for (const StageConfig& st : c.stages) {
        toml::table t;
        write_keys(t, schema::stage_schema(), st);
        t.insert("temperature", pair(st.temperature_start, st.temperature_end));
        toml::table controls;
        for (const auto& [name, control] : st.walls)
            if (control.mode != WallControl::Mode::Fixed) controls.insert(name, wall_control_table(control));
        if (!controls.empty()) t.insert("walls", std::move(controls));
        stages.push_back(std::move(t));
    }
    root.insert("stage", std::move(stages));

    const OutputConfig& o = c.output;
    toml::table out;
    write_keys(out, schema::output_schema(), o);
    toml::array track;
    for (std::int64_t id : o.track) track.push_back(id);
    out.insert("track", std::move(track));
    root.insert("output", std::move(out));

    // toml++ sorts the keys of a table; printing each top-level entry on its own keeps the order
    // of the spec, which reads better.
    std::ostringstream text;
    text << "# Resolved case: every default filled in (SI units, angles in degrees).\n";
    for (const std::string& set : c.overrides) text << "# --set " << set << "\n";
    for (std::string_view section : schema::root_schema().names()) {
        if (const toml::node* n = root.get(section)) {
            toml::table one;
            one.insert(section, *n);
            text << "\n" << one << "\n";
        }
    }
    return shorten_floats(text.str());
}

}  // namespace sdem
