// SIGINT and SIGTERM during a run. The handler only records the signal (async-signal-safe); the
// runner polls between steps, writes a checkpoint and the outputs so far, and exits 130 / 143.
// A second signal of the same kind, before the runner got to it, terminates at once (the handler
// is installed with SA_RESETHAND), so a stuck run can still be stopped with a second Ctrl-C.
#pragma once

namespace sdem {

class InterruptScope {
public:
    // Installs the handlers (and clears any signal recorded before); the destructor puts back the
    // handlers that were there before.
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

}  // namespace sdem
