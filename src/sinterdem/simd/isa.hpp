// Instruction sets of the vector kernels, the processor's, and the one in use.
//
// Every build holds each kernel for every instruction set of this list (cmake/SinterdemIsa.cmake:
// a file named *_base.cpp, *_avx2.cpp or *_avx512.cpp is compiled for that set), and the kernels'
// callers choose one at run time through simd::pick (dispatch.hpp). The choice changes no result:
// each variant does the same IEEE operations in the same order as the scalar path, without fused
// multiply-adds, and a test compares every variant with it to the bit (src/sinterdem/simd/README.md).
//
// A file built for a wider instruction set must take nothing with external linkage from a header
// (no inline function, no template of the standard library): the linker keeps one copy of such a
// function for the whole program and may keep the wide one, which a processor without the
// instruction set cannot run. Build.IsaKernelsShareNoCode checks the objects.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace sdem::simd {

// In increasing order: each needs the ones before it.
enum class Isa : int {
    base = 0,    // x86-64 (SSE2), or any other processor: the scalar reference
    avx2 = 1,    // x86-64-v3: AVX2, FMA (never used: no fused multiply-add), BMI1/2
    avx512 = 2,  // x86-64-v4: AVX-512 F, BW, CD, DQ, VL
};

inline constexpr Isa kIsas[] = {Isa::base, Isa::avx2, Isa::avx512};

std::string_view isa_name(Isa isa);
// "base", "avx2" or "avx512"; nothing for any other text.
std::optional<Isa> parse_isa(std::string_view name);

// The widest instruction set this processor (and its operating system) runs and this build has
// kernels for; asked once.
Isa cpu_isa();

// The instruction sets this processor runs, base first: the ones the tests compare.
std::span<const Isa> supported_isas();

// The kernels' instruction set: cpu_isa(), or the lower one the environment variable
// SINTERDEM_ISA (base, avx2 or avx512) names.
Isa active_isa();

// What is wrong with SINTERDEM_ISA (an unknown name, or a set this processor lacks, which is then
// not used), or empty: the command line reports it as a usage error.
const std::string& isa_request_error();

// Makes the kernels use `isa` from here on, for the tests and tools that compare the paths;
// returns the set used before. Throws std::invalid_argument for a set the processor lacks. Call it
// between runs: a run's drift and force pass must agree on the path (the vector sweep's rows).
Isa use_isa(Isa isa);

// use_isa for a scope.
class ScopedIsa {
  public:
    explicit ScopedIsa(Isa isa) : previous_(use_isa(isa)) {}
    ~ScopedIsa() { use_isa(previous_); }
    ScopedIsa(const ScopedIsa&) = delete;
    ScopedIsa& operator=(const ScopedIsa&) = delete;

  private:
    Isa previous_;
};

}  // namespace sdem::simd
