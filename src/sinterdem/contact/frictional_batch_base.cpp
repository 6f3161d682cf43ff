// The batched frictional law for baseline x86-64 (SSE2), and the run-time choice of build.
#include "sinterdem/contact/frictional_batch.hpp"

namespace sdem {

namespace detail {
#define SDEM_BATCH_KERNEL frictional_batch_base
#include "sinterdem/contact/frictional_batch_kernel.inc"
#undef SDEM_BATCH_KERNEL

bool has_avx2() {
#if defined(__x86_64__) || defined(__i386__)
    static const bool yes = __builtin_cpu_supports("avx2");
    return yes;
#else
    return false;
#endif
}
}  // namespace detail

void evaluate_frictional_batch(FrictionalBatch& b, double dt) {
    static void (*const kernel)(FrictionalBatch&, double) =
        detail::has_avx2() ? detail::frictional_batch_avx2 : detail::frictional_batch_base;
    kernel(b, dt);
}

}  // namespace sdem
