// `sinterdem report DIR` and the plots of `sinterdem sweep`: both are made by the report of the
// Python package (python/sinterdem/report/, its command line __main__.py), run with the system
// interpreter (/usr/bin/python3 with Debian's python3-matplotlib), so that plotting needs no
// Python packages beyond the distribution's.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sdem {

// The report script sinterdem/report/__main__.py: $SINTERDEM_REPORT_SCRIPT if set, else the
// package beside the binary (build/python/ for build/sinterdem), else the installed one
// (<prefix>/lib/python3.../dist-packages next to <prefix>/bin/sinterdem), else the source tree's.
// Throws std::runtime_error (exit 1) naming the places looked at.
std::filesystem::path find_report_script();

// Runs the script with ARGS under /usr/bin/python3 ($SINTERDEM_PYTHON overrides it) and returns
// its exit code: 0 done, 1 missing tooling or failure, 2 bad input. A missing interpreter is a
// std::runtime_error whose message names the Debian package to install.
int run_report_script(const std::vector<std::string>& args);

// `sinterdem report DIR`: DIR/report.md and DIR/plots/*.png. A folder without history.csv is an
// InputError (exit 2).
int report_command(const std::string& dir);

}  // namespace sdem
