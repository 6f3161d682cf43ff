// Prints the highest x86-64 micro-architecture level this processor runs (CMakeLists.txt,
// SINTERDEM_CPU=auto), by the detection the kernels' dispatch uses (src/sinterdem/simd/cpu_level.hpp).
#include <cstdio>

#include "sinterdem/simd/cpu_level.hpp"

int main() {
    std::printf("%d", sdem::simd::x86_64_level());
    return 0;
}
