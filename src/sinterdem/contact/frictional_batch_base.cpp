// The batched frictional law built for baseline x86-64 (SSE2, two contacts per instruction): the
// path of processors without AVX2, and the reference the wider builds are compared with.
#include "sinterdem/contact/frictional_batch.hpp"
#include "sinterdem/contact/frictional_law.hpp"

namespace sdem::detail {
#define SDEM_BATCH_KERNEL frictional_batch_base
#include "sinterdem/contact/frictional_batch_kernel.inc"
#undef SDEM_BATCH_KERNEL
}  // namespace sdem::detail
