// The baseline (baseline_rcac.hpp) as a measurable case on the same data as RcacCase. Host only: the
// baseline allocates.
#pragma once

#include "baseline_rcac.hpp"
#include "kernels.hpp"

extern "C" void kernel_baseline_f(void* s, const void* in, void* out);
extern "C" void kernel_baseline_d(void* s, const void* in, void* out);

namespace rcac_bench {

template <class Scalar>
struct BaselineIn {
  Scalar z;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> phi;
  Scalar u_prev;
};

template <class Scalar>
inline void baseline_body(void* s, const void* in, void* out) {
  auto& b = *static_cast<BaselineRcac<Scalar>*>(s);
  const auto& x = *static_cast<const BaselineIn<Scalar>*>(in);
  auto& o = *static_cast<StepOut<Scalar>*>(out);
  o.u = b.step(x.z, x.phi, x.u_prev);
  o.status = 0;
}

template <class Scalar>
struct BaselineCase {
  using B = BaselineRcac<Scalar>;
  B state;
  BaselineIn<Scalar> table[RCAC_BENCH_TABLE];
  StepOut<Scalar> out;
  int idx = 0;
  CaseInfo info;
  KernelFn fn;

  /// The same configuration and input table as RcacCase<Scalar, n>::init.
  template <int N>
  void init(bool two_row, bool third_zero) {
    fn = sizeof(Scalar) == 4 ? &kernel_baseline_f : &kernel_baseline_d;
    info = {"rcac_step", "baseline", scalar_name<Scalar>(), N, two_row ? "two-row" : "one-row",
            third_zero ? "third-zero" : "", rcac_step_flops(N, 2, two_row, false),
            sizeof(Scalar) == 4 ? "kernel_baseline_f" : "kernel_baseline_d"};
    const auto c = flown_config<Scalar, N>(two_row);
    state.configure(typename B::Mat(c.p0), typename B::Vec(c.theta0), c.rz, c.ru, c.lambda,
                    typename B::Vec(c.filter), c.warmup);
    Lcg g;
    for (auto& e : table) {
      e.z = Scalar(0.5) * g.next<Scalar>();
      e.phi.resize(N);
      for (int i = 0; i < N; ++i) e.phi(i) = g.next<Scalar>();
      if (third_zero && N >= 3) e.phi(2) = Scalar(0);
      e.u_prev = Scalar(0);
    }
    out = {};
    idx = 0;
  }
  const void* next() noexcept {
    auto& e = table[idx];
    e.u_prev = out.u;
    idx = next_index(idx);
    return &e;
  }
  bool ok() const noexcept { return true; }
  static constexpr int warmup_steps = 8;
};

template <class Scalar, int N, class Visitor>
void visit_baseline(Visitor& v) {
  auto c = new BaselineCase<Scalar>;  // large (dynamic members); kept alive by the visitor if it wants
  c->template init<N>(true, false);
  v(*c);
  c->template init<N>(false, false);
  v(*c);
  if (N == 3) {
    c->template init<N>(true, true);
    v(*c);
    c->template init<N>(false, true);
    v(*c);
  }
  delete c;
}

template <class Visitor>
void for_each_baseline_case(Visitor& v) {
  visit_baseline<float, 1>(v);
  visit_baseline<float, 2>(v);
  visit_baseline<float, 3>(v);
  visit_baseline<float, 4>(v);
  visit_baseline<float, 6>(v);
  visit_baseline<float, 12>(v);
  visit_baseline<double, 1>(v);
  visit_baseline<double, 2>(v);
  visit_baseline<double, 3>(v);
  visit_baseline<double, 4>(v);
  visit_baseline<double, 6>(v);
  visit_baseline<double, 12>(v);
}

}  // namespace rcac_bench
