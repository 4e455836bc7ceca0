// The list of measured cases, visited in the same order by every harness (host benchmark, callgrind
// count, Cortex-M harness). A visitor is called as v(c) with a fully initialised case c (kernels.hpp).
#pragma once

#include "kernels.hpp"
#include "vehicle_kernels.hpp"

namespace rcac_bench {

// The visit functions are kept out of line: inlined, every case of the suite would land in one giant
// function, which takes the compiler minutes to optimise.
template <class Scalar, int N, rcac::Kernel K, class Visitor>
RCAC_BENCH_NOINLINE void visit_rcac(Visitor& v, KernelFn fn, const char* symbol) {
  RcacCase<Scalar, N, K> c;
  c.init(fn, symbol, true, false);
  v(c);
  c.init(fn, symbol, false, false);
  v(c);
  if (N == 3) {  // the flown rate loop: PID regressor whose derivative entry is zero
    c.init(fn, symbol, true, true);
    v(c);
    c.init(fn, symbol, false, true);
    v(c);
  }
}

template <class Scalar, int LZ, int LU, int LT, class Visitor>
RCAC_BENCH_NOINLINE void visit_mimo(Visitor& v, KernelFn fn, const char* symbol, const char* variant) {
  MimoCase<Scalar, LZ, LU, LT> c;
  c.init(fn, symbol, variant);
  v(c);
}

template <class Scalar, rcac::RegressorKind Kind, class Visitor>
RCAC_BENCH_NOINLINE void visit_pid(Visitor& v, KernelFn fn, const char* symbol) {
  PidCase<Scalar, Kind> c;
  c.init(fn, symbol);
  v(c);
}

// A scalar map (MapCase) or a per-tick filter (FilterCase).
template <class Case, class Visitor>
RCAC_BENCH_NOINLINE void visit_map(Visitor& v, KernelFn fn, const char* symbol, const char* kernel,
                                   const char* variant, long flops) {
  Case c;
  c.init(fn, symbol, kernel, variant, flops);
  v(c);
}

// The vehicle cases (vehicle_kernels.hpp): large objects, on the heap of the host and in static
// storage of the Cortex-M harness would both work; a local keeps all harnesses alike (the M-profile
// stack is 1 MiB of RAM minus data).
template <class Visitor>
RCAC_BENCH_NOINLINE void visit_autopilot(Visitor& v) {
  AutopilotCase c;
  c.init(&kernel_autopilot_f, "kernel_autopilot_f", true);
  v(c);
  c.init(&kernel_autopilot_f, "kernel_autopilot_f", false);
  v(c);
  c.init(&kernel_autopilot_f, "kernel_autopilot_f", false, true);
  v(c);
  c.init(&kernel_autopilot_f, "kernel_autopilot_f", false, false, true);
  v(c);
  c.init(&kernel_autopilot_f, "kernel_autopilot_f", false, false, true, true);
  v(c);
}

#ifndef RCAC_BENCH_NO_PLANT
template <class Visitor>
RCAC_BENCH_NOINLINE void visit_plant(Visitor& v) {
  PlantCase c;
  c.init(&kernel_plant_step, "kernel_plant_step");
  v(c);
}
#endif

/// Options: which parts of the suite a target runs.
struct SuiteOptions {
  bool rcac_double = true;  // false on the Cortex-M4F (double is software floating point there)
  bool components = true;   // PID regressors, deadzones, normalisations
  bool autopilot = true;    // the whole adaptive autopilot step (float)
};

template <class Visitor>
void for_each_case(Visitor& v, const SuiteOptions& opt) {
#define RCAC_BENCH_VISIT_RCAC(name, Scalar, N) \
  visit_rcac<Scalar, N, rcac::default_kernel<Scalar, N>()>(v, &name, #name);
  RCAC_BENCH_RCAC_FLOAT_LIST(RCAC_BENCH_VISIT_RCAC)
#define RCAC_BENCH_VISIT_RCAC_OTHER(name, Scalar, N, K) \
  visit_rcac<Scalar, N, rcac::Kernel::K>(v, &name, #name);
  RCAC_BENCH_RCAC_OTHER_KERNEL_LIST(RCAC_BENCH_VISIT_RCAC_OTHER)
#undef RCAC_BENCH_VISIT_RCAC_OTHER
#ifndef RCAC_BENCH_NO_DOUBLE
  if (opt.rcac_double) {
    RCAC_BENCH_RCAC_DOUBLE_LIST(RCAC_BENCH_VISIT_RCAC)
  }
#endif
#undef RCAC_BENCH_VISIT_RCAC
#define RCAC_BENCH_VISIT_MIMO(name, Scalar, LZ, LU, LT, variant) \
  visit_mimo<Scalar, LZ, LU, LT>(v, &name, #name, variant);
  RCAC_BENCH_MIMO_FLOAT_LIST(RCAC_BENCH_VISIT_MIMO)
#ifndef RCAC_BENCH_NO_DOUBLE
  if (opt.rcac_double) {
    RCAC_BENCH_MIMO_DOUBLE_LIST(RCAC_BENCH_VISIT_MIMO)
  }
#endif
#undef RCAC_BENCH_VISIT_MIMO
  if (opt.autopilot) visit_autopilot(v);
#ifndef RCAC_BENCH_NO_PLANT
  visit_plant(v);  // host only (the plant is double; not built for the Cortex-M images)
#endif
  if (!opt.components) return;
#define RCAC_BENCH_VISIT_PID(name, Scalar, Kind) \
  visit_pid<Scalar, rcac::RegressorKind::Kind>(v, &name, #name);
  RCAC_BENCH_PID_LIST(RCAC_BENCH_VISIT_PID)
#undef RCAC_BENCH_VISIT_PID
#define RCAC_BENCH_VISIT_MAP(name, Map, kernel, variant, flops) \
  visit_map<MapCase<Map>>(v, &name, #name, kernel, variant, flops);
  RCAC_BENCH_MAP_LIST(RCAC_BENCH_VISIT_MAP)
#undef RCAC_BENCH_VISIT_MAP
#define RCAC_BENCH_VISIT_FILTER(name, Filter, kernel, variant, flops) \
  visit_map<FilterCase<Filter>>(v, &name, #name, kernel, variant, flops);
  RCAC_BENCH_FILTER_LIST(RCAC_BENCH_VISIT_FILTER)
#undef RCAC_BENCH_VISIT_FILTER
}

/// Runs warm-up steps untimed, then `count` steps each through timer.call(); returns whether every
/// timed step did what the case expects (for the updater: status `updated`).
template <class Case, class Timer>
bool run_case(Case& c, Timer& timer, int count) {
  for (int i = 0; i < Case::warmup_steps; ++i) c.fn(&c.state, c.next(), &c.out);
  bool ok = true;
  for (int i = 0; i < count; ++i) {
    const void* in = c.next();
    timer.call(c.fn, &c.state, in, &c.out);
    ok = ok && c.ok();
  }
  return ok;
}

}  // namespace rcac_bench
