#include "sinterdem/simd/isa.hpp"

#include <array>
#include <atomic>
#include <cstdlib>
#include <stdexcept>

#include "sinterdem/simd/cpu_level.hpp"

namespace sdem::simd {

namespace {

Isa detect() {
#if SDEM_SIMD_X86
    const int level = x86_64_level();
    return level >= 4 ? Isa::avx512 : level >= 3 ? Isa::avx2 : Isa::base;
#else
    return Isa::base;
#endif
}

// The processor's set, the set in use (SINTERDEM_ISA, else the processor's), and what was wrong
// with SINTERDEM_ISA.
struct State {
    Isa cpu = detect();
    std::atomic<int> active{static_cast<int>(cpu)};
    std::string request_error;

    State() {
        const char* env = std::getenv("SINTERDEM_ISA");
        if (!env || !*env) return;
        const std::optional<Isa> asked = parse_isa(env);
        if (!asked)
            request_error = std::string("SINTERDEM_ISA=") + env + ": expected base, avx2 or avx512";
        else if (*asked > cpu)
            request_error = std::string("SINTERDEM_ISA=") + env + ": this processor runs at most " +
                            std::string(isa_name(cpu));
        else
            active.store(static_cast<int>(*asked), std::memory_order_relaxed);
    }
};

State& state() {
    static State s;
    return s;
}

}  // namespace

std::string_view isa_name(Isa isa) {
    switch (isa) {
        case Isa::base:
            return "base";
        case Isa::avx2:
            return "avx2";
        case Isa::avx512:
            return "avx512";
    }
    return "?";
}

std::optional<Isa> parse_isa(std::string_view name) {
    for (const Isa isa : kIsas)
        if (name == isa_name(isa)) return isa;
    return std::nullopt;
}

Isa cpu_isa() {
    return state().cpu;
}

std::span<const Isa> supported_isas() {
    return {kIsas, static_cast<std::size_t>(cpu_isa()) + 1};
}

Isa active_isa() {
    return static_cast<Isa>(state().active.load(std::memory_order_relaxed));
}

const std::string& isa_request_error() {
    return state().request_error;
}

Isa use_isa(Isa isa) {
    if (isa > cpu_isa())
        throw std::invalid_argument("use_isa: this processor runs at most " +
                                    std::string(isa_name(cpu_isa())));
    return static_cast<Isa>(state().active.exchange(static_cast<int>(isa), std::memory_order_relaxed));
}

}  // namespace sdem::simd
