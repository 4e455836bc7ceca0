// The baseline's wrappers (host only; the baseline allocates).
#include "baseline_case.hpp"

extern "C" RCAC_BENCH_NOINLINE void kernel_baseline_f(void* s, const void* in, void* out) {
  rcac_bench::baseline_body<float>(s, in, out);
}
extern "C" RCAC_BENCH_NOINLINE void kernel_baseline_d(void* s, const void* in, void* out) {
  rcac_bench::baseline_body<double>(s, in, out);
}
