#include "sinterdem/core/interrupt.hpp"

#include <signal.h>

#include <csignal>

#include "sinterdem/core/error.hpp"

namespace sdem {

namespace {

volatile std::sig_atomic_t g_signal = 0;
struct sigaction g_previous_int, g_previous_term;
int g_depth = 0;  // nesting of InterruptScope

extern "C" void record_signal(int signal) {
    g_signal = signal;
}

}  // namespace

InterruptScope::InterruptScope() {
    if (g_depth++ > 0) return;
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = record_signal;
    sigemptyset(&sa.sa_mask);
    // SA_RESTART: system calls (writes of outputs) continue rather than fail with EINTR.
    sa.sa_flags = SA_RESTART | SA_RESETHAND;
    sigaction(SIGINT, &sa, &g_previous_int);
    sigaction(SIGTERM, &sa, &g_previous_term);
}

InterruptScope::~InterruptScope() {
    if (--g_depth > 0) return;
    sigaction(SIGINT, &g_previous_int, nullptr);
    sigaction(SIGTERM, &g_previous_term, nullptr);
}

int pending_interrupt() {
    return g_signal;
}

const char* interrupt_name(int signal) {
    return signal == SIGTERM ? "SIGTERM" : "SIGINT";
}

int interrupt_exit_code(int signal) {
    return signal == SIGTERM ? kExitSigterm : kExitSigint;
}

Interrupted::Interrupted(int signal, const std::string& during)
    : std::runtime_error(std::string("interrupted by ") + interrupt_name(signal) + " during " + during),
      signal_(signal) {}

void throw_if_interrupted(const char* during) {
    if (const int signal = g_signal) throw Interrupted(signal, during);
}

}  // namespace sdem
