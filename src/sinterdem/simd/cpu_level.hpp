// The highest x86-64 micro-architecture level this processor runs: 4 with AVX-512 (F, BW, CD, DQ,
// VL), 3 with AVX2, FMA and BMI1/2, else 1 (and 1 on any other processor). __builtin_cpu_supports
// also asks whether the operating system saves the vector registers.
//
// One detection serves the build and the run: the CMake probe cmake/cpu_level.cpp prints it to
// choose the build's -march (CMakeLists.txt, SINTERDEM_CPU=auto), and simd/isa.cpp takes the
// kernels' instruction set from it. So this header includes nothing of the project.
#pragma once

namespace sdem::simd {

inline int x86_64_level() {
#if defined(__x86_64__)
    __builtin_cpu_init();
    if (!(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
          __builtin_cpu_supports("bmi2")))
        return 1;
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
        __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512vl"))
        return 4;
    return 3;
#else
    return 1;
#endif
}

}  // namespace sdem::simd
