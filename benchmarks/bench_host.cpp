// Host micro-benchmarks (Google Benchmark) of every kernel of suite.hpp and of the baseline, on the same
// data, through the same wrapper call. Names: kernel/impl/scalar/n_theta/form/variant. The counter
// `flops` is the analytic count (flops.hpp); `not_updated` counts timed updater steps whose status was
// not `updated` (must be 0 for the time to mean what it says).
#include <benchmark/benchmark.h>

#include <string>

#include "baseline_case.hpp"
#include "suite.hpp"

namespace {

std::string case_name(const rcac_bench::CaseInfo& i) {
  return std::string(i.kernel) + "/" + i.impl + "/" + i.scalar + "/" + std::to_string(i.n_theta) + "/" + i.form +
         "/" + (i.variant[0] != '\0' ? i.variant : "-");
}

template <class Case>
void run(Case& c, const Case& initial, benchmark::State& st) {
  c = initial;  // every run starts from the same state (Google Benchmark may run a case several times)
  for (int i = 0; i < Case::warmup_steps; ++i) c.fn(&c.state, c.next(), &c.out);
  long bad = 0;
  for (auto _ : st) {
    const void* in = c.next();
    c.fn(&c.state, in, &c.out);
    benchmark::ClobberMemory();
    bad += c.ok() ? 0 : 1;
  }
  st.counters["flops"] = static_cast<double>(c.info.flops);
  st.counters["not_updated"] = static_cast<double>(bad);
}

struct Registrar {
  template <class Case>
  void operator()(Case& c) {
    // Kept for the whole program: the registered lambdas refer to them.
    auto* live = new Case(c);
    auto* initial = new Case(c);
    benchmark::RegisterBenchmark(case_name(c.info).c_str(),
                                 [live, initial](benchmark::State& st) { run(*live, *initial, st); });
  }
};

}  // namespace

int main(int argc, char** argv) {
  Registrar r;
  {
    // The call overhead alone: the same wrapper call of an empty kernel (subtracted in no reported ns;
    // shown beside them).
    auto* empty = new rcac_bench::RcacCase<float, 3>;
    empty->init(&kernel_empty, "kernel_empty", true, false);
    empty->info.kernel = "empty";
    r(*empty);
    delete empty;
  }
  rcac_bench::for_each_case(r, rcac_bench::SuiteOptions{});
  rcac_bench::for_each_baseline_case(r);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
