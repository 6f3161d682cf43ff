// The batched frictional law built for AVX2 (four contacts per instruction); only called when the
// processor has AVX2. No FMA: fused multiply-adds would round differently from the scalar law.
#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/frictional_law.hpp"

namespace sdem::detail {
#define SDEM_BATCH_KERNEL frictional_batch_avx2
#include "sinterdem/contact/frictional_batch_kernel.inc"
#undef SDEM_BATCH_KERNEL
}  // namespace sdem::detail
