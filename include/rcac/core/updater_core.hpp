// The RCAC recursive-least-squares updater core (docs/algorithm.md §1–§3, §8): one class template for
// every size, RcacCore<Scalar, LZ, LU, LTheta, NF, K>.
//
// One instance adapts the gains θ ∈ R^{lθ} of l_u controls u_k = Φ_k θ_k from l_z performance variables.
// Each step minimises, exactly, the retrospective cost
//
//     J_k(θ) = Σ_j λ^{k−j} [ ẑ_jᵀ R_z ẑ_j + (Φ_j θ)ᵀ R_u (Φ_j θ) ] + λ^m (θ − θ₀)ᵀ P₀⁻¹ (θ − θ₀),
//     ẑ_j(θ) = z_j + Σ_i N_i (Φ_{j−i} θ − u_{j−i}),
//
// (sum over the steps that updated, m of them). Fixed sizes, no heap, no exceptions, no general inverse.
//
// The core owns what does not depend on the arithmetic: validation of the hyperparameters (one range
// and one message per parameter, for every size), the mode state machine (warm-up, freeze, the form
// of the update), adjust(), and the acceptance test every update must pass before it is written
// (definiteness.hpp). The kernel (a template parameter: the type says which) owns θ, P, the
// target-filter state and the step's arithmetic:
//   Kernel::scalar  closed-form two-row recursion, l_z = l_u = 1 (kernel_two_row.hpp);
//   Kernel::sse     the same on four SSE lanes (kernel_two_row_sse.hpp);
//   Kernel::block   the general l_z × l_u recursion (kernel_block.hpp).
// Rcac (updater.hpp) and MimoRcac (mimo_updater.hpp) are the names flight code uses.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "rcac/core/definiteness.hpp"
#include "rcac/core/error.hpp"
#include "rcac/core/kernel_block.hpp"
#include "rcac/core/kernel_two_row.hpp"
#include "rcac/core/kernel_two_row_sse.hpp"
#include "rcac/core/macros.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/core/updater_types.hpp"

namespace rcac {
namespace detail {

template <class Scalar, int LZ, int LU, int LTheta, int NF, Kernel K>
struct kernel_policy {
  static_assert(K == Kernel::block || (LZ == 1 && LU == 1),
                "Kernel::scalar and Kernel::sse take one control (LZ = LU = 1); use Kernel::block");
  static_assert(K != Kernel::sse || (std::is_same<Scalar, float>::value && LTheta >= 2 && LTheta <= 4),
                "Kernel::sse takes float with 2 <= LTheta <= 4");
  static_assert(K != Kernel::sse || sse_kernel_available(),
                "Kernel::sse needs an x86-64 (SSE2) build without RCAC_NO_SIMD");
  using type = std::conditional_t<K == Kernel::block, BlockKernel<Scalar, LZ, LU, LTheta, NF>,
                                  TwoRowKernel<Scalar, LTheta, NF>>;
};
#if defined(RCAC_HAVE_SSE)
template <int LTheta, int NF>
struct kernel_policy<float, 1, 1, LTheta, NF, Kernel::sse> {
  static_assert(LTheta >= 2 && LTheta <= 4, "Kernel::sse takes float with 2 <= LTheta <= 4");
  using type = TwoRowSseKernel<LTheta, NF>;
};
#endif

}  // namespace detail

/// The RCAC updater for l_u controls from l_z performance variables. Scalar: float or double. LZ = l_z,
/// LU = l_u, LTheta = lθ (number of gains), NF = n_f (taps of the target filter), K the kernel
/// (default_kernel_for(); Kernel::block takes every size, Kernel::scalar and Kernel::sse one control).
/// Sizes are compile-time; the object holds all its state.
template <class Scalar, int LZ, int LU, int LTheta, int NF = 2,
          Kernel K = default_kernel_for<Scalar, LZ, LU, LTheta>()>
class RcacCore
    : public detail::kernel_policy<Scalar, LZ, LU, LTheta, NF,
                                   K>::type::template Step<RcacCore<Scalar, LZ, LU, LTheta, NF, K>> {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");
  static_assert(LZ >= 1 && LU >= 1 && LTheta >= 1, "sizes must be positive (at least one gain)");
  static_assert(NF >= 1, "the target filter G_f must be strictly proper with at least one tap");
  using Policy = typename detail::kernel_policy<Scalar, LZ, LU, LTheta, NF, K>::type;
  using Mode = detail::UpdaterMode;
  // The kernel's step (an empty base: step() is this class's member function, see the kernels).
  using Stepper = typename Policy::template Step<RcacCore>;
  friend Stepper;
  friend Policy;

 public:
  /// The hyperparameters configure() takes: RcacConfig (scalar weights) for the two-row kernels,
  /// MimoRcacConfig (matrix weights) for Kernel::block.
  using Config = typename Policy::Config;
  /// θ's type, lθ × 1.
  using Vector = typename Config::Vector;
  /// P's type, lθ × lθ.
  using Matrix = typename Config::Matrix;
  /// The target filter's taps.
  using Filter = typename Config::Filter;
  /// φ_k, l_u × lθ (step() takes any fixed-size expression of that shape).
  using Regressor = typename Policy::Regressor;
  /// What step() returns: StepResult<Scalar> for one control, MimoStepResult<Scalar, LU> for l_u.
  using Result = typename Policy::Result;
  /// ẑ_k's type: Scalar for the two-row kernels, an l_z-vector for Kernel::block.
  using Residual = typename Policy::Residual;
  /// z_k as a vector, l_z × 1.
  using ZVector = Eigen::Matrix<Scalar, LZ, 1>;
  /// u_k as a vector, l_u × 1.
  using UVector = Eigen::Matrix<Scalar, LU, 1>;
  /// How step() takes z_k: Scalar for one control, const ZVector& for l_z performance variables.
  using ZArg = typename Policy::ZArg;
  /// How step() takes u_{k−1}: Scalar for one control, const UVector& for l_u controls.
  using UArg = typename Policy::UArg;
  /// float or double.
  using scalar_type = Scalar;
  /// l_z, the number of performance variables.
  static constexpr int n_z = LZ;
  /// l_u, the number of controls.
  static constexpr int n_u = LU;
  /// lθ, the number of gains.
  static constexpr int n_theta = LTheta;
  /// n_f, the number of taps of the target filter.
  static constexpr int n_filter = NF;
  /// r, the size of S with R_u ≠ 0.
  static constexpr int n_rows = LZ + LU;
  /// The kernel this instance uses.
  static constexpr Kernel kernel = K;

  /// Not configured: step() returns u = 0, StepStatus::not_configured until configure() succeeds.
  RcacCore() = default;

  /// Validates and applies a configuration; on error the updater keeps its previous configuration.
  /// Accepted: everything finite; λ ∈ [0.5, 1]; some N_i ≠ 0; warmup ≥ 0; R_z > 0 (a matrix:
  /// symmetric positive definite), R_u ≥ 0 (a matrix: symmetric positive semi-definite, to rounding);
  /// P₀ symmetric and positive definite by the step's own acceptance test; and every magnitude within
  /// [1/config_max(), config_max()] (the entries of P₀ and θ₀ at most config_max(), every nonzero
  /// entry of R_z, R_u and the taps at least its inverse). See docs/algorithm.md §4.
  ConfigError configure(const Config& config) noexcept;
  /// 2^e, e = half the exponent range of Scalar (float 2^64 ≈ 1.8e19, double 2^512 ≈ 1.3e154): the
  /// largest parameter magnitude configure() accepts, so that the product of two parameters is finite.
  static Scalar config_max() noexcept { return config_bound<Scalar>(); }

  // step(z, phi, u_prev), one RCAC step (docs/algorithm.md §3), is the kernel's (Stepper): z = z_k
  // (Scalar for one control, an l_z-vector otherwise), phi = φ_k, u_prev = u_{k−1} as applied. A
  // non-finite input leaves θ, P and the residual bit for bit as they were.
  using Stepper::step;

  /// θ = θ₀, P = P₀, target-filter state cleared. Call at every take-off.
  void reset() noexcept;
  /// Keep u = φθ but stop adapting (the filter state keeps advancing, so unfreezing resumes cleanly).
  void freeze(bool frozen = true) noexcept {
    frozen_ = frozen;
    set_mode();
  }
  /// True while adaptation is frozen (freeze()).
  bool frozen() const noexcept { return frozen_; }

  /// Applies f(θ, P) to copies of θ and P, and keeps the result only if θ and P are finite and P,
  /// symmetrised, is positive definite by the step's acceptance test (the drift protections of
  /// protection.hpp go through this).
  template <class F>
  bool adjust(F&& f) noexcept;

  /// θ_k (by value: the sse kernel stores it padded to four lanes).
  Vector theta() const noexcept { return kernel_.theta(); }
  /// P_k, exactly symmetric: the full matrix, mirrored from the upper triangle of the stored P.
  Matrix covariance() const noexcept { return kernel_.covariance(); }
  /// ẑ_k(θ_{k−1}): the retrospective performance of the last updating step, before its update.
  Residual residual() const noexcept { return kernel_.residual(); }
  /// The configuration of the last successful configure() (P₀ symmetrised), the defaults before.
  const Config& config() const noexcept { return config_; }
  /// True once configure() has succeeded.
  bool configured() const noexcept { return configured_; }
  /// True when R_u ≠ 0: S has the l_u control rows besides the l_z rows of ẑ (for one control: the
  /// two-row form; else the one-row form).
  bool control_rows() const noexcept {
    if constexpr (std::is_floating_point<decltype(Config{}.ru)>::value) {
      return config_.ru > Scalar(0);
    } else {
      return kernel_.control_rows();
    }
  }
  /// Finite samples since the last (re)start of the filter state (saturates at the warm-up).
  int samples() const noexcept { return samples_; }

 private:
  // What the mode says this step does; update(all_rows, forgetting) performs an update of that form,
  // non_finite() tests the step's inputs (a kernel that tests them before passes `false`).
  // non_finite_input tells the kernel's step to restart the histories.
  //
  // The flown mode tests its inputs only when the update has refused the step: a non-finite z, φ_k or
  // u_{k−1} always makes θ_k non-finite (through ẑ, e_b or the gain; 0·inf is NaN too), which the
  // update's own final test rejects before anything is written (tests/test_updater_behaviour.cpp
  // checks it over random states and every input entry). So no accepted step waits for the input
  // test (on an in-order core its compare and branch stall the update; docs/benchmarks.md). Every
  // other mode tests first: a warm-up step must not count a failed sample nor a frozen one hide it,
  // and the update forms that are not flown keep the plain order.
  template <class Update, class NonFinite>
  RCAC_ALWAYS_INLINE StepStatus dispatch(Mode mode, Update&& update, NonFinite&& non_finite) noexcept {
    using yes = std::true_type;
    using no = std::false_type;
    if (RCAC_LIKELY(mode == Mode::all_rows)) {  // the flown configuration first
      if (RCAC_LIKELY(update(yes{}, no{}))) return StepStatus::updated;
      return non_finite() ? StepStatus::non_finite_input : StepStatus::numerical_guard;
    }
    if (non_finite()) return StepStatus::non_finite_input;
    bool ok;
    if (mode == Mode::warming_up) {
      ++samples_;
      set_mode();
      return StepStatus::warming_up;
    } else if (mode == Mode::frozen) {
      return StepStatus::frozen;
    } else if (mode == Mode::all_rows_forgetting) {
      ok = update(yes{}, yes{});
    } else if (mode == Mode::z_rows) {
      ok = update(no{}, no{});
    } else {
      ok = update(no{}, yes{});
    }
    return ok ? StepStatus::updated : StepStatus::numerical_guard;
  }

  // Out of line (defined below, not declared inline): the step's rare paths call them, and GCC's
  // inliner must not pull them into the per-step code.
  void set_mode() noexcept;
  void clear_history() noexcept;

  Config config_{};
  Policy kernel_{};
  int samples_ = 0;
  bool frozen_ = false;
  bool configured_ = false;
  Mode mode_ = Mode::not_configured;
};

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {

// A weight's magnitude test: every nonzero entry within [lo, hi].
template <class T, class Scalar>
bool entries_in_range(const T& x, Scalar lo, Scalar hi) noexcept {
  if constexpr (std::is_floating_point<T>::value) {
    const Scalar a = std::abs(x);
    return !(a > hi || (a > Scalar(0) && a < lo));
  } else {
    for (int j = 0; j < x.cols(); ++j)
      for (int i = 0; i < x.rows(); ++i)
        if (!entries_in_range(x(i, j), lo, hi)) return false;
    return true;
  }
}

}  // namespace detail

// The ranges of docs/algorithm.md §4 ("Accepted configurations"): every magnitude within [2^−e, 2^e],
// e = half the exponent range (float: 2^±64 ≈ 5.4e−20 … 1.8e19; double: 2^±512), so that any product
// or quotient of two parameters (λ/R_z, λ/R_u, N_i·θ₀, P₀ entries squared, the factors of R_z and R_u
// and the weighted taps W_z N_i) is a finite normal number, and λ ≥ 1/2. One check and one message per
// parameter for every size; a scalar weight (one control) is tested for its sign, a matrix weight for
// definiteness.
template <class Scalar, int LZ, int LU, int LT, int NF, Kernel K>
ConfigError RcacCore<Scalar, LZ, LU, LT, NF, K>::configure(const Config& c) noexcept {
  constexpr bool scalar_weights = std::is_floating_point<decltype(c.rz)>::value;
  const Scalar hi = config_max(), lo = Scalar(1) / hi;
  const auto too_large = [hi](const auto& m) { return !(m.cwiseAbs().maxCoeff() <= hi); };
  if (!all_finite(c.p0)) return config_error(ErrorCode::non_finite, "p0", "P0 has a non-finite entry");
  if (!all_finite(c.theta0))
    return config_error(ErrorCode::non_finite, "theta0", "theta0 has a non-finite entry");
  if (!all_finite(c.rz)) return config_error(ErrorCode::non_finite, "rz", "R_z must be finite");
  if (!all_finite(c.ru)) return config_error(ErrorCode::non_finite, "ru", "R_u must be finite");
  if (!all_finite(c.lambda)) return config_error(ErrorCode::non_finite, "lambda", "lambda must be finite");
  if (!all_finite(c.filter))
    return config_error(ErrorCode::non_finite, "filter", "the target filter has a non-finite N_i");
  if constexpr (scalar_weights) {
    if (!(c.rz > Scalar(0))) return config_error(ErrorCode::not_positive, "rz", "R_z must be > 0");
  }
  if (!detail::entries_in_range(c.rz, lo, hi))
    return config_error(ErrorCode::out_of_range, "rz",
                        "each nonzero entry of R_z must be in range (float: 5.4e-20 to 1.8e19, double: "
                        "7.5e-155 to 1.3e154)");
  if constexpr (scalar_weights) {
    if (c.ru < Scalar(0)) return config_error(ErrorCode::negative, "ru", "R_u must be >= 0");
  }
  if (!detail::entries_in_range(c.ru, lo, hi))
    return config_error(ErrorCode::out_of_range, "ru",
                        "each nonzero entry of R_u must be in range (float: 5.4e-20 to 1.8e19, double: "
                        "7.5e-155 to 1.3e154)");
  if (!(c.lambda >= Scalar(0.5)) || c.lambda > Scalar(1))
    return config_error(ErrorCode::out_of_range, "lambda", "lambda must lie in [0.5, 1]");
  if (!(c.filter.cwiseAbs().maxCoeff() > Scalar(0)))
    return config_error(ErrorCode::all_zero, "filter", "all N_i of the target filter are zero");
  if (!detail::entries_in_range(c.filter, lo, hi))
    return config_error(ErrorCode::out_of_range, "filter",
                        "each nonzero entry of N_i must be in range (float: 5.4e-20 to 1.8e19, double: "
                        "7.5e-155 to 1.3e154)");
  if (too_large(c.theta0))
    return config_error(ErrorCode::out_of_range, "theta0",
                        "theta0 entries must not exceed 1.8e19 (float) / 1.3e154 (double) in magnitude");
  if (too_large(c.p0))
    return config_error(ErrorCode::out_of_range, "p0",
                        "P0 entries must not exceed 1.8e19 (float) / 1.3e154 (double) in magnitude");
  if (c.warmup < 0) return config_error(ErrorCode::negative, "warmup", "warmup must be >= 0");
  if constexpr (!scalar_weights) {
    using ZMatrix = Eigen::Matrix<Scalar, LZ, LZ>;
    using UMatrix = Eigen::Matrix<Scalar, LU, LU>;
    ZMatrix wz;
    if (!detail::symmetric<Scalar, LZ>(c.rz))
      return config_error(ErrorCode::not_positive_definite, "rz",
                          "R_z must be symmetric (to rounding)");
    if (detail::gram_factor<Scalar, LZ>(c.rz, false, wz) < 0)
      return config_error(ErrorCode::not_positive_definite, "rz", "R_z must be positive definite");
    UMatrix wu;
    if (!detail::symmetric<Scalar, LU>(c.ru))
      return config_error(ErrorCode::not_positive_definite, "ru",
                          "R_u must be symmetric (to rounding)");
    if (detail::gram_factor<Scalar, LU>(c.ru, true, wu) < 0)
      return config_error(ErrorCode::not_positive_definite, "ru",
                          "R_u must be positive semi-definite");
  }
  // P0 must be symmetric (to rounding) and positive definite by the test a step applies to P.
  if (!detail::symmetric<Scalar, LT>(c.p0))
    return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be symmetric");
  const Matrix p0 = Scalar(0.5) * c.p0 + Scalar(0.5) * c.p0.transpose();
  if (!detail::positive_definite<Scalar, LT>(p0))
    return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be positive definite");

  config_ = c;
  config_.p0 = p0;
  kernel_.configure(config_);
  configured_ = true;
  reset();
  return config_ok();
}

template <class Scalar, int LZ, int LU, int LT, int NF, Kernel K>
void RcacCore<Scalar, LZ, LU, LT, NF, K>::reset() noexcept {
  kernel_.load(config_.theta0, config_.p0);
  kernel_.clear_residual();
  clear_history();
}

template <class Scalar, int LZ, int LU, int LT, int NF, Kernel K>
template <class F>
bool RcacCore<Scalar, LZ, LU, LT, NF, K>::adjust(F&& f) noexcept {
  Vector theta = kernel_.theta();
  Matrix P = kernel_.covariance();
  f(theta, P);
  if (!all_finite(theta) || !all_finite(P)) return false;
  P = (Scalar(0.5) * P + Scalar(0.5) * P.transpose()).eval();  // no overflow for any finite P
  if (!detail::positive_definite<Scalar, LT>(P)) return false;
  kernel_.load(theta, P);
  return true;
}

template <class Scalar, int LZ, int LU, int LT, int NF, Kernel K>
void RcacCore<Scalar, LZ, LU, LT, NF, K>::set_mode() noexcept {
  if (!configured_)
    mode_ = Mode::not_configured;
  else if (samples_ < config_.warmup)
    mode_ = Mode::warming_up;
  else if (frozen_)
    mode_ = Mode::frozen;
  else if (control_rows())
    mode_ = config_.lambda < Scalar(1) ? Mode::all_rows_forgetting : Mode::all_rows;
  else
    mode_ = config_.lambda < Scalar(1) ? Mode::z_rows_forgetting : Mode::z_rows;
}

template <class Scalar, int LZ, int LU, int LT, int NF, Kernel K>
void RcacCore<Scalar, LZ, LU, LT, NF, K>::clear_history() noexcept {
  kernel_.clear_filter();
  samples_ = 0;
  set_mode();
}

}  // namespace rcac
