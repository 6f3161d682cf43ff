// The sinterdem binary as a child process a test can signal (SIGINT, SIGTERM, SIGKILL) while it
// runs; output goes to a log file.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace proc {

class Child {
  public:
    // Starts `sinterdem ARGS...` with stdout and stderr appended to LOG.
    Child(const std::vector<std::string>& args, const std::filesystem::path& log) {
        std::vector<std::string> argv_text{SINTERDEM_BINARY};
        argv_text.insert(argv_text.end(), args.begin(), args.end());
        std::vector<char*> argv;
        for (auto& a : argv_text) argv.push_back(a.data());
        argv.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                         0644);
        posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
        const int rc = posix_spawn(&pid_, argv_text[0].c_str(), &actions, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&actions);
        if (rc != 0) throw std::runtime_error("cannot start " + argv_text[0]);
    }
    ~Child() {
        if (!done_) {
            ::kill(pid_, SIGKILL);
            wait();
        }
    }
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;

    void signal(int sig) const { ::kill(pid_, sig); }

    // Whether the child has ended (reaps it).
    bool finished() {
        if (done_) return true;
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) record(status);
        return done_;
    }

    // Waits for the end: the exit code, or 128 + the signal that killed it (as a shell reports it).
    int wait() {
        if (!done_) {
            int status = 0;
            while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
            }
            record(status);
        }
        return code_;
    }

  private:
    void record(int status) {
        done_ = true;
        code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    pid_t pid_ = -1;
    bool done_ = false;
    int code_ = -1;
};

// Polls READY every millisecond until it is true; false when the child ended first or after
// TIMEOUT_S seconds.
template <class Ready>
bool wait_until(Child& child, Ready&& ready, double timeout_s = 20.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
        if (ready()) return true;
        if (child.finished()) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
}

}  // namespace proc
