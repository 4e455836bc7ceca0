// The wrappers, one non-inlined C function per kernel (kernels.hpp). Compiled once per target; split
// over three files (float updater, double updater, components) so that builds run in parallel.
#include "kernels.hpp"

extern "C" RCAC_BENCH_NOINLINE void kernel_empty(void* s, const void* in, void* out) {
  // The calibration: the same call, nothing inside (the asm keeps it from being folded away).
  asm volatile("" : : "r"(s), "r"(in), "r"(out) : "memory");
}

RCAC_BENCH_RCAC_FLOAT_LIST(RCAC_BENCH_RCAC_KERNEL)
RCAC_BENCH_RCAC_OTHER_KERNEL_LIST(RCAC_BENCH_RCAC_OTHER_KERNEL)
RCAC_BENCH_MIMO_FLOAT_LIST(RCAC_BENCH_MIMO_KERNEL)
