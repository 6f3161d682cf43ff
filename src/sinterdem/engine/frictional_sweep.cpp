// The run-time choice of the vector sweep: taken where the processor has AVX-512 and the kernels'
// instruction set (simd/isa.hpp) is not set lower.
#include "sinterdem/engine/frictional_sweep.hpp"

#include <stdexcept>

#include "sinterdem/simd/dispatch.hpp"

namespace sdem {

namespace {
using SweepFn = void(const FrictionalSweep&, FrictionalBatch&, std::uint32_t, std::uint32_t, double);

[[noreturn]] void no_sweep(const FrictionalSweep&, FrictionalBatch&, std::uint32_t, std::uint32_t, double) {
    throw std::logic_error("sweep_frictional_pairs: the vector sweep needs AVX-512");
}
}  // namespace

bool frictional_sweep_available() {
    return simd::pick<SweepFn>(nullptr, nullptr, SDEM_SIMD_VARIANT(detail::sweep_frictional_pairs_avx512)) !=
           nullptr;
}

void sweep_frictional_pairs(const FrictionalSweep& s, FrictionalBatch& batch, std::uint32_t k_begin,
                            std::uint32_t k_end, double dt) {
    simd::pick<SweepFn>(no_sweep, nullptr, SDEM_SIMD_VARIANT(detail::sweep_frictional_pairs_avx512))(
        s, batch, k_begin, k_end, dt);
}

}  // namespace sdem
