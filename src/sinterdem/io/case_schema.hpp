// The case schema: one table per section of a case file (docs/case-reference.md), each row a key
// with its type, whether it is required, the check of its value, the words the reader's message
// uses for what it expects, its unit, a one-line description, and the member of the typed Case
// (io/case.hpp) it binds. The reader's allow-lists and typed getters, the writer of the resolved
// case and the reference document all iterate these tables; defaults are those of case.hpp.
// Keys that need more than one getter (ramps such as pressure = ["current", p_end], unions such
// as exactly one of restitution and damping_ratio, sub-tables, arrays of tables, checks across
// keys) are rows too, marked as read or written by hand, so that every key is listed here.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sinterdem/core/vec3.hpp"
#include "sinterdem/io/case.hpp"

namespace sdem::schema {

using Check = bool (*)(double);

// How a key is read and written when it is not handled by hand.
enum class Kind : std::uint8_t {
    Number,        // double, or std::optional<double> (absent: nullopt); TOML integers count
    NumberOrAuto,  // std::optional<double>: a number, or the string "auto" (nullopt)
    Integer,       // int or std::uint64_t in [lo, hi]; a float is refused
    Boolean,       // bool
    String,        // non-empty std::string
    Choice,        // one of `options`, kept through `get` / `set`
    Vec3,          // 3 finite numbers
    Booleans3,     // std::array<bool, 3>
    Numbers,       // std::vector<double>, each element passing `check`
    Table,         // a sub-table, read by hand
    TableArray,    // an array of tables ([[key]]), read by hand
};

// When the writer puts a key into the resolved case.
enum class Write : std::uint8_t {
    Always,
    WhenSet,         // an optional member with a value
    WhenNotDefault,  // differs from the default of case.hpp
    Hand,            // by the writer's own code (or not at all)
};

// The member of Config a key binds: at most one pointer is set.
template <class Config>
struct Member {
    double Config::*number = nullptr;
    std::optional<double> Config::*optional_number = nullptr;
    int Config::*integer = nullptr;
    std::uint64_t Config::*unsigned_integer = nullptr;
    bool Config::*boolean = nullptr;
    std::string Config::*string = nullptr;
    Vec3 Config::*vec3 = nullptr;
    std::array<bool, 3> Config::*booleans = nullptr;
    std::vector<double> Config::*numbers = nullptr;

    constexpr Member() noexcept = default;
    constexpr Member(double Config::*m) noexcept : number(m) {}
    constexpr Member(std::optional<double> Config::*m) noexcept : optional_number(m) {}
    constexpr Member(int Config::*m) noexcept : integer(m) {}
    constexpr Member(std::uint64_t Config::*m) noexcept : unsigned_integer(m) {}
    constexpr Member(bool Config::*m) noexcept : boolean(m) {}
    constexpr Member(std::string Config::*m) noexcept : string(m) {}
    constexpr Member(Vec3 Config::*m) noexcept : vec3(m) {}
    constexpr Member(std::array<bool, 3> Config::*m) noexcept : booleans(m) {}
    constexpr Member(std::vector<double> Config::*m) noexcept : numbers(m) {}
};

template <class Config>
struct Key {
    std::string_view name;
    Kind kind = Kind::Number;
    bool required = false;
    // What the reader says it expects ("a finite number > 0 (kg/m^3)"); for a choice, empty means
    // the options joined with "or".
    std::string_view expected = {};
    Check check = nullptr;                       // Number, NumberOrAuto, Numbers
    std::int64_t lo = 0, hi = 0;                 // Integer
    std::vector<std::string_view> options = {};  // Choice
    int (*get)(const Config&) = nullptr;         // Choice: index of the member's option
    void (*set)(Config&, int) = nullptr;         // Choice
    Member<Config> member = {};
    bool hand_read = false;  // the section's reader reads it by hand
    Write write = Write::Always;
    unsigned variants = ~0u;  // bit k: the key belongs to the section's variant k
    // Reference document.
    std::string_view unit = {};
    std::string_view doc = {};       // one line: what the key means
    std::string_view type = {};      // shown instead of the kind's type (keys read by hand)
    std::string_view fallback = {};  // shown as the default instead of the member's
    bool added = false;              // sinterdem's addition to the public interface
};

// A section whose allowed keys depend on one of them (the type of a wall, the distribution of a
// size): `what` names it in messages ("a plane [[wall]]"), `owner` when a key of it turns up in
// another variant ("plane walls").
struct Variant {
    std::string_view name, what, owner;  // name: the value that selects it ("plane")
};

template <class Config>
struct Table {
    std::string_view path;  // key path of the section in the reference ("interaction.sintering")
    std::string_view what;  // how messages name it ("[interaction.sintering]")
    std::vector<Key<Config>> keys;
    std::vector<Variant> variants = {};

    const Key<Config>& key(std::string_view name) const {
        for (const Key<Config>& k : keys)
            if (k.name == name) return k;
        throw std::logic_error("case schema: no key " + std::string(name) + " in " + std::string(path));
    }
    // The names of the keys of variant `v` (all keys when v < 0), in table order.
    std::vector<std::string_view> names(int v = -1) const {
        std::vector<std::string_view> out;
        for (const Key<Config>& k : keys)
            if (v < 0 || (k.variants >> v & 1u)) out.push_back(k.name);
        return out;
    }
    // The keys of other variants that variant `v` does not have.
    std::vector<std::string_view> others(int v) const {
        std::vector<std::string_view> out;
        for (const Key<Config>& k : keys)
            if (!(k.variants >> v & 1u)) out.push_back(k.name);
        return out;
    }
};

// The document root: its keys are the sections.
struct Root {};

const Table<Root>& root_schema();
const Table<SimulationConfig>& simulation_schema();
const Table<DomainConfig>& domain_schema();
const Table<MaterialConfig>& material_schema();
const Table<InteractionConfig>& interaction_schema();
const Table<SinteringConfig>& sintering_schema();
const Table<BondStrengthConfig>& bond_schema();
const Table<ParticlesConfig>& particles_schema();
const Table<GenerateConfig>& generate_schema();
const Table<PhaseConfig>& phase_schema();
const Table<SizeDistributionConfig>& size_schema();
const Table<WallConfig>& wall_schema();
const Table<StageConfig>& stage_schema();
const Table<WallControl>& wall_control_schema();
const Table<OutputConfig>& output_schema();

// docs/case-reference.md: the prose around the tables and one table per section, generated from
// the schema (`sinterdem schema --markdown`).
std::string case_reference_markdown();

}  // namespace sdem::schema
