// Error types and the exit codes of the public interface (docs/interface.md §2):
// 0 success, 1 run-time failure, 2 bad input or usage, 130/143 interrupted.
#pragma once

#include <stdexcept>
#include <string>

namespace sdem {

enum ExitCode : int { kExitOk = 0, kExitRuntime = 1, kExitInput = 2, kExitSigint = 130, kExitSigterm = 143 };

// Bad input: a case file, a particle file or a command line. The message is one sentence that
// names the file, the line where known, the key and what was expected.
class InputError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// The simulation failed while running (instability, non-finite values).
class RuntimeFailure : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Formats "FILE:LINE: key 'KEY': MESSAGE" (line omitted when unknown, i.e. <= 0).
std::string input_error_message(const std::string& file, int line, const std::string& key,
                                const std::string& message);

}  // namespace sdem
