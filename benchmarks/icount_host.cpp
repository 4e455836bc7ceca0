// Host instruction counts per kernel call, under valgrind --tool=callgrind --collect-atstart=no.
// Collection is switched on only around each timed call (timed_call), and the totals are dumped once per
// case with the case's number as the trigger name ("case<i>"); run_host.sh subtracts the empty-call
// calibration (case0) and divides by the number of calls. Prints one line per case:
//   CASE <i> <kernel> <impl> <scalar> <n_theta> <form> <variant|-> <flops> <symbol> <calls> <ok>
// Outside valgrind it runs and prints the same lines (the client requests are no-ops).
#include <valgrind/callgrind.h>

#include <cstdio>

#include "baseline_case.hpp"
#include "suite.hpp"

extern "C" RCAC_BENCH_NOINLINE void timed_call(rcac_bench::KernelFn fn, void* s, const void* in, void* out) {
  CALLGRIND_TOGGLE_COLLECT;
  fn(s, in, out);
  CALLGRIND_TOGGLE_COLLECT;
}

namespace {

constexpr int kCalls = 1000;

struct CgTimer {
  void call(rcac_bench::KernelFn fn, void* s, const void* in, void* out) { timed_call(fn, s, in, out); }
};

struct Counter {
  int index = 0;
  template <class Case>
  void operator()(Case& c) {
    CgTimer t;
    const bool ok = rcac_bench::run_case(c, t, kCalls);
    char trigger[32];
    std::snprintf(trigger, sizeof trigger, "case%d", index);
    CALLGRIND_DUMP_STATS_AT(trigger);
    const auto& i = c.info;
    std::printf("CASE %d %s %s %s %d %s %s %ld %s %d %d\n", index, i.kernel, i.impl, i.scalar, i.n_theta, i.form,
                i.variant[0] != '\0' ? i.variant : "-", i.flops, i.symbol, kCalls, ok ? 1 : 0);
    ++index;
  }
};

}  // namespace

int main() {
  Counter counter;
  {
    // case0: the calibration, the same timed call of an empty wrapper.
    auto* empty = new rcac_bench::RcacCase<float, 3>;
    empty->init(&kernel_empty, "kernel_empty", true, false);
    empty->info.kernel = "empty";
    counter(*empty);
    delete empty;
  }
  rcac_bench::for_each_case(counter, rcac_bench::SuiteOptions{});
  rcac_bench::for_each_baseline_case(counter);
  return 0;
}
