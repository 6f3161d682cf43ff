// The batched frictional law built for AVX-512 (eight contacts per instruction, 32 vector
// registers); only called when the processor has AVX-512. No FMA, as in the other builds.
#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/frictional_law.hpp"

namespace sdem::detail {
#define SDEM_BATCH_KERNEL frictional_batch_avx512
#include "sinterdem/contact/frictional_batch_kernel.inc"
#undef SDEM_BATCH_KERNEL
}  // namespace sdem::detail
