// Reading a case file (docs/interface.md §3) into the typed Case of case.hpp. This is the only code that
// knows TOML; every violation of the format throws InputError with one sentence naming the
// file, the line, the key path ("wall[1].radius") and what was expected.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sinterdem/io/case.hpp"

namespace sdem {

// Reads and validates the case file at `path`; relative paths inside it are resolved against
// its folder. A missing or unreadable file is an InputError naming it.
Case read_case(const std::string& path);

// Validates TOML text already in memory. `path` names the file in messages (and is stored in
// Case::path); `directory` is the folder relative paths are resolved against ("" = current).
Case parse_case(std::string_view toml_text, const std::string& path, const std::string& directory);

// The same, with command-line overrides applied to the TOML before validation. Each override is
// "KEY=VALUE": KEY a dotted key path ("stage.sintering.temperature"), in which an array of tables
// is addressed by an element's name ("material.NiAl.density"; a phase by its material) or by
// index ("interaction.0.friction"); VALUE a TOML value (a bare word such as auto counts as a
// string). Later overrides win. Errors about an overridden key name the option, written as
// OPTION KEY=VALUE ("--set" by default). The overrides are kept in Case::overrides.
Case parse_case(std::string_view toml_text, const std::string& path, const std::string& directory,
                const std::vector<std::string>& overrides, std::string_view option = "--set");
Case read_case(const std::string& path, const std::vector<std::string>& overrides,
               std::string_view option = "--set");

// The number the case file (after OVERRIDES) gives the --set key KEY, or nullopt when the file
// leaves it to its default. Throws InputError when the case is invalid, when KEY does not resolve
// (an unknown table or array element) or when its value is not a number.
std::optional<double> case_number(const std::string& path, const std::vector<std::string>& overrides,
                                  const std::string& key, std::string_view option = "--set");

}  // namespace sdem
