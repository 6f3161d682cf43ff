// SIGINT and SIGTERM during a run. The handler only records the signal (async-signal-safe); the
// runner polls between steps, writes a checkpoint and the outputs so far, and exits 130 / 143.
// A second signal of the same kind, before the runner got to it, terminates at once (the handler
// is installed with SA_RESETHAND), so a stuck run can still be stopped with a second Ctrl-C.
// Every loop that can run for long (the step loop, the specimen generation, a sweep's runs)
// polls at least once per step or grain, so a signal is answered within a second.
#pragma once

#include <stdexcept>
#include <string>

namespace sdem {

class InterruptScope {
  public:
    // Installs the handlers (and clears any signal recorded before); the destructor puts back the
    // handlers that were there before. Scopes nest: an inner one (a run inside a sweep) leaves
    // the outer one's handlers and recorded signal alone.
    InterruptScope();
    ~InterruptScope();
    InterruptScope(const InterruptScope&) = delete;
    InterruptScope& operator=(const InterruptScope&) = delete;
};

// The signal received since the scope began (SIGINT or SIGTERM), or 0.
int pending_interrupt();

// The name of a signal for messages ("SIGINT"), and the exit code of the interface for it.
const char* interrupt_name(int signal);
int interrupt_exit_code(int signal);

// Thrown by a long loop outside the step loop (the specimen generation) when a signal is
// pending: nothing is left to checkpoint, the command reports it and exits 130 / 143.
class Interrupted : public std::runtime_error {
  public:
    Interrupted(int signal, const std::string& during);
    int signal() const { return signal_; }

  private:
    int signal_;
};

// Throws Interrupted when a signal is pending; DURING names the work for the message.
void throw_if_interrupted(const char* during);

}  // namespace sdem
