#include "sinterdem/io/overrides.hpp"

#include <algorithm>
#include <cctype>

#include <fmt/format.h>

#include "sinterdem/core/error.hpp"
#include "sinterdem/io/toml_guard.hpp"
#include "sinterdem/io/toml_section.hpp"

namespace sdem::case_detail {

namespace {

std::string trimmed(std::string_view s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string_view::npos) return {};
    const auto e = s.find_last_not_of(" \t");
    return std::string(s.substr(b, e - b + 1));
}

bool is_index(const std::string& s) {
    return !s.empty() && s.size() < 10 &&
           std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
}

// A bare word is taken as a string (auto, none, die, particles.csv) so that it needs no shell
// quoting; TOML itself has no unquoted strings, so nothing valid changes meaning.
bool is_bare_word(const std::string& s) {
    if (s.empty() ||
        !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_' || s[0] == '.' || s[0] == '/'))
        return false;
    return std::all_of(s.begin(), s.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.' ||
               ch == '/' || ch == '+';
    });
}

// The value of an override as a one-key document {v = VALUE}.
toml::table parse_override_value(const std::string& text, const std::string& shown) {
    constexpr std::string_view kExpected =
        "a TOML value such as 1573, 2.5e-6, true, \"text\", [0.0, 20e6] or { pressure = 30e6 }";
    if (text.empty()) throw InputError(fmt::format("{}: the value is empty; expected {}", shown, kExpected));
    if (text.find_first_of("\r\n") != std::string::npos)
        throw InputError(
            fmt::format("{}: the value spans several lines; expected {} on one line", shown, kExpected));
    if (auto [line, problem] = unsafe_code_point("v = " + text); line > 0)  // scanned as it is parsed
        throw InputError(
            fmt::format("{}: the value is not valid TOML ({}); expected {}", shown, problem, kExpected));
    const std::string source = std::string(kOverrideSource) + shown;
    toml::table doc;
    try {
        doc = toml::parse("v = " + text, std::string_view(source));
    } catch (const toml::parse_error& e) {
        if (!is_bare_word(text))
            throw InputError(fmt::format("{}: the value is not valid TOML ({}); expected {}", shown,
                                         e.description(), kExpected));
        doc = toml::parse("v = \"" + text + "\"", std::string_view(source));
    }
    if (doc.size() != 1 || !doc.contains("v"))
        throw InputError(fmt::format("{}: expected one value, got more ({})", shown, kExpected));
    return doc;
}

}  // namespace

std::vector<std::string> split_key_path(std::string_view key, const std::string& shown) {
    std::vector<std::string> out;
    std::string cur;
    bool quoted_segment = false;
    char quote = 0;
    auto finish = [&] {
        if (cur.empty() && !quoted_segment)
            throw InputError(
                fmt::format("{}: the key has an empty segment; expected a dotted key path such as "
                            "stage.sintering.temperature",
                            shown));
        out.push_back(cur);
        cur.clear();
        quoted_segment = false;
    };
    for (char ch : key) {
        if (quote) {
            if (ch == quote)
                quote = 0;
            else
                cur += ch;
        } else if (ch == '"' || ch == '\'') {
            quote = ch;
            quoted_segment = true;
        } else if (ch == '.') {
            finish();
        } else {
            cur += ch;
        }
    }
    if (quote) throw InputError(fmt::format("{}: the key has an unterminated quote", shown));
    finish();
    return out;
}

std::size_t array_element(const toml::array& a, const std::string& seg, const std::string& path,
                          const std::string& shown) {
    const bool tables =
        !a.empty() && std::all_of(a.begin(), a.end(), [](const toml::node& e) { return e.is_table(); });
    if (is_index(seg)) {
        const std::size_t k = std::stoul(seg);
        if (k >= a.size())
            throw InputError(fmt::format("{}: index {} is out of range; '{}' has {} element{}", shown, k,
                                         path, a.size(), a.size() == 1 ? "" : "s"));
        return k;
    }
    if (!tables)
        throw InputError(
            fmt::format("{}: '{}' is an array of values; expected an index 0..{} after it, got '{}'", shown,
                        path, a.size() == 0 ? 0 : a.size() - 1, seg));
    std::vector<std::string> names;  // of the first naming key the elements have
    for (const char* name_key : {"name", "material"}) {
        for (std::size_t k = 0; k < a.size(); ++k)
            if (auto n = a[k].as_table()->get_as<std::string>(name_key)) {
                if (n->get() == seg) return k;
                names.push_back(fmt::format("'{}'", n->get()));
            }
        if (!names.empty()) break;
    }
    if (names.empty())
        throw InputError(
            fmt::format("{}: the [[{}]] tables have no names, so expected an index 0..{}, got '{}'", shown,
                        path, a.size() - 1, seg));
    throw InputError(fmt::format("{}: no [[{}]] is named '{}'; expected one of {}, or an index 0..{}", shown,
                                 path, seg, join(names), a.size() - 1));
}

Override apply_override(toml::table& root, const std::string& text, std::string_view option) {
    const std::string shown = fmt::format("{} {}", option, text);
    const auto eq = text.find('=');
    if (eq == std::string::npos || trimmed(text.substr(0, eq)).empty())
        throw InputError(
            fmt::format("{}: expected KEY=VALUE, e.g. {} stage.sintering.temperature=1573", shown, option));
    const std::vector<std::string> segments = split_key_path(trimmed(text.substr(0, eq)), shown);
    const toml::table doc = parse_override_value(trimmed(text.substr(eq + 1)), shown);
    const toml::node& value = *doc.get("v");

    toml::node* cur = &root;
    std::string path;  // the user's key path so far, for messages
    std::string reader_path;
    for (std::size_t k = 0; k < segments.size(); ++k) {
        const std::string& seg = segments[k];
        const bool last = k + 1 == segments.size();
        const std::string here = path.empty() ? seg : path + "." + seg;
        if (toml::table* t = cur->as_table()) {
            reader_path = reader_path.empty() ? seg : reader_path + "." + seg;
            if (last) {
                t->insert_or_assign(seg, value);
                return {shown, reader_path};
            }
            toml::node* child = t->get(seg);
            // A missing table is created ([output] absent, a wall not yet controlled in a stage);
            // a wrong name is then reported by the parser as an unknown key.
            if (!child) child = &t->insert(seg, toml::table{}).first->second;
            cur = child;
        } else if (toml::array* a = cur->as_array()) {
            const std::size_t i = array_element(*a, seg, path, shown);
            if ((*a)[i].is_table()) reader_path = fmt::format("{}[{}]", reader_path, i);
            if (last) {
                a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(i), value);
                return {shown, reader_path};
            }
            cur = a->get(i);
        } else {
            throw InputError(fmt::format("{}: '{}' is a value ({}), not a table, so it has no key '{}'",
                                         shown, path, describe(*cur), seg));
        }
        path = here;
    }
    return {shown, reader_path};  // not reached: the last segment returns above
}

}  // namespace sdem::case_detail
