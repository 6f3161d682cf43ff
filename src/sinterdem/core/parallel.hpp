// Loops over fewer items than this run on one thread: forking threads costs more than it saves,
// and busy-waiting threads on an oversubscribed machine can make tiny cases hundreds of times
// slower. The results do not depend on it (every loop is deterministic for any thread count).
#pragma once

#include <cstddef>

namespace sdem {

inline constexpr std::size_t kParallelMin = 2048;

// The body of a short busy wait for another thread (the x86 PAUSE hint; nothing elsewhere).
inline void spin_pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

}  // namespace sdem
