// Command-line overrides (--set KEY=VALUE), applied to the TOML tree of a case before it is
// validated. KEY is a dotted key path in which an array of tables is addressed by an element's
// name (a phase by its material) or by index; VALUE is a TOML value, a bare word counting as a
// string (io/case_reader.hpp describes the option as users see it).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace sdem::case_detail {

// Each value is parsed as its own small document whose source name starts with this prefix, so
// the reader can tell overridden nodes from the file's.
inline constexpr std::string_view kOverrideSource = "<override> ";

struct Override {
    std::string shown;        // "--set KEY=VALUE", for messages
    std::string reader_path;  // the key as the reader names it: "stage[2].temperature"
};

inline bool from_override(const toml::node& n) {
    const auto& p = n.source().path;
    return p && p->starts_with(kOverrideSource);
}

// "a.b.'c.d'.e" -> {a, b, c.d, e}; quotes allow dots (or anything) inside a segment. `shown`
// names the option in messages.
std::vector<std::string> split_key_path(std::string_view key, const std::string& shown);

// The element of an array of tables that a key segment names: an index, or the element whose
// `name` (for phases: `material`) is the segment. `path` is the array's key path.
std::size_t array_element(const toml::array& a, const std::string& seg, const std::string& path,
                          const std::string& shown);

// Applies one "KEY=VALUE" to the document; returns what messages need to name it.
Override apply_override(toml::table& root, const std::string& text, std::string_view option);

}  // namespace sdem::case_detail
