// The wrappers, one non-inlined C function per kernel (kernels.hpp). Compiled once per target.
#include "kernels.hpp"

extern "C" RCAC_BENCH_NOINLINE void kernel_empty(void* s, const void* in, void* out) {
  // The calibration: the same call, nothing inside (the asm keeps it from being folded away).
  asm volatile("" : : "r"(s), "r"(in), "r"(out) : "memory");
}

RCAC_BENCH_RCAC_FLOAT_LIST(RCAC_BENCH_RCAC_KERNEL)
#ifndef RCAC_BENCH_NO_DOUBLE
RCAC_BENCH_RCAC_DOUBLE_LIST(RCAC_BENCH_RCAC_KERNEL)
#endif
RCAC_BENCH_PID_LIST(RCAC_BENCH_PID_KERNEL)
RCAC_BENCH_MAP_LIST(RCAC_BENCH_MAP_KERNEL)
