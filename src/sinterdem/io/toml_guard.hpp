// A guard in front of toml++ 3.3.0 (Debian 12), whose whitespace test reaches
// __builtin_unreachable for most non-ASCII code points (upstream issues #190 and #295). Text is
// scanned here first and refused where toml++ would run that test. The guard can go once the
// distribution ships a toml++ with those issues fixed.
#pragma once

#include <string>
#include <string_view>
#include <utility>

#include <toml++/toml.h>

namespace sdem {

// The TOML document TEXT of the file PATH, guarded; a refused code point or a syntax error
// throws InputError naming the file and the line.
toml::table parse_toml(std::string_view text, const std::string& path);

// The first code point of `text` that toml++ 3.3.0 cannot be given safely, as {line, message};
// line 0: none.
std::pair<int, std::string> unsafe_code_point(std::string_view text);

}  // namespace sdem
