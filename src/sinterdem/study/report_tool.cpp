#include "sinterdem/study/report_tool.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "sinterdem/core/error.hpp"
#include "sinterdem/output/run_folder.hpp"

extern char** environ;

namespace sdem {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPython = "/usr/bin/python3";
// The report's command line inside the package, below a folder that holds the package sinterdem.
constexpr const char* kScript = "sinterdem/report/__main__.py";

fs::path executable_dir() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe.parent_path();
}

}  // namespace

fs::path find_report_script() {
    std::vector<fs::path> candidates;
    if (const char* env = std::getenv("SINTERDEM_REPORT_SCRIPT"); env && *env) candidates.emplace_back(env);
    if (const fs::path dir = executable_dir(); !dir.empty()) {
        candidates.push_back(dir / "python" / kScript);  // the build folder's package (python/CMakeLists.txt)
#ifdef SINTERDEM_PYTHON_INSTALL_DIR
        candidates.push_back(dir / ".." / SINTERDEM_PYTHON_INSTALL_DIR / kScript);  // installed
#endif
    }
#ifdef SINTERDEM_SOURCE_DIR
    candidates.push_back(fs::path(SINTERDEM_SOURCE_DIR) / "python" / kScript);
#endif
    std::string looked;
    for (const fs::path& c : candidates) {
        std::error_code ec;
        if (fs::is_regular_file(c, ec)) return c.lexically_normal();
        looked += fmt::format("{}{}", looked.empty() ? "" : ", ", c.lexically_normal().string());
    }
    throw std::runtime_error(fmt::format(
        "the report script {} was not found (looked at: {}); set SINTERDEM_REPORT_SCRIPT to its path",
        kScript, looked));
}

int run_report_script(const std::vector<std::string>& args) {
    const char* env = std::getenv("SINTERDEM_PYTHON");
    const std::string python = env && *env ? env : kPython;
    if (access(python.c_str(), X_OK) != 0)
        throw std::runtime_error(
            fmt::format("{} is missing, and the plots need it with matplotlib: install the Debian package "
                        "python3-matplotlib "
                        "(apt-get install python3-matplotlib)",
                        python));
    const fs::path script = find_report_script();
    // -E: PYTHONPATH/PYTHONHOME of another interpreter (pyenv, conda) must not leak into the system one.
    std::vector<std::string> argv_s{python, "-E", script.string()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::fflush(stdout);
    std::fflush(stderr);
    pid_t pid = 0;
    if (const int rc = posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ); rc != 0)
        throw std::runtime_error(fmt::format("cannot start {}: {}", python, std::strerror(rc)));
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            throw std::runtime_error(fmt::format("waiting for {} failed: {}", python, std::strerror(errno)));
    if (!WIFEXITED(status))
        throw std::runtime_error(fmt::format("the report script {} was killed by signal {}", script.string(),
                                             WIFSIGNALED(status) ? WTERMSIG(status) : 0));
    const int code = WEXITSTATUS(status);
    return code == 0 ? kExitOk : (code == 2 ? kExitInput : kExitRuntime);
}

int report_command(const std::string& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw InputError(fmt::format(
            "{} is not a folder; expected the output folder of a run (sinterdem run ... --out DIR)", dir));
    if (!fs::is_regular_file(fs::path(dir) / "history.csv", ec))
        throw InputError(
            fmt::format("{} has no history.csv, so it is not the output folder of a run; expected a folder "
                        "written by sinterdem run ... --out DIR",
                        dir));
    // The report adds its files to the run's manifest: never while a run (or another report)
    // rewrites it. The lock is held until the script has ended.
    const std::optional<FolderLock> lock = FolderLock::try_lock(dir);
    if (!lock)
        throw InputError(
            fmt::format("{} is in use: a sinterdem run (or another report) is writing into it now; "
                        "report it when the run has ended, or after stopping it with Ctrl-C or SIGTERM "
                        "(--resume continues it)",
                        dir));
    return run_report_script({"run", dir});
}

}  // namespace sdem
