// The run-time choice among a kernel's builds for each instruction set (isa.hpp).
#pragma once

#include <type_traits>

#include "sinterdem/simd/isa.hpp"

// The address of a kernel variant built for a wider instruction set (*_avx2.cpp, *_avx512.cpp),
// or nullptr in a build that has none (not x86-64: cmake/SinterdemIsa.cmake builds them there
// only).
#if SDEM_SIMD_X86
#define SDEM_SIMD_VARIANT(fn) (&(fn))
#else
#define SDEM_SIMD_VARIANT(fn) nullptr
#endif

namespace sdem::simd {

// The variant for active_isa(): the widest of those given (not nullptr) that does not exceed it.
// A load and a compare: cheap enough to call per batch, so use_isa takes effect at once.
template <class Fn>
Fn* pick(Fn* base, std::type_identity_t<Fn*> avx2, std::type_identity_t<Fn*> avx512) {
    const Isa isa = active_isa();
    if (isa >= Isa::avx512 && avx512 != nullptr) return avx512;
    if (isa >= Isa::avx2 && avx2 != nullptr) return avx2;
    return base;
}

}  // namespace sdem::simd
