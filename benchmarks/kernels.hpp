// The measured kernels, shared by the host benchmark (Google Benchmark), the host instruction count
// (callgrind) and the bare-metal Cortex-M harness, so that all three run the same code on the same data.
//
// Every kernel is one small non-inlined wrapper with the signature `void(void* state, const void* in,
// void* out)` (KernelFn), called through a function pointer: the call overhead is the same for every
// kernel and is removed by an empty-call calibration (kernel_empty). The wrappers have C names so that
// nm, objdump and -fstack-usage can name them; the kernel itself (Rcac::step, inlined or not) is
// everything reachable from the wrapper.
//
// Inputs are precomputed tables (a fixed LCG, no <random>, identical on every target); the previous
// output u_k is fed back as the next step's applied u_{k−1}, as in flight.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "flops.hpp"
#include "rcac/core/deadzone.hpp"
#include "rcac/core/gain_compression.hpp"
#include "rcac/core/noise_floor.hpp"
#include "rcac/core/mimo_updater.hpp"
#include "rcac/core/normalization.hpp"
#include "rcac/core/regressor.hpp"
#include "rcac/core/updater.hpp"

#define RCAC_BENCH_NOINLINE __attribute__((noinline))

#ifndef RCAC_BENCH_TABLE
#define RCAC_BENCH_TABLE 1024  // input samples per kernel, cycled
#endif

namespace rcac_bench {

/// The next index into a kernel's input table, cycling.
constexpr int next_index(int idx) noexcept { return idx + 1 == RCAC_BENCH_TABLE ? 0 : idx + 1; }

using KernelFn = void (*)(void* state, const void* in, void* out);

/// What a measurement reports beside its count (the JSON fields of the benchmark tables).
struct CaseInfo {
  const char* kernel;   // rcac_step, pid_regressor, deadzone, normalization
  const char* impl;     // rcac | baseline
  const char* scalar;   // float | double
  int n_theta;          // lθ (size of φ for regressors, 1 for scalar maps)
  const char* form;     // two-row | one-row | - (not an updater)
  const char* variant;  // e.g. third-zero (φ's third entry is 0: the flown lθ = 3 rate loop), PI, erf
  long flops;           // analytic, flops.hpp
  const char* symbol;   // the wrapper's C name
};

/// Deterministic uniform numbers in [−1, 1) (Numerical Recipes' LCG), the same on every target.
struct Lcg {
  std::uint32_t s = 12345u;
  template <class Scalar>
  Scalar next() noexcept {
    s = s * 1664525u + 1013904223u;
    const auto m = static_cast<std::int32_t>(s >> 8);  // 24 random bits
    return static_cast<Scalar>(m) * Scalar(1.0 / 8388608.0) - Scalar(1);
  }
};

template <class Scalar, int N>
struct StepIn {
  Scalar z;
  Scalar phi[static_cast<unsigned>(N)];
  Scalar u_prev;
};

template <class Scalar>
struct StepOut {
  Scalar u = Scalar(0);
  int status = -1;
};

template <class Scalar>
constexpr const char* scalar_name() noexcept {
  return sizeof(Scalar) == 4 ? "float" : "double";
}

// ---- the RCAC step ------------------------------------------------------------------------------

/// The flown rate-loop hyperparameters (docs/algorithm.md §9, simulation P₀): N = [0, −10], P₀ = 1.1e−3·I,
/// R_z = 1, R_u = 0.1 (two-row) or 0 (one-row), λ = 1, θ₀ = 0.
template <class Scalar, int N>
typename rcac::Rcac<Scalar, N, 2>::Config flown_config(bool two_row) noexcept {
  typename rcac::Rcac<Scalar, N, 2>::Config c;
  c.filter(0) = Scalar(0);
  c.filter(1) = Scalar(-10);
  c.set_p0(Scalar(1.1e-3));
  c.rz = Scalar(1);
  c.ru = two_row ? Scalar(0.1) : Scalar(0);
  c.lambda = Scalar(1);
  return c;
}

template <class Scalar, int N, rcac::Kernel K = rcac::default_kernel<Scalar, N>()>
inline void rcac_step_body(void* s, const void* in, void* out) noexcept {
  auto& r = *static_cast<rcac::Rcac<Scalar, N, 2, K>*>(s);
  const auto& x = *static_cast<const StepIn<Scalar, N>*>(in);
  const auto res = r.step(x.z, Eigen::Map<const Eigen::Matrix<Scalar, 1, N>>(x.phi), x.u_prev);
  auto& o = *static_cast<StepOut<Scalar>*>(out);
  o.u = res.u;
  o.status = static_cast<int>(res.status);
}

/// A measurable case: state, input table, output, and how to run one more step.
/// K: the updater's kernel; a row whose kernel is not the target's default names it in its variant
/// (`sse-kernel`, `scalar-kernel`: on x86-64, float, the other kernel beside the default for lθ 2-4).
template <class Scalar, int N, rcac::Kernel K = rcac::default_kernel<Scalar, N>()>
struct RcacCase {
  using State = rcac::Rcac<Scalar, N, 2, K>;
  static constexpr bool non_default = K != rcac::default_kernel<Scalar, N>();
  using In = StepIn<Scalar, N>;
  State state;
  In table[RCAC_BENCH_TABLE];
  StepOut<Scalar> out;
  int idx = 0;
  CaseInfo info;
  KernelFn fn;

  void init(KernelFn kernel, const char* symbol, bool two_row, bool third_zero) noexcept {
    fn = kernel;
    const char* other = K == rcac::Kernel::scalar ? "scalar-kernel" : "sse-kernel";
    const char* variant = !non_default ? (third_zero ? "third-zero" : "")
                                       : (third_zero ? (K == rcac::Kernel::scalar ? "third-zero+scalar-kernel"
                                                                                  : "third-zero+sse-kernel")
                                                     : other);
    info = {"rcac_step", "rcac", scalar_name<Scalar>(), N, two_row ? "two-row" : "one-row", variant,
            rcac_bench::rcac_step_flops(N, 2, two_row, false), symbol};
    (void)state.configure(flown_config<Scalar, N>(two_row));
    Lcg g;
    for (auto& e : table) {
      e.z = Scalar(0.5) * g.next<Scalar>();
      for (int i = 0; i < N; ++i) e.phi[i] = g.next<Scalar>();
      if (third_zero && N >= 3) e.phi[2] = Scalar(0);
      e.u_prev = Scalar(0);
    }
    out = {};
    idx = 0;
  }
  /// The input of the next step (u_prev = the last output), as the `in` argument of fn.
  const void* next() noexcept {
    In& e = table[idx];
    e.u_prev = out.u;
    idx = next_index(idx);
    return &e;
  }
  bool ok() const noexcept { return out.status == static_cast<int>(rcac::StepStatus::updated); }
  static constexpr int warmup_steps = 8;  // the histories fill after n_f = 2; then a few updates
};

// ---- the MIMO RCAC step -------------------------------------------------------------------------

template <class Scalar, int LZ, int LU, int LT>
struct MimoStepIn {
  Scalar z[static_cast<unsigned>(LZ)];
  Scalar phi[static_cast<unsigned>(LU * LT)];  // Φ_k, column-major (Eigen's layout)
  Scalar u_prev[static_cast<unsigned>(LU)];
};

template <class Scalar, int LU>
struct MimoStepOut {
  Scalar u[static_cast<unsigned>(LU)] = {};
  int status = -1;
};

/// MimoRcac<Scalar, LZ, LU, LT, 2>: the flown rate loop's hyperparameters per channel (N_1 = 0,
/// N_2 = −10·I plus cross terms of 1, P₀ = 1.1e−3·I, R_z = I, R_u = 0.1·I, λ = 1), so the step has the
/// full l_z + l_u rows, as the SISO two-row rows it is compared with (docs/benchmarks.md).
template <class Scalar, int LZ, int LU, int LT>
using MimoState = rcac::MimoRcac<Scalar, LZ, LU, LT, 2>;

template <class Scalar, int LZ, int LU, int LT>
inline void mimo_step_body(void* s, const void* in, void* out) noexcept {
  using R = MimoState<Scalar, LZ, LU, LT>;
  auto& r = *static_cast<R*>(s);
  const auto& x = *static_cast<const MimoStepIn<Scalar, LZ, LU, LT>*>(in);
  const auto res = r.step(Eigen::Map<const typename R::ZVector>(x.z), Eigen::Map<const typename R::Regressor>(x.phi),
                          Eigen::Map<const typename R::UVector>(x.u_prev));
  auto& o = *static_cast<MimoStepOut<Scalar, LU>*>(out);
  for (int i = 0; i < LU; ++i) o.u[i] = res.u(i);
  o.status = static_cast<int>(res.status);
}

template <class Scalar, int LZ, int LU, int LT>
struct MimoCase {
  using State = MimoState<Scalar, LZ, LU, LT>;
  using In = MimoStepIn<Scalar, LZ, LU, LT>;
  State state;
  In table[RCAC_BENCH_TABLE];
  MimoStepOut<Scalar, LU> out;
  int idx = 0;
  CaseInfo info;
  KernelFn fn;

  void init(KernelFn kernel, const char* symbol, const char* variant) noexcept {
    fn = kernel;
    info = {"mimo_step", "rcac", scalar_name<Scalar>(), LT, "two-row", variant,
            rcac_bench::mimo_step_flops(LZ, LU, LT, 2, true, false), symbol};
    typename State::Config c;
    c.tap(1).setZero();
    c.tap(2).setConstant(Scalar(1));
    for (int i = 0; i < LZ && i < LU; ++i) c.tap(2)(i, i) = Scalar(-10);
    c.set_p0(Scalar(1.1e-3));
    for (int i = 0; i < LU; ++i)
      for (int j = 0; j < LU; ++j) c.ru(i, j) = i == j ? Scalar(0.1) : Scalar(0);
    (void)state.configure(c);
    Lcg g;
    for (auto& e : table) {
      for (auto& v : e.z) v = Scalar(0.5) * g.next<Scalar>();
      for (auto& v : e.phi) v = g.next<Scalar>();
      for (auto& v : e.u_prev) v = Scalar(0);
    }
    out = {};
    idx = 0;
  }
  const void* next() noexcept {
    In& e = table[idx];
    for (int i = 0; i < LU; ++i) e.u_prev[i] = out.u[i];
    idx = next_index(idx);
    return &e;
  }
  bool ok() const noexcept { return out.status == static_cast<int>(rcac::StepStatus::updated); }
  static constexpr int warmup_steps = 8;
};

// ---- PID regressors -----------------------------------------------------------------------------

template <class Scalar>
struct PhiOut {
  Scalar phi[4] = {};
};

template <class Scalar, rcac::RegressorKind Kind>
inline void pid_body(void* s, const void* in, void* out) noexcept {
  using Reg = rcac::PidRegressor<Scalar, Kind>;
  auto& reg = *static_cast<Reg*>(s);
  const auto row = reg.step(*static_cast<const Scalar*>(in));
  auto& o = *static_cast<PhiOut<Scalar>*>(out);
  for (int i = 0; i < Reg::size; ++i) o.phi[i] = row(i);
}

template <class Scalar, rcac::RegressorKind Kind>
struct PidCase {
  using State = rcac::PidRegressor<Scalar, Kind>;
  State state;
  Scalar table[RCAC_BENCH_TABLE];
  PhiOut<Scalar> out;
  int idx = 0;
  CaseInfo info;
  KernelFn fn;
  void init(KernelFn kernel, const char* symbol) noexcept {
    fn = kernel;
    info = {"pid_regressor", "rcac", scalar_name<Scalar>(), State::size, "-", rcac::to_string(Kind),
            pid_regressor_flops(State::has_integral, State::has_derivative), symbol};
    state.reset();
    Lcg g;
    for (auto& e : table) e = Scalar(0.5) * g.next<Scalar>();
    idx = 0;
  }
  const void* next() noexcept {
    const Scalar* e = &table[idx];
    idx = next_index(idx);
    return e;
  }
  bool ok() const noexcept { return true; }
  static constexpr int warmup_steps = 2;
};

// ---- deadzones and normalisations (scalar maps) --------------------------------------------------

template <class Map>
inline void map_body(void* s, const void* in, void* out) noexcept {
  using Scalar = typename Map::scalar_type;
  *static_cast<Scalar*>(out) = (*static_cast<const Map*>(s))(*static_cast<const Scalar*>(in));
}

/// What the scalar-map and filter cases share: W uniform values in [-0.1, 0.1) per table entry,
/// cycled, and the output the kernel writes.
template <class Scalar, std::size_t W>
struct TableCase {
  Scalar table[RCAC_BENCH_TABLE][W];
  Scalar out = Scalar(0);
  int idx = 0;
  CaseInfo info;
  KernelFn fn;
  void fill(KernelFn kernel, const char* symbol, const char* kernel_name, const char* variant,
            long flops, int n_theta) noexcept {
    fn = kernel;
    info = {kernel_name, "rcac", scalar_name<Scalar>(), n_theta, "-", variant, flops, symbol};
    Lcg g;
    for (auto& row : table)
      for (auto& e : row) e = Scalar(0.1) * g.next<Scalar>();
    idx = 0;
  }
  const void* next() noexcept {
    const Scalar* e = table[idx];
    idx = next_index(idx);
    return e;
  }
};

/// Flops of the branch most inputs take (the input table spreads over all branches; see docs).
template <class Map>
struct MapCase : TableCase<typename Map::scalar_type, 1> {
  using Scalar = typename Map::scalar_type;
  Map state;
  void init(KernelFn kernel, const char* symbol, const char* kernel_name, const char* variant,
            long flops) noexcept {
    // |z| up to 0.1: covers the zero band, the transition and the identity of the default deadzones
    // (s1 = 0.02, s2 = 0.05 or s1 + 1/sqrt(3a) ≈ 0.038), and the near-linear range of g.
    this->fill(kernel, symbol, kernel_name, variant, flops, 1);
  }
  bool ok() const noexcept { return true; }
  static constexpr int warmup_steps = 2;
};

/// A filter with state stepped once per tick on three values of the table: GainCompression's
/// update(u) on the three (its first gain kept), NoiseFloor's update(e, r) on the first two (its
/// width kept).
template <class Scalar>
inline Scalar filter_step(rcac::GainCompression<Scalar, 3>& f, const Scalar* u) noexcept {
  return f.update(Eigen::Matrix<Scalar, 3, 1>(u[0], u[1], u[2]))[0];
}
template <class Scalar, int B>
inline Scalar filter_step(rcac::NoiseFloor<Scalar, B>& f, const Scalar* u) noexcept {
  return f.update(u[0], u[1]);
}
/// The measured set-up: GainCompression's defaults; NoiseFloor in blocks of 16 (so that the
/// timed calls include block completions, the median's sort: the max of the row), no hold.
template <class Scalar>
inline void filter_setup(rcac::GainCompression<Scalar, 3>& f) noexcept { f.reset(); }
template <class Scalar, int B>
inline void filter_setup(rcac::NoiseFloor<Scalar, B>& f) noexcept {
  rcac::NoiseFloorParams<Scalar> p;
  p.block_samples = 16;
  p.hold_samples = 0;
  static_cast<void>(f.configure(p));
}

template <class Filter>
inline void filter_body(void* s, const void* in, void* out) noexcept {
  using Scalar = typename Filter::scalar_type;
  *static_cast<Scalar*>(out) = filter_step(*static_cast<Filter*>(s), static_cast<const Scalar*>(in));
}

using GainCompression3f = rcac::GainCompression<float, 3>;
using NoiseFloorf = rcac::NoiseFloor<float>;

template <class Filter>
struct FilterCase : TableCase<typename Filter::scalar_type, 3> {
  using Scalar = typename Filter::scalar_type;
  Filter state;
  void init(KernelFn kernel, const char* symbol, const char* kernel_name, const char* variant,
            long flops) noexcept {
    // A moment of |u| up to 0.1 with white noise on it: the compression's gain moves (k < 1),
    // the branch a rate loop that oscillates takes.
    this->fill(kernel, symbol, kernel_name, variant, flops, 3);
    filter_setup(state);
  }
  bool ok() const noexcept { return this->out <= Scalar(1) && this->out > Scalar(0); }
  // NoiseFloor: 15 blocks of 16 filled, so that every timed block completion sorts all 15.
  static constexpr int warmup_steps = 256;
};

}  // namespace rcac_bench

// ---- the wrappers (defined once per target in kernels_*.cpp with RCAC_BENCH_DEFINE_KERNELS) ------

#define RCAC_BENCH_RCAC_KERNEL(name, Scalar, N)                                      \
  extern "C" RCAC_BENCH_NOINLINE void name(void* s, const void* in, void* out) { \
    rcac_bench::rcac_step_body<Scalar, N>(s, in, out);                               \
  }
#define RCAC_BENCH_RCAC_OTHER_KERNEL(name, Scalar, N, K)                             \
  extern "C" RCAC_BENCH_NOINLINE void name(void* s, const void* in, void* out) { \
    rcac_bench::rcac_step_body<Scalar, N, rcac::Kernel::K>(s, in, out);              \
  }
#define RCAC_BENCH_MIMO_KERNEL(name, Scalar, LZ, LU, LT, variant)                    \
  extern "C" RCAC_BENCH_NOINLINE void name(void* s, const void* in, void* out) { \
    rcac_bench::mimo_step_body<Scalar, LZ, LU, LT>(s, in, out);                      \
  }
/// X(name, Scalar, l_z, l_u, lθ, variant): the MIMO updater (the core's block kernel) at the sizes of
/// docs/benchmarks.md, l_z ≠ l_u both ways included.
#define RCAC_BENCH_MIMO_FLOAT_LIST(X)                                                      \
  X(kernel_mimo_f224, float, 2, 2, 4, "lz2-lu2") X(kernel_mimo_f336, float, 3, 3, 6, "lz3-lu3") \
  X(kernel_mimo_f339, float, 3, 3, 9, "lz3-lu3") X(kernel_mimo_f213, float, 2, 1, 3, "lz2-lu1")   \
  X(kernel_mimo_f124, float, 1, 2, 4, "lz1-lu2")
#define RCAC_BENCH_MIMO_DOUBLE_LIST(X)                                                       \
  X(kernel_mimo_d224, double, 2, 2, 4, "lz2-lu2") X(kernel_mimo_d336, double, 3, 3, 6, "lz3-lu3") \
  X(kernel_mimo_d339, double, 3, 3, 9, "lz3-lu3")
#define RCAC_BENCH_PID_KERNEL(name, Scalar, Kind)                                    \
  extern "C" RCAC_BENCH_NOINLINE void name(void* s, const void* in, void* out) { \
    rcac_bench::pid_body<Scalar, rcac::RegressorKind::Kind>(s, in, out);             \
  }
#define RCAC_BENCH_FILTER_KERNEL(name, Filter, ...)                                     \
  extern "C" RCAC_BENCH_NOINLINE void name(void* s, const void* in, void* out) { \
    rcac_bench::filter_body<Filter>(s, in, out);                                     \
  }
#define RCAC_BENCH_MAP_KERNEL(name, Map, ...)                                           \
  extern "C" RCAC_BENCH_NOINLINE void name(void* s, const void* in, void* out) { \
    rcac_bench::map_body<Map>(s, in, out);                                           \
  }

/// X-macro lists: RCAC_BENCH_RCAC_LIST(X) calls X(name, Scalar, N) for every updater kernel.
#define RCAC_BENCH_RCAC_FLOAT_LIST(X)                                                 \
  X(kernel_rcac_f1, float, 1)                                                        \
  X(kernel_rcac_f2, float, 2) X(kernel_rcac_f3, float, 3) X(kernel_rcac_f4, float, 4) \
  X(kernel_rcac_f6, float, 6) X(kernel_rcac_f12, float, 12)
/// X(name, Scalar, N, kernel): the non-default kernel where there are two (x86-64, float, lθ 2-4).
#if defined(RCAC_HAVE_SSE)
#define RCAC_BENCH_RCAC_OTHER_KERNEL_LIST(X)                                          \
  X(kernel_rcac_f2_scalar, float, 2, scalar) X(kernel_rcac_f3_scalar, float, 3, scalar) \
  X(kernel_rcac_f4_scalar, float, 4, scalar)
#else
#define RCAC_BENCH_RCAC_OTHER_KERNEL_LIST(X)
#endif
#define RCAC_BENCH_RCAC_DOUBLE_LIST(X)                                                   \
  X(kernel_rcac_d1, double, 1)                                                          \
  X(kernel_rcac_d2, double, 2) X(kernel_rcac_d3, double, 3) X(kernel_rcac_d4, double, 4) \
  X(kernel_rcac_d6, double, 6) X(kernel_rcac_d12, double, 12)
#define RCAC_BENCH_PID_LIST(X)                                                                  \
  X(kernel_pid_f_P, float, P) X(kernel_pid_f_PI, float, PI) X(kernel_pid_f_PD, float, PD)       \
  X(kernel_pid_f_PID, float, PID) X(kernel_pid_d_P, double, P) X(kernel_pid_d_PI, double, PI) \
  X(kernel_pid_d_PD, double, PD) X(kernel_pid_d_PID, double, PID)
/// X(name, Map type, kernel, variant, flops of the common branch)
#define RCAC_BENCH_MAP_LIST(X)                                                                    \
  X(kernel_dz_f_hard, rcac::HardDeadzone<float>, "deadzone", "hard", 0)                           \
  X(kernel_dz_f_cubic, rcac::CubicDeadzone<float>, "deadzone", "cubic", 4)                        \
  X(kernel_dz_f_smooth, rcac::SmoothDeadzone<float>, "deadzone", "smooth", 4)                     \
  X(kernel_dz_f_runtime, rcac::Deadzone<float>, "deadzone", "runtime-none", 0)                    \
  X(kernel_nm_f_rational, rcac::RationalNormalization<float>, "normalization", "rational", 4)     \
  X(kernel_nm_f_atan, rcac::AtanNormalization<float>, "normalization", "arctangent+libm", 2)      \
  X(kernel_nm_f_algebraic, rcac::AlgebraicNormalization<float>, "normalization", "algebraic", 6)  \
  X(kernel_nm_f_tanh, rcac::TanhNormalization<float>, "normalization", "tanh+libm", 2)            \
  X(kernel_nm_f_erf, rcac::ErfNormalization<float>, "normalization", "erf", 19)                   \
  X(kernel_dz_d_hard, rcac::HardDeadzone<double>, "deadzone", "hard", 0)                          \
  X(kernel_dz_d_cubic, rcac::CubicDeadzone<double>, "deadzone", "cubic", 4)                       \
  X(kernel_dz_d_smooth, rcac::SmoothDeadzone<double>, "deadzone", "smooth", 4)                    \
  X(kernel_nm_d_rational, rcac::RationalNormalization<double>, "normalization", "rational", 4)    \
  X(kernel_nm_d_algebraic, rcac::AlgebraicNormalization<double>, "normalization", "algebraic", 6) \
  X(kernel_nm_d_erf, rcac::ErfNormalization<double>, "normalization", "erf+libm", 2)

/// X(name, Filter, kernel, variant, flops): the three-axis per-tick filters (FilterCase).
#define RCAC_BENCH_FILTER_LIST(X) \
  X(kernel_gc_f3, rcac_bench::GainCompression3f, "gain_compression", "px4", 42) \
  X(kernel_nf_f, rcac_bench::NoiseFloorf, "noise_floor", "15x16", 1)

#define RCAC_BENCH_DECLARE(name, ...) extern "C" void name(void* s, const void* in, void* out);

extern "C" void kernel_empty(void* s, const void* in, void* out);
RCAC_BENCH_RCAC_FLOAT_LIST(RCAC_BENCH_DECLARE)
RCAC_BENCH_RCAC_OTHER_KERNEL_LIST(RCAC_BENCH_DECLARE)
RCAC_BENCH_RCAC_DOUBLE_LIST(RCAC_BENCH_DECLARE)
RCAC_BENCH_MIMO_FLOAT_LIST(RCAC_BENCH_DECLARE)
RCAC_BENCH_MIMO_DOUBLE_LIST(RCAC_BENCH_DECLARE)
RCAC_BENCH_PID_LIST(RCAC_BENCH_DECLARE)
RCAC_BENCH_MAP_LIST(RCAC_BENCH_DECLARE)
RCAC_BENCH_FILTER_LIST(RCAC_BENCH_DECLARE)
