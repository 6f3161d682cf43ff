// The run-time choice among the builds of the batched frictional law (simd/dispatch.hpp).
#include "sinterdem/contact/frictional_batch.hpp"

#include "sinterdem/simd/dispatch.hpp"

namespace sdem {

void evaluate_frictional_batch(FrictionalBatch& b, double dt) {
    simd::pick(detail::frictional_batch_base, SDEM_SIMD_VARIANT(detail::frictional_batch_avx2),
               SDEM_SIMD_VARIANT(detail::frictional_batch_avx512))(b, dt);
}

}  // namespace sdem
