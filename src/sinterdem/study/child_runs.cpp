#include "sinterdem/study/child_runs.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <thread>

#include <fmt/format.h>

#include "sinterdem/core/error.hpp"
#include "sinterdem/core/interrupt.hpp"

namespace sdem {

int run_resuming(const Case& c, RunOptions ro) {
    try {
        return run_case(c, ro);
    } catch (const InputError&) {
        if (!ro.resume) throw;
        ro.resume = false;
        ro.force = true;
        return run_case(c, ro);
    }
}

namespace {

// Starts C in a child process of its own process group (a terminal's Ctrl-C reaches it only as
// passed on by the parent, once) and returns its id; the child exits with the run's code.
pid_t start_run_process(const Case& c, const RunOptions& ro) {
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0)
        throw RuntimeFailure(
            fmt::format("cannot start a process for the run in {}: {}", ro.out_dir, std::strerror(errno)));
    if (pid == 0) {
        ::setpgid(0, 0);
        int code = kExitRuntime;
        try {
            code = run_resuming(c, ro);
        } catch (const InputError& e) {
            fmt::print(stderr, "sinterdem: {}\n", e.what());
            code = kExitInput;
        } catch (const std::exception& e) {
            fmt::print(stderr, "sinterdem: the run in {} failed: {}\n", ro.out_dir, e.what());
        }
        std::fflush(nullptr);
        ::_exit(code);
    }
    ::setpgid(pid, pid);
    return pid;
}

}  // namespace

std::vector<int> run_processes(const std::vector<ProcessRun>& runs, int jobs, bool quiet) {
    std::vector<int> codes(runs.size(), -1);
    std::map<pid_t, std::size_t> running;
    std::size_t next = 0;
    bool passed_on = false;
    for (;;) {
        while (!pending_interrupt() && static_cast<int>(running.size()) < jobs && next < runs.size()) {
            if (!quiet) fmt::print(stderr, "{}", runs[next].announce);
            running[start_run_process(runs[next].c, runs[next].options)] = next;
            ++next;
        }
        if (running.empty()) break;
        bool reaped = false;
        for (auto it = running.begin(); it != running.end();) {
            int status = 0;
            const pid_t r = ::waitpid(it->first, &status, WNOHANG);
            if (r == it->first || (r < 0 && errno == ECHILD)) {
                codes[it->second] = r < 0                 ? kExitRuntime
                                    : WIFEXITED(status)   ? WEXITSTATUS(status)
                                    : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                                          : kExitRuntime;
                it = running.erase(it);
                reaped = true;
            } else {
                ++it;
            }
        }
        if (const int signal = pending_interrupt(); signal && !passed_on) {
            for (const auto& [pid, k] : running) ::kill(pid, signal);
            passed_on = true;
        }
        if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return codes;
}

}  // namespace sdem
