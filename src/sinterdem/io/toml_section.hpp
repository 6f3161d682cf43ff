// The toolkit the case reader is built from: a TOML table being read (Section), typed getters
// that check a key's type and range, and error attribution. Every failure throws InputError with
// one sentence naming the file, the line, the key path ("wall[1].radius") and what was expected;
// a failure at a key set by --set names the option instead (io/overrides.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "sinterdem/core/error.hpp"
#include "sinterdem/core/vec3.hpp"
#include "sinterdem/io/case.hpp"
#include "sinterdem/io/overrides.hpp"

namespace sdem::case_detail {

// Key names and choice options, in the order messages list them.
using KeyList = std::vector<std::string_view>;

using Check = bool (*)(double);

// Value checks; NaN fails every one of them because every comparison with NaN is false.
inline bool any_finite(double v) {
    return std::isfinite(v);
}
inline bool positive(double v) {
    return v > 0.0;
}  // +inf allowed (rigid modulus)
inline bool positive_finite(double v) {
    return v > 0.0 && std::isfinite(v);
}
inline bool non_negative_finite(double v) {
    return v >= 0.0 && std::isfinite(v);
}
inline bool open_unit_closed(double v) {
    return v > 0.0 && v <= 1.0;
}  // (0, 1]

// A table being read, with the key path that names it in messages ("" for the document root).
struct Section {
    const toml::table* table = nullptr;
    std::string path;
    int line = 0;

    std::string key(std::string_view k) const {
        return path.empty() ? std::string(k) : fmt::format("{}.{}", path, k);
    }
};

inline int line_of(const toml::node& n) {
    return static_cast<int>(n.source().begin.line);
}

inline std::string join(const std::vector<std::string>& items) {
    std::string out;
    for (const auto& s : items) {
        if (!out.empty()) out += ", ";
        out += s;
    }
    return out;
}

inline std::string join(const KeyList& items) {
    std::string out;
    for (auto s : items) {
        if (!out.empty()) out += ", ";
        out += s;
    }
    return out;
}

// A name as a TOML basic string, for the fixes that messages suggest.
inline std::string quoted(const std::string& name) {
    std::string out = "\"";
    for (char ch : name) {
        if (ch == '"' || ch == '\\') out += '\\';
        out += ch;
    }
    return out + "\"";
}

inline bool contains(const KeyList& items, std::string_view s) {
    return std::find(items.begin(), items.end(), s) != items.end();
}

// A number node as double: TOML integers count as numbers too (30 for 30.0).
inline std::optional<double> as_number(const toml::node& n) {
    if (auto f = n.as_floating_point()) return f->get();
    if (auto i = n.as_integer()) return static_cast<double>(i->get());
    return std::nullopt;
}

// What a node holds, for the "got ..." part of a message.
inline std::string describe(const toml::node& n) {
    if (auto s = n.as_string()) return fmt::format("the string \"{}\"", s->get());
    if (auto i = n.as_integer()) return fmt::format("{}", i->get());
    if (auto f = n.as_floating_point()) {
        std::string text = fmt::format("{}", f->get());
        // Shown as written: a float 500.0 where an integer is expected must not read "got 500".
        if (text.find_first_of(".ein") == std::string::npos) text += ".0";
        return text;
    }
    if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
    if (auto a = n.as_array()) return fmt::format("an array of {} elements", a->size());
    if (n.is_table()) return "a table";
    return "a date/time";
}

// Reads sections of one case file into `c`, recording the line of every key it finds in
// Case::key_lines so that later checks can still name it.
class SectionReader {
  public:
    SectionReader(const std::string& file, Case& c, std::vector<Override> overrides)
        : file_(file), c_(c), overrides_(std::move(overrides)) {}

    [[noreturn]] void fail(int line, const std::string& key, const std::string& message) const {
        // A problem at or around an overridden key is the option's, not the file's.
        auto related = [](const std::string& a, const std::string& b) {
            return b.size() > a.size() && b.starts_with(a) && (b[a.size()] == '.' || b[a.size()] == '[');
        };
        for (auto o = overrides_.rbegin(); o != overrides_.rend(); ++o)
            if (!key.empty() &&
                (key == o->reader_path || related(key, o->reader_path) || related(o->reader_path, key)))
                throw InputError(fmt::format("{}: key '{}': {}", o->shown, key, message));
        throw InputError(input_error_message(file_, line, key, message));
    }

    // The line of `key` in `s` (its key token, else its value), or the table's line when absent.
    int key_line(const Section& s, std::string_view key) const {
        auto it = s.table->find(key);
        if (it == s.table->end()) return s.line;
        if (from_override(it->second)) return 0;  // not in the file
        int l = static_cast<int>(it->first.source().begin.line);
        if (l <= 0) l = line_of(it->second);
        return l > 0 ? l : s.line;
    }

    // Every key of `s` must be in `allowed`; a key of `other` (a sibling variant's, such as a
    // cylinder's key in a plane wall) is named as such.
    void check_keys(const Section& s, const KeyList& allowed, std::string_view what,
                    const KeyList& other = {}, std::string_view other_what = {}) const {
        for (auto&& [k, v] : *s.table) {
            if (contains(allowed, k.str())) continue;
            int l = key_line(s, k.str());
            if (contains(other, k.str()))
                fail(l, s.key(k.str()),
                     fmt::format("this key belongs to {}, not to {}; the allowed keys are: {}", other_what,
                                 what, join(allowed)));
            fail(l, s.key(k.str()),
                 fmt::format("unknown key in {}; the allowed keys are: {}", what, join(allowed)));
        }
    }

    // The node of `key`, recorded in key_lines; nullptr when absent and optional.
    const toml::node* find(const Section& s, std::string_view key, bool required, std::string_view expected) {
        const toml::node* n = s.table->get(key);
        if (!n) {
            if (required)
                fail(s.line, s.key(key), fmt::format("this required key is missing; expected {}", expected));
            return nullptr;
        }
        c_.key_lines[s.key(key)] = key_line(s, key);
        return n;
    }

    [[noreturn]] void fail_value(const Section& s, std::string_view key, const toml::node& n,
                                 std::string_view expected) const {
        fail(key_line(s, key), s.key(key), fmt::format("expected {}, got {}", expected, describe(n)));
    }

    std::optional<double> number(const Section& s, std::string_view key, bool required, Check ok,
                                 std::string_view expected) {
        const toml::node* n = find(s, key, required, expected);
        if (!n) return std::nullopt;
        auto v = as_number(*n);
        if (!v || !ok(*v)) fail_value(s, key, *n, expected);
        return v;
    }
    double req_number(const Section& s, std::string_view key, Check ok, std::string_view expected) {
        return *number(s, key, true, ok, expected);
    }

    // A number, or the string "auto" (nullopt inside). Absent: the outer optional is empty.
    std::optional<std::optional<double>> number_or_auto(const Section& s, std::string_view key, Check ok,
                                                        std::string_view expected) {
        const toml::node* n = find(s, key, false, expected);
        if (!n) return std::nullopt;
        if (auto str = n->as_string(); str && str->get() == "auto") return std::optional<double>{};
        auto v = as_number(*n);
        if (!v || !ok(*v)) fail_value(s, key, *n, expected);
        return std::optional<double>{*v};
    }

    // Integers only: a float here is a mistake worth reporting (threads = 2.5).
    std::optional<std::int64_t> integer(const Section& s, std::string_view key, bool required,
                                        std::int64_t lo, std::int64_t hi, std::string_view expected) {
        const toml::node* n = find(s, key, required, expected);
        if (!n) return std::nullopt;
        auto i = n->as_integer();
        if (!i || i->get() < lo || i->get() > hi) fail_value(s, key, *n, expected);
        return i->get();
    }

    std::optional<std::string> string(const Section& s, std::string_view key, bool required,
                                      std::string_view expected) {
        const toml::node* n = find(s, key, required, expected);
        if (!n) return std::nullopt;
        auto str = n->as_string();
        if (!str || str->get().empty()) fail_value(s, key, *n, expected);
        return str->get();
    }
    std::string req_string(const Section& s, std::string_view key, std::string_view expected) {
        return *string(s, key, true, expected);
    }

    // One of a fixed set of strings; returns its index.
    std::optional<int> choice(const Section& s, std::string_view key, bool required, const KeyList& options,
                              std::string_view expected_text = {}) {
        std::string expected(expected_text);
        if (expected.empty())
            for (auto o : options) expected += fmt::format("{}\"{}\"", expected.empty() ? "" : " or ", o);
        const toml::node* n = find(s, key, required, expected);
        if (!n) return std::nullopt;
        if (auto str = n->as_string()) {
            int k = 0;
            for (auto o : options) {
                if (str->get() == o) return k;
                ++k;
            }
        }
        fail_value(s, key, *n, expected);
    }

    std::optional<bool> boolean(const Section& s, std::string_view key, std::string_view expected) {
        const toml::node* n = find(s, key, false, expected);
        if (!n) return std::nullopt;
        auto b = n->as_boolean();
        if (!b) fail_value(s, key, *n, expected);
        return b->get();
    }

    // An array of numbers, each passing `ok`; `size` 0 means any length.
    std::optional<std::vector<double>> numbers(const Section& s, std::string_view key, bool required,
                                               std::size_t size, Check ok, std::string_view expected) {
        const toml::node* n = find(s, key, required, expected);
        if (!n) return std::nullopt;
        auto a = n->as_array();
        if (!a || (size > 0 && a->size() != size)) fail_value(s, key, *n, expected);
        std::vector<double> out;
        for (std::size_t k = 0; k < a->size(); ++k) {
            auto v = as_number((*a)[k]);
            if (!v || !ok(*v))
                fail(key_line(s, key), s.key(key),
                     fmt::format("expected {}, got {} as element {}", expected, describe((*a)[k]), k));
            out.push_back(*v);
        }
        return out;
    }

    // An array of `size` booleans.
    std::optional<std::vector<bool>> booleans(const Section& s, std::string_view key, bool required,
                                              std::size_t size, std::string_view expected) {
        const toml::node* n = find(s, key, required, expected);
        if (!n) return std::nullopt;
        auto a = n->as_array();
        if (!a || a->size() != size) fail_value(s, key, *n, expected);
        std::vector<bool> out;
        for (std::size_t k = 0; k < a->size(); ++k) {
            auto b = (*a)[k].as_boolean();
            if (!b)
                fail(key_line(s, key), s.key(key),
                     fmt::format("expected {}, got {} as element {}", expected, describe((*a)[k]), k));
            out.push_back(b->get());
        }
        return out;
    }

    std::optional<Vec3> vec3(const Section& s, std::string_view key, bool required,
                             std::string_view expected) {
        auto v = numbers(s, key, required, 3, any_finite, expected);
        if (!v) return std::nullopt;
        return Vec3{(*v)[0], (*v)[1], (*v)[2]};
    }

    // One number (constant) or [start, end] (a linear ramp over the stage).
    std::pair<double, double> ramp(const Section& s, std::string_view key, const toml::node& n, Check ok,
                                   std::string_view expected) {
        if (auto v = as_number(n)) {
            if (!ok(*v)) fail_value(s, key, n, expected);
            return {*v, *v};
        }
        auto a = n.as_array();
        if (!a || a->size() != 2) fail_value(s, key, n, expected);
        auto v0 = as_number((*a)[0]), v1 = as_number((*a)[1]);
        if (!v0 || !v1 || !ok(*v0) || !ok(*v1))
            fail(key_line(s, key), s.key(key),
                 fmt::format("expected {}, got [{}, {}]", expected, describe((*a)[0]), describe((*a)[1])));
        return {*v0, *v1};
    }

    std::optional<Section> subtable(const Section& s, std::string_view key, std::string_view expected) {
        const toml::node* n = find(s, key, false, expected);
        if (!n) return std::nullopt;
        if (!n->is_table()) fail_value(s, key, *n, expected);
        return Section{n->as_table(), s.key(key), key_line(s, key)};
    }

    // [[key]] entries as sections "key[0]", "key[1]", ...
    std::vector<Section> table_array(const Section& s, std::string_view key) {
        std::string expected = fmt::format("an array of tables, written [[{}]]", s.key(key));
        const toml::node* n = find(s, key, false, expected);
        std::vector<Section> out;
        if (!n) return out;
        auto a = n->as_array();
        if (!a) fail_value(s, key, *n, expected);
        for (std::size_t k = 0; k < a->size(); ++k) {
            const toml::node& e = (*a)[k];
            if (!e.is_table())
                fail(line_of(e) > 0 ? line_of(e) : key_line(s, key), s.key(key),
                     fmt::format("expected {}, got {} as element {}", expected, describe(e), k));
            std::string path = fmt::format("{}[{}]", s.key(key), k);
            c_.key_lines[path] = line_of(e);
            out.push_back(Section{e.as_table(), path, line_of(e)});
        }
        return out;
    }

  protected:
    std::string file_;
    Case& c_;
    std::vector<Override> overrides_;
};

}  // namespace sdem::case_detail
