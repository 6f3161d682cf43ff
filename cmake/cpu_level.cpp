// Prints the highest x86-64 micro-architecture level this processor runs (CMakeLists.txt,
// SINTERDEM_CPU=auto): 4 with AVX-512 (F, BW, CD, DQ, VL), 3 with AVX2, FMA, BMI1/2, else 1.
#include <cstdio>

int main() {
    int level = 1;
#if defined(__x86_64__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
        __builtin_cpu_supports("bmi2"))
        level = 3;
    if (level == 3 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
        __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl"))
        level = 4;
#endif
    std::printf("%d", level);
    return 0;
}
