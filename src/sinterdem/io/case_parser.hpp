// The case reader's parser (internal to io/): the sections of a case file read through the
// schema (io/case_schema.hpp) with the getters of io/toml_section.hpp, the keys the schema marks
// as read by hand, and the checks across sections (io/case_checks.cpp).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sinterdem/io/case_schema.hpp"
#include "sinterdem/io/toml_section.hpp"

namespace sdem::case_detail {

class Parser : public SectionReader {
  public:
    Parser(const std::string& file, const std::string& directory, Case& c,
           std::vector<Override> overrides = {})
        : SectionReader(file, c, std::move(overrides)), directory_(directory) {}

    void run(const toml::table& root);

  private:
    // Every key of `s` must be a key of `table` (of its variant `variant`, when >= 0).
    template <class Config>
    void check_keys(const Section& s, const schema::Table<Config>& table, int variant = -1) const {
        if (variant < 0) return SectionReader::check_keys(s, table.names(), table.what);
        const auto v = static_cast<std::size_t>(variant);
        SectionReader::check_keys(s, table.names(variant), table.variants[v].what, table.others(variant),
                                  table.variants[v == 0 ? 1 : 0].owner);
    }

    // Reads one key of `table` into `c` with the getter of its kind; absent and optional: the
    // member keeps its default.
    template <class Config>
    void read_key(const Section& s, const schema::Key<Config>& k, Config& c) {
        using schema::Kind;
        const std::string_view name = k.name;
        switch (k.kind) {
            case Kind::Number:
                if (auto v = number(s, name, k.required, k.check, k.expected)) {
                    if (k.member.number)
                        c.*k.member.number = *v;
                    else
                        c.*k.member.optional_number = *v;
                }
                return;
            case Kind::NumberOrAuto:
                if (auto v = number_or_auto(s, name, k.check, k.expected)) c.*k.member.optional_number = *v;
                return;
            case Kind::Integer:
                if (auto v = integer(s, name, k.required, k.lo, k.hi, k.expected)) {
                    if (k.member.integer)
                        c.*k.member.integer = static_cast<int>(*v);
                    else
                        c.*k.member.unsigned_integer = static_cast<std::uint64_t>(*v);
                }
                return;
            case Kind::Boolean:
                if (auto v = boolean(s, name, k.expected)) c.*k.member.boolean = *v;
                return;
            case Kind::String:
                if (auto v = string(s, name, k.required, k.expected)) c.*k.member.string = *v;
                return;
            case Kind::Choice:
                if (auto v = choice(s, name, k.required, k.options, k.expected)) k.set(c, *v);
                return;
            case Kind::Vec3:
                if (auto v = vec3(s, name, k.required, k.expected)) c.*k.member.vec3 = *v;
                return;
            case Kind::Booleans3:
                if (auto v = booleans(s, name, k.required, 3, k.expected)) {
                    auto& out = c.*k.member.booleans;
                    for (std::size_t i = 0; i < 3; ++i) out[i] = (*v)[i];
                }
                return;
            case Kind::Numbers:
                if (auto v = numbers(s, name, k.required, 0, k.check, k.expected))
                    c.*k.member.numbers = std::move(*v);
                return;
            case Kind::Table:
            case Kind::TableArray:
                break;
        }
        throw std::logic_error("case schema: key " + std::string(name) + " must be read by hand");
    }
    template <class Config>
    void read_key(const Section& s, const schema::Table<Config>& table, std::string_view name, Config& c) {
        read_key(s, table.key(name), c);
    }

    // Reads, in table order, every key of `table` (of its variant `variant`, when >= 0) that is not
    // read by hand and not in `done` (the keys the caller has read already).
    template <class Config>
    void read_keys(const Section& s, const schema::Table<Config>& table, Config& c, int variant = -1,
                   const KeyList& done = {}) {
        for (const schema::Key<Config>& k : table.keys)
            if (!k.hand_read && (variant < 0 || (k.variants >> variant & 1u)) && !contains(done, k.name))
                read_key(s, k, c);
    }

    // The expected-value words of a key read by hand.
    template <class Config>
    static std::string_view expected(const schema::Table<Config>& table, std::string_view name) {
        return table.key(name).expected;
    }

    // A specimen the run cannot hold is refused before anything is allocated: N particles need
    // about kBytesPerParticle each (the engine's arrays, pair lists and contacts, the output
    // buffers; 3.4 kB measured on the hot-pressing case, with a margin).
    void check_memory(int line, const std::string& key, std::size_t n, const std::string& what) const {
        constexpr double kBytesPerParticle = 4096.0;
        const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
        if (pages <= 0 || page <= 0) return;
        const double have = static_cast<double>(pages) * static_cast<double>(page);
        const double need = static_cast<double>(n) * kBytesPerParticle;
        if (need > have)
            fail(line, key,
                 fmt::format("{} {} need about {:.3g} GB of memory ({:.0f} kB each), more than the {:.3g} "
                             "GB of this machine; expected at most about {:.3g} particles",
                             n, what, need / 1e9, kBytesPerParticle / 1024.0, have / 1e9,
                             have / kBytesPerParticle));
    }

    static bool has_control_character(std::string_view text) {
        return std::any_of(text.begin(), text.end(),
                           [](char ch) { return static_cast<unsigned char>(ch) < 0x20 || ch == '\x7f'; });
    }

    // NAME quoted, with control characters escaped so that the message stays on one line.
    static std::string escaped(std::string_view name) {
        std::string out = "\"";
        for (char ch : name) {
            if (ch == '\n')
                out += "\\n";
            else if (ch == '\r')
                out += "\\r";
            else if (ch == '\t')
                out += "\\t";
            else if (static_cast<unsigned char>(ch) < 0x20 || ch == '\x7f')
                out += fmt::format("\\x{:02x}", static_cast<unsigned char>(ch));
            else
                out += ch;
        }
        return out + "\"";
    }

    // A stage name is also the folder of its snapshot, snapshots/<name>/: one safe path component.
    void check_stage_name(const Section& s, const std::string& name) const {
        const char* why = nullptr;
        if (name == "." || name == "..")
            why = "'.' and '..' name folders that exist already";
        else if (name.find_first_of("/\\") != std::string::npos)
            why = "a '/' or '\\' would make it a path";
        else if (has_control_character(name))
            why = "it holds a control character (line break, tab, ...)";
        else if (name.size() > 255)
            why = "it is longer than the 255 bytes a folder name may have";
        if (why)
            fail(
                key_line(s, "name"), s.key("name"),
                fmt::format("expected a name usable as the folder snapshots/<name>/ (no '/', '\\' or control "
                            "characters, not '.' or '..', at most 255 bytes), got {}: {}",
                            escaped(name), why));
    }

    // A material name is written into the material column of specimen.csv and the snapshots,
    // which are read line by line: no control characters, and no leading or trailing blanks,
    // which the particle reader trims.
    void check_material_name(const Section& s, const std::string& name) const {
        const bool blanks =
            name.front() == ' ' || name.front() == '\t' || name.back() == ' ' || name.back() == '\t';
        if (has_control_character(name) || blanks)
            fail(key_line(s, "name"), s.key("name"),
                 fmt::format(
                     "expected a name without control characters (line break, tab, ...) and without leading "
                     "or trailing blanks, as the particle files' material column holds it, got {}",
                     escaped(name)));
    }

    std::string material_list() const {
        std::vector<std::string> names;
        for (const auto& m : c_.materials) names.push_back(fmt::format("'{}'", m.name));
        return join(names);
    }

    // A material name that must be one of the [[material]] entries.
    std::string material_ref(const Section& s, std::string_view key) {
        std::string name = req_string(s, key, "the name of a [[material]]");
        if (c_.material_index(name) < 0)
            fail(key_line(s, key), s.key(key),
                 fmt::format("unknown material '{}'; the [[material]] names are {}", name, material_list()));
        return name;
    }

    const WallConfig* wall_named(const std::string& name) const {
        for (const auto& w : c_.walls)
            if (w.name == name) return &w;
        return nullptr;
    }

    void simulation(const Section& root);
    void domain(const Section& root);
    void materials(const Section& root);
    void walls(const Section& root);
    void interactions(const Section& root);
    SinteringConfig sintering(const Section& s);
    void particles(const Section& root);
    GenerateConfig generate(const Section& s);
    SizeDistributionConfig size_distribution(const Section& s);
    void stages(const Section& root);
    WallControl wall_control(const Section& e, const WallConfig& wall);
    void output(const Section& root);

    // Checks across sections (io/case_checks.cpp).
    std::vector<std::string> particle_materials() const;
    void check_particle_materials();
    void check_particle_masses() const;
    void check_thermal_factors() const;

    std::string directory_;
    int particles_line_ = 0;
    std::string particles_key_;  // where the particle materials come from, for messages
};

}  // namespace sdem::case_detail
