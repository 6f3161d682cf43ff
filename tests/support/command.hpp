// Running the sinterdem binary from a test, and reading what it wrote.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/case_text.hpp"

namespace cmd {

struct Result {
    int code = -1;
    std::string output;  // stdout and stderr
};

// Runs `ENV sinterdem ARGS` through the shell; ENV is a prefix such as "SINTERDEM_PYTHON=/x".
inline Result sinterdem(const std::string& args, const std::string& env = "") {
    std::string line = env.empty() ? std::string() : env + " ";
    line.append(SINTERDEM_BINARY).append(" ").append(args).append(" 2>&1");
    Result r;
    FILE* p = popen(line.c_str(), "r");
    char buf[4096];
    while (p && fgets(buf, sizeof buf, p)) r.output += buf;
    const int status = p ? pclose(p) : -1;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

// The command-line tests' small case (casetext::floor_case_head): material "m" from p.csv on a
// plane floor; SIMULATION_LINES go into [simulation]. Callers append [[stage]] and [output].
inline std::string floor_case_head(const std::string& simulation_lines = "") {
    return casetext::floor_case_head("p.csv", simulation_lines);
}

// Whether the system interpreter the report uses can plot.
inline bool system_python_has_matplotlib() {
    return std::system("/usr/bin/python3 -E -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0;
}

inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// A simple CSV (quoted fields allowed) as rows of column -> text.
inline std::vector<std::map<std::string, std::string>> read_csv(const std::filesystem::path& p) {
    auto fields = [](const std::string& line) {
        std::vector<std::string> out(1);
        bool quoted = false;
        for (std::size_t i = 0; i < line.size(); ++i) {
            const char ch = line[i];
            if (quoted && ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                out.back() += '"';
                ++i;
            } else if (ch == '"') {
                quoted = !quoted;
            } else if (ch == ',' && !quoted) {
                out.emplace_back();
            } else {
                out.back() += ch;
            }
        }
        return out;
    };
    std::ifstream in(p);
    std::string line;
    std::vector<std::map<std::string, std::string>> rows;
    if (!std::getline(in, line)) return rows;
    const auto header = fields(line);
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        const auto f = fields(line);
        std::map<std::string, std::string> row;
        for (std::size_t k = 0; k < header.size() && k < f.size(); ++k) row[header[k]] = f[k];
        rows.push_back(row);
    }
    return rows;
}

}  // namespace cmd
