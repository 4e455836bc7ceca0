// The RCAC recursive-least-squares updater (docs/algorithm.md; §1–§2).
//
// One instance adapts the gains θ of one scalar control channel u_k = φ_k θ_k. Each step minimises,
// exactly, the retrospective cost
//
//     J_k(θ) = Σ_j λ^{k−j} [ R_z ẑ_j(θ)² + R_u (φ_j θ)² ] + λ^m (θ − θ₀)ᵀ P₀⁻¹ (θ − θ₀),
//     ẑ_j(θ) = z_j + Σ_i N_i (φ_{j−i} θ − u_{j−i}),
//
// (sum over the steps that updated, m of them) by the recursion of docs/algorithm.md §2. Fixed sizes,
// no heap, no exceptions, no general inverse: the only inverse is a closed-form 2×2 (R_u > 0, the
// "two-row" form) or a scalar (R_u = 0, the "one-row" form).
//
// Two kernels compute the same recursion (docs/benchmarks.md): `Kernel::scalar`, element-by-element
// loops for every target (a Cortex-M has no vector unit), and `Kernel::sse`, four-lane SSE for float
// with 2 ≤ lθ ≤ 4 on x86-64 (the simulation host), where scalar SSE code spends more instructions on
// register copies than on arithmetic (default_kernel() says which is used where); both are tested
// against the batch least-squares minimiser and against each other.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/core/simd.hpp"

// Small fixed-trip loops on the per-step path are unrolled and the update inlined into the step:
// at lθ ≤ 12 loop control and call overhead are a large share of the work (docs/benchmarks.md).
#if defined(__GNUC__) && !defined(__clang__)
#define RCAC_PRAGMA(x) _Pragma(#x)
#define RCAC_UNROLL RCAC_PRAGMA(GCC unroll 16)
#elif defined(__clang__)
#define RCAC_UNROLL _Pragma("unroll")
#else
#define RCAC_UNROLL
#endif
#if defined(__GNUC__) || defined(__clang__)
#define RCAC_ALWAYS_INLINE inline __attribute__((always_inline))
#define RCAC_LIKELY(x) __builtin_expect(!!(x), 1)
#else
#define RCAC_LIKELY(x) (x)
#define RCAC_ALWAYS_INLINE inline
#endif

namespace rcac {

/// The arithmetic of an updater's step: element-by-element loops (`scalar`, every target), or four
/// SSE lanes (`sse`: float, 2 ≤ lθ ≤ 4, x86-64, P held as full 4 × 4 columns padded with zeros).
/// The results agree to rounding (the lanes sum in a different order), not bit for bit.
enum class Kernel : std::uint8_t { scalar, sse };
/// \var Kernel::scalar
/// Element-by-element loops: every target, float and double, any lθ.
/// \var Kernel::sse
/// Four SSE lanes: float with 2 ≤ lθ ≤ 4 on x86-64 (SSE2) builds without RCAC_NO_SIMD.

/// `sse` for float with 2 ≤ lθ ≤ 4 on x86-64 (unless RCAC_NO_SIMD is defined), else `scalar`. At
/// lθ = 3, 4 the sse kernel is the faster; at lθ = 2 it takes fewer instructions (164 vs 224) in the
/// same time, within measurement spread (docs/benchmarks.md, "The targets").
template <class Scalar, int NTheta>
constexpr Kernel default_kernel() noexcept {
#if defined(RCAC_HAVE_SSE)
  return std::is_same<Scalar, float>::value && NTheta >= 2 && NTheta <= 4 ? Kernel::sse : Kernel::scalar;
#else
  return Kernel::scalar;
#endif
}

/// What one step did. Every status still returns a control u = φ_k θ (θ is always finite, so u is
/// finite unless that product overflows; RcacAugmentation replaces a non-finite u by 0).
enum class StepStatus : std::uint8_t {
  updated,           ///< θ and P were updated; u = φ_k θ_k
  warming_up,        ///< not enough history yet (warm-up after a (re)start); θ kept
  frozen,            ///< adaptation frozen by the caller; u = φ_k θ
  non_finite_input,  ///< z, φ or u_prev non-finite: θ, P untouched, history restarted
  numerical_guard,   ///< the update would have produced a non-finite or non-positive P: rejected
  not_configured,    ///< configure() has not succeeded; u = 0
};

/// The enumerator's name, e.g. "updated".
constexpr const char* to_string(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::updated: return "updated";
    case StepStatus::warming_up: return "warming_up";
    case StepStatus::frozen: return "frozen";
    case StepStatus::non_finite_input: return "non_finite_input";
    case StepStatus::numerical_guard: return "numerical_guard";
    case StepStatus::not_configured: return "not_configured";
  }
  return "unknown";
}

/// The control and status one Rcac::step() returns.
template <class Scalar>
struct StepResult {
  Scalar u;           ///< control to apply: φ_k θ_k (0 when φ_k is not finite)
  StepStatus status;  ///< what the step did

  /// True when θ and P were updated (status == StepStatus::updated).
  constexpr bool updated() const noexcept { return status == StepStatus::updated; }
};

/// Hyperparameters of one updater (docs/algorithm.md §1, §9). Defaults are valid except `filter`, which has
/// no sensible default: its sign encodes the sign of the plant's response and must be chosen.
template <class Scalar, int NTheta, int NF>
struct RcacConfig {
  /// θ's type, lθ × 1.
  using Vector = Eigen::Matrix<Scalar, NTheta, 1>;
  /// P's type, lθ × lθ.
  using Matrix = Eigen::Matrix<Scalar, NTheta, NTheta>;
  /// The target filter's taps N_1 … N_nf.
  using Filter = Eigen::Matrix<Scalar, NF, 1>;

  Matrix p0 = Matrix::Identity();   ///< P₀ ≻ 0, the initial covariance (inverse regularisation)
  Vector theta0 = Vector::Zero();   ///< θ₀, the initial gains (and the regularisation centre)
  Scalar rz = Scalar(1);            ///< R_z > 0, weight of the retrospective performance ẑ
  Scalar ru = Scalar(0);            ///< R_u ≥ 0, weight of the control φθ (0: one-row form)
  Scalar lambda = Scalar(1);        ///< λ ∈ [0.5, 1], forgetting factor
  Filter filter = Filter::Zero();   ///< N_1 … N_nf of G_f(q) = Σ N_i q^{−i}; at least one ≠ 0
  int warmup = NF;                  ///< steps without update after (re)start; ≥ 0

  /// P₀ = p·I (p > 0 for configure() to accept it); returns *this for chaining.
  RcacConfig& set_p0(Scalar p) {
    p0 = p * Matrix::Identity();
    return *this;
  }
};

/// RCAC updater for one channel. Scalar: float or double. NTheta = lθ (number of gains).
/// NF = n_f (taps of the target filter). Sizes are compile-time; the object holds all its state.
/// K: the kernel (default_kernel(); Kernel::scalar is always available).
template <class Scalar, int NTheta, int NF = 2, Kernel K = default_kernel<Scalar, NTheta>()>
class Rcac {
  static_assert(NTheta >= 1, "RCAC needs at least one gain");
  static_assert(NF >= 1, "the target filter G_f must be strictly proper with at least one tap");
#if defined(RCAC_HAVE_SSE)
  static_assert(K == Kernel::scalar || (std::is_same<Scalar, float>::value && NTheta >= 2 && NTheta <= 4),
                "Kernel::sse takes float with 2 <= NTheta <= 4");
#else
  static_assert(K == Kernel::scalar, "Kernel::sse needs an x86-64 (SSE2) build without RCAC_NO_SIMD");
#endif

 public:
  /// The hyperparameters configure() takes.
  using Config = RcacConfig<Scalar, NTheta, NF>;
  /// θ's type, lθ × 1.
  using Vector = typename Config::Vector;
  /// P's type, lθ × lθ.
  using Matrix = typename Config::Matrix;
  /// The target filter's taps N_1 … N_nf.
  using Filter = typename Config::Filter;
  /// φ_k, 1 × lθ (step() takes any fixed-size vector expression of lθ entries).
  using Regressor = Eigen::Matrix<Scalar, 1, NTheta>;
  /// float or double.
  using scalar_type = Scalar;
  /// lθ, the number of gains.
  static constexpr int n_theta = NTheta;
  /// n_f, the number of taps of the target filter.
  static constexpr int n_filter = NF;
  /// The kernel this instance uses.
  static constexpr Kernel kernel = K;

  /// Not configured: step() returns u = 0, StepStatus::not_configured until configure() succeeds.
  Rcac() = default;
  /// Validates and applies a configuration; on error the updater keeps its previous configuration.
  /// Accepted: everything finite; P₀ symmetric positive definite; R_z > 0, R_u = 0 or > 0; λ ∈ [0.5, 1];
  /// some N_i ≠ 0; warmup ≥ 0; and every magnitude within [1/config_max(), config_max()] (P₀'s and
  /// θ₀'s entries at most config_max(), nonzero R_z, R_u, N_i at least its inverse). See
  /// docs/algorithm.md §4.
  ConfigError configure(const Config& config) noexcept;
  /// 2^e, e = half the exponent range of Scalar (float 2^64 ≈ 1.8e19, double 2^512 ≈ 1.3e154): the
  /// largest parameter magnitude configure() accepts, so that the product of two parameters is finite.
  static Scalar config_max() noexcept { return config_bound<Scalar>(); }

  /// One RCAC step (docs/algorithm.md §3): z = z_k (performance variable, possibly deadzoned),
  /// phi = φ_k, u_prev = u_{k−1}, the control that was actually applied at the previous step
  /// (after saturation). Returns u_k = φ_k θ_k and what the step did.
  template <class Derived>
  StepResult<Scalar> step(Scalar z, const Eigen::MatrixBase<Derived>& phi, Scalar u_prev) noexcept;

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
  /// symmetrised, is positive definite (the drift protections of protection.hpp go through this).
  template <class F>
  bool adjust(F&& f) noexcept;

  /// θ_k (by value: the sse kernel stores it padded to four lanes).
  Vector theta() const noexcept { return theta_.template head<NTheta>(); }
  /// P_k, exactly symmetric: the full matrix, mirrored from the upper triangle of the stored P (the
  /// scalar kernel's step writes only that triangle, one store per distinct entry).
  Matrix covariance() const noexcept {
    const Matrix upper = P_.template topLeftCorner<NTheta, NTheta>();
    Matrix P = upper;
    P.template triangularView<Eigen::StrictlyLower>() = upper.transpose();
    return P;
  }
  /// ẑ_k(θ_{k−1}): the retrospective performance of the last updating step, before its update.
  Scalar residual() const noexcept { return residual_; }
  /// The configuration of the last successful configure() (P₀ symmetrised), the defaults before.
  const Config& config() const noexcept { return config_; }
  /// True once configure() has succeeded.
  bool configured() const noexcept { return configured_; }
  /// True when R_u > 0: the step uses the two-row form (else the one-row form).
  bool two_row() const noexcept { return config_.ru > Scalar(0); }
  /// Finite samples since the last (re)start of the filter state (saturates at the warm-up).
  int samples() const noexcept { return samples_; }

 private:
  static constexpr bool packed = K == Kernel::sse;
  // Rows of the stored P and filter state: the sse kernel pads lθ to its four lanes with zeros.
  static constexpr int NS = packed ? 4 : NTheta;
  using Stored = Eigen::Matrix<Scalar, NS, NS>;
  // The sse kernel's aligned loads need 16-byte alignment; the scalar kernel's members keep their own
  // (alignas may not lower a type's alignment: an Eigen member Eigen over-aligns for its own
  // vectorisation, e.g. Matrix<double, 2, 1>, keeps that alignment).
  template <class T>
  static constexpr std::size_t align_for = packed && alignof(T) < 16 ? 16 : alignof(T);

  // The target filter runs in transposed direct form (docs/algorithm.md §2): instead of a history
  // of past φ and u to be shifted and filtered each step, partial sums of the filtered signals.
  //   phi_acc_.col(j) = Σ_{i=j+1..nf} N_i φ_{k+j+1−i}ᵀ  (column 0 is Φ_fᵀ of the next step)
  //   u_acc_(j)       = Σ_{i=j+2..nf} N_i u_{k+j+1−i}   (entry 0 completes u_f of the next step)
  using PhiAcc = Eigen::Matrix<Scalar, NS, NF>;
  using UAcc = Eigen::Matrix<Scalar, NF, 1>;  // the last entry stays 0

  // What the next finite step does, precomputed from configured_, samples_ < warmup, frozen_,
  // R_u > 0 and λ < 1 (set_mode() after any of them changes): one test on the per-step path.
  enum class Mode : std::uint8_t {
    not_configured,
    warming_up,
    frozen,
    one_row,
    one_row_forgetting,
    two_row,
    two_row_forgetting,
  };

  template <class Update, class NonFinite>
  RCAC_ALWAYS_INLINE StepStatus dispatch(Mode mode, Update&& update, NonFinite&& non_finite) noexcept;
  template <bool TwoRow, bool Forgetting>
  RCAC_ALWAYS_INLINE bool update(Scalar z, Scalar uf, const Regressor& b) noexcept;
#if defined(RCAC_HAVE_SSE)
  template <bool TwoRow, bool Forgetting>
  RCAC_ALWAYS_INLINE bool update_packed(float z, float uf, simd::f4 b) noexcept;
#endif
  RCAC_ALWAYS_INLINE void advance_u(Scalar u_prev) noexcept;
  RCAC_ALWAYS_INLINE StepResult<Scalar> restart(const Regressor& phi) noexcept;
  static Stored padded(const Matrix& m) noexcept {
    Stored s = Stored::Zero();
    s.template topLeftCorner<NTheta, NTheta>() = m;
    return s;
  }
  // Column j of the stored P and of the filter state (contiguous: Eigen is column-major).
  Scalar* P_col(int j) noexcept { return P_.data() + NS * j; }
  Scalar* acc_col(int j) noexcept { return phi_acc_.data() + NS * j; }
  void set_mode() noexcept;
  void clear_history() noexcept;
  template <class Theta, class Upper>
  static RCAC_ALWAYS_INLINE bool accept_update(Theta&& th, Upper&& upper) noexcept;
  template <class Upper>
  static RCAC_ALWAYS_INLINE bool positive_definite_upper(Upper&& upper) noexcept;
  static bool positive_definite(const Matrix& A) noexcept;

  Config config_{};
  alignas(align_for<Eigen::Matrix<Scalar, NS, 1>>) Eigen::Matrix<Scalar, NS, 1> theta_ = Eigen::Matrix<Scalar, NS, 1>::Zero();
  // scalar kernel: the upper triangle is authoritative (the step writes only that); sse kernel: the
  // whole matrix, its lower triangle mirrored from the upper after every update.
  alignas(align_for<Stored>) Stored P_ = padded(Matrix::Identity());
  alignas(align_for<PhiAcc>) PhiAcc phi_acc_ = PhiAcc::Zero();
  UAcc u_acc_ = UAcc::Zero();
  Scalar residual_ = Scalar(0);
  // (λ/R_z, 0, λ/R_u, 0): the diagonal of λR̄⁻¹ in S (λ/R_u only in the two-row form), laid out
  // to be added to the sse kernel's lane sums in one instruction.
  alignas(align_for<Scalar>) Scalar lambda_over_r_[4] = {Scalar(1), Scalar(0), Scalar(0), Scalar(0)};
  Scalar lambda_inv_ = Scalar(1);                // 1 / λ
  int samples_ = 0;
  bool frozen_ = false;
  bool configured_ = false;
  Mode mode_ = Mode::not_configured;
};

// ---------------------------------------------------------------------------------------------
// Implementation

// The ranges of docs/algorithm.md §4 ("Accepted configurations"): every magnitude within
// [2^−e, 2^e], e = half the exponent range (float: 2^±64 ≈ 5.4e−20 … 1.8e19; double: 2^±512), so
// that any product or quotient of two parameters (λ/R_z, λ/R_u, N_i·θ₀, P₀ entries squared) is a
// finite normal number, and λ ≥ 1/2.
template <class Scalar, int NTheta, int NF, Kernel K>
ConfigError Rcac<Scalar, NTheta, NF, K>::configure(const Config& c) noexcept {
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
  if (!(c.rz > Scalar(0))) return config_error(ErrorCode::not_positive, "rz", "R_z must be > 0");
  if (c.rz < lo || c.rz > hi)
    return config_error(ErrorCode::out_of_range, "rz", "R_z is out of range (float: 5.4e-20 to 1.8e19, double: 7.5e-155 to 1.3e154)");
  if (c.ru < Scalar(0)) return config_error(ErrorCode::negative, "ru", "R_u must be >= 0");
  if (c.ru > Scalar(0) && (c.ru < lo || c.ru > hi))
    return config_error(ErrorCode::out_of_range, "ru",
                        "R_u must be 0 or in range (float: 5.4e-20 to 1.8e19, double: 7.5e-155 to 1.3e154)");
  if (!(c.lambda >= Scalar(0.5)) || c.lambda > Scalar(1))
    return config_error(ErrorCode::out_of_range, "lambda", "lambda must lie in [0.5, 1]");
  if (!(c.filter.cwiseAbs().maxCoeff() > Scalar(0)))
    return config_error(ErrorCode::all_zero, "filter", "all N_i of the target filter are zero");
  for (int i = 0; i < NF; ++i) {
    const Scalar a = std::abs(c.filter(i));
    if (a > hi || (a > Scalar(0) && a < lo))
      return config_error(ErrorCode::out_of_range, "filter",
                          "each |N_i| must be 0 or in range (float: 5.4e-20 to 1.8e19, double: 7.5e-155 to 1.3e154)");
  }
  if (too_large(c.theta0))
    return config_error(ErrorCode::out_of_range, "theta0",
                        "theta0 entries must not exceed 1.8e19 (float) / 1.3e154 (double) in magnitude");
  if (too_large(c.p0))
    return config_error(ErrorCode::out_of_range, "p0",
                        "P0 entries must not exceed 1.8e19 (float) / 1.3e154 (double) in magnitude");
  if (c.warmup < 0) return config_error(ErrorCode::negative, "warmup", "warmup must be >= 0");
  // P0 must be symmetric (to rounding) and positive definite by the test a step applies to P.
  const Scalar asym = (c.p0 - c.p0.transpose()).cwiseAbs().maxCoeff();
  if (asym > Scalar(64) * Eigen::NumTraits<Scalar>::epsilon() * c.p0.cwiseAbs().maxCoeff())
    return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be symmetric");
  const Matrix p0 = Scalar(0.5) * c.p0 + Scalar(0.5) * c.p0.transpose();
  if (!positive_definite(p0))
    return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be positive definite");

  config_ = c;
  config_.p0 = p0;
  lambda_over_r_[0] = c.lambda / c.rz;
  lambda_over_r_[2] = c.ru > Scalar(0) ? c.lambda / c.ru : Scalar(0);
  lambda_inv_ = Scalar(1) / c.lambda;
  configured_ = true;
  reset();
  return config_ok();
}

template <class Scalar, int NTheta, int NF, Kernel K>
void Rcac<Scalar, NTheta, NF, K>::reset() noexcept {
  theta_.template head<NTheta>() = config_.theta0;
  P_ = padded(config_.p0);
  residual_ = Scalar(0);
  clear_history();
}

template <class Scalar, int NTheta, int NF, Kernel K>
void Rcac<Scalar, NTheta, NF, K>::set_mode() noexcept {
  if (!configured_)
    mode_ = Mode::not_configured;
  else if (samples_ < config_.warmup)
    mode_ = Mode::warming_up;
  else if (frozen_)
    mode_ = Mode::frozen;
  else if (config_.ru > Scalar(0))
    mode_ = config_.lambda < Scalar(1) ? Mode::two_row_forgetting : Mode::two_row;
  else
    mode_ = config_.lambda < Scalar(1) ? Mode::one_row_forgetting : Mode::one_row;
}

template <class Scalar, int NTheta, int NF, Kernel K>
void Rcac<Scalar, NTheta, NF, K>::clear_history() noexcept {
  phi_acc_.setZero();
  u_acc_.setZero();
  samples_ = 0;
  set_mode();
}

template <class Scalar, int NTheta, int NF, Kernel K>
template <class Derived>
StepResult<Scalar> Rcac<Scalar, NTheta, NF, K>::step(Scalar z, const Eigen::MatrixBase<Derived>& phi_in,
                                                 Scalar u_prev) noexcept {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, NTheta);
  const Regressor phi = phi_in.transpose().template cast<Scalar>().transpose();
  const Mode mode = mode_;
  if (mode == Mode::not_configured) return {Scalar(0), StepStatus::not_configured};

  // One test for every input: x·0 is 0 for finite x and NaN otherwise. dispatch() makes it only
  // where it is needed (in the flown mode, when the update has refused the step).
  const auto probe_zu = [&] { return z * Scalar(0) + u_prev * Scalar(0); };
#if defined(RCAC_HAVE_SSE)
  if constexpr (packed) {
    using namespace simd;
    const f4 b = load<NTheta>(phi.data());
    // Here the input test stays first (dispatch() is told the inputs are finite): deferred, it
    // saved 9 and 14 x86-64 instructions per flown update (lθ = 2, 3), but GCC 12 then copies φ
    // with the VEX register form of vmovq, which valgrind 3.19 cannot run, and the instruction
    // counts are callgrind's.
    if (any_nan(mul_add(b, zero(), splat(probe_zu())))) return restart(phi);
    const float uf = u_acc_(0) + config_.filter(0) * u_prev;
    const StepStatus status = dispatch(
        mode,
        [&](auto two_row, auto forgetting) {
          return this->template update_packed<decltype(two_row)::value, decltype(forgetting)::value>(z, uf,
                                                                                                     b);
        },
        [] { return false; });
    // The partial sums advanced with φ_k (as the scalar loops below, four lanes at a time).
    for_each<0, NF - 1>([&](auto j) {
      _mm_store_ps(acc_col(j.value),
                   mul_add(splat(config_.filter(j.value)), b, _mm_load_ps(acc_col(j.value + 1))));
    });
    _mm_store_ps(acc_col(NF - 1), mul(splat(config_.filter(NF - 1)), b));
    advance_u(u_prev);
    return {sum<NTheta>(mul(b, _mm_load_ps(theta_.data()))), status};
  } else
#endif
  {
    // The filtered regressor and control of this step, Φ_f = Σ N_i φ_{k−i} and u_f = Σ N_i u_{k−i},
    // then the partial sums advanced with φ_k and u_{k−1}.
    const Filter& N = config_.filter;
    const Scalar uf = u_acc_(0) + N(0) * u_prev;
    const StepStatus status = dispatch(
        mode,
        [&](auto two_row, auto forgetting) {
          return this->template update<decltype(two_row)::value, decltype(forgetting)::value>(z, uf, phi);
        },
        [&] {
          Scalar probe = probe_zu();
          RCAC_UNROLL
          for (int i = 0; i < NTheta; ++i) probe += phi(i) * Scalar(0);
          return std::isnan(probe);
        });
    if (status == StepStatus::non_finite_input) return restart(phi);
    RCAC_UNROLL
    for (int j = 0; j + 1 < NF; ++j) {
      RCAC_UNROLL
      for (int i = 0; i < NTheta; ++i) phi_acc_(i, j) = phi_acc_(i, j + 1) + N(j) * phi(i);
    }
    RCAC_UNROLL
    for (int i = 0; i < NTheta; ++i) phi_acc_(i, NF - 1) = N(NF - 1) * phi(i);
    advance_u(u_prev);

    Scalar u = phi(0) * theta_(0);
    RCAC_UNROLL
    for (int i = 1; i < NTheta; ++i) u += phi(i) * theta_(i);
    return {u, status};
  }
}

// A non-finite input: nothing non-finite may reach θ or P, and no later update may pair samples
// across the gap, so the histories restart (the next update waits for a fresh warm-up); θ and P are
// untouched.
template <class Scalar, int NTheta, int NF, Kernel K>
StepResult<Scalar> Rcac<Scalar, NTheta, NF, K>::restart(const Regressor& phi) noexcept {
  clear_history();
  const Scalar u = phi.dot(theta().transpose());
  return {all_finite(u) ? u : Scalar(0), StepStatus::non_finite_input};
}

// u_acc_(NF − 1) is always 0: the last partial sums are the newest terms alone.
template <class Scalar, int NTheta, int NF, Kernel K>
void Rcac<Scalar, NTheta, NF, K>::advance_u(Scalar u_prev) noexcept {
  const Filter& N = config_.filter;
  RCAC_UNROLL
  for (int j = 0; j + 1 < NF; ++j)
    u_acc_(j) = j + 2 < NF ? u_acc_(j + 1) + N(j + 1) * u_prev : N(j + 1) * u_prev;
}

// What the mode says this step does; update(two_row, forgetting) performs an update of that form,
// non_finite() tests the step's inputs (the sse kernel tests them before and passes `false`).
// non_finite_input tells step() to restart the histories.
//
// The flown mode tests its inputs only when the update has refused the step: a non-finite z, φ_k or
// u_{k−1} always makes θ_k non-finite (through ẑ, e_b or the gain; 0·inf is NaN too), which the
// update's own final test rejects before anything is written (tests/test_updater_behaviour.cpp
// checks it over random states and every input entry). So no accepted step waits for
// the input test (on an in-order core its compare and branch stall the update: −162 Cortex-M7 model
// cycles per autopilot tick). Every other mode tests first: a warm-up step must not count a failed
// sample nor a frozen one hide it, and the update forms that are not flown keep the plain order.
template <class Scalar, int NTheta, int NF, Kernel K>
template <class Update, class NonFinite>
StepStatus Rcac<Scalar, NTheta, NF, K>::dispatch(Mode mode, Update&& update,
                                                 NonFinite&& non_finite) noexcept {
  using yes = std::true_type;
  using no = std::false_type;
  if (RCAC_LIKELY(mode == Mode::two_row)) {  // the flown configuration first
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
  } else if (mode == Mode::two_row_forgetting) {
    ok = update(yes{}, yes{});
  } else if (mode == Mode::one_row) {
    ok = update(no{}, no{});
  } else {
    ok = update(no{}, yes{});
  }
  return ok ? StepStatus::updated : StepStatus::numerical_guard;
}

// The recursion, scalar kernel (docs/algorithm.md §2). With a = Φ_f and b = φ_k, P a and P b are the
// only O(n²) products; the 2×2 S = λR̄⁻¹ + Φ̃PΦ̃ᵀ is inverted in closed form, the gain K = PΦ̃ᵀS⁻¹ has
// two columns k1, k2, and
//     θ_k = θ_{k−1} − k1 ẑ_k(θ_{k−1}) − k2 (b θ_{k−1}),      P_k = (P − k1 (Pa)ᵀ − k2 (Pb)ᵀ) / λ,
// of which only the upper triangle is computed and stored (covariance() mirrors it), so P is exactly
// symmetric.
// Written as scalar loops over fixed trip counts rather than Eigen expressions: at these sizes
// (lθ ≤ 12) Eigen's partial packets cost more in shuffles than they save, and plain loops let the
// compiler keep everything in registers on a Cortex-M (update_packed below is the hand-packed form
// for x86-64; docs/benchmarks.md). P is symmetric, so only its upper triangle is read, once, into
// locals; sums start from their first term.
template <class Scalar, int NTheta, int NF, Kernel K>
template <bool TwoRow, bool Forgetting>
bool Rcac<Scalar, NTheta, NF, K>::update(Scalar z, Scalar uf, const Regressor& b) noexcept {
  constexpr int n = NTheta;
  Matrix P;  // indexed element by element: no vector expressions
  Vector a, t, Pa, Pb, k1, k2, th;
  RCAC_UNROLL
  for (int i = 0; i < n; ++i) {
    a(i) = phi_acc_(i, 0);  // Φ_f = Σ N_i φ_{k−i}
    t(i) = theta_(i);
    RCAC_UNROLL
    for (int j = i; j < n; ++j) P(i, j) = P(j, i) = P_(i, j);
  }
  Scalar zhat = z - uf, saa = lambda_over_r_[0];
  RCAC_UNROLL
  for (int i = 0; i < n; ++i) {
    Scalar pa = P(i, 0) * a(0);
    RCAC_UNROLL
    for (int j = 1; j < n; ++j) pa += P(i, j) * a(j);
    Pa(i) = pa;
    saa += a(i) * pa;
    zhat += a(i) * t(i);  // ẑ_k(θ_{k−1}) = z + Φ_f θ − u_f
  }
  if (TwoRow) {
    Scalar sab = b(0) * Pa(0), sbb = lambda_over_r_[2], eb = b(0) * t(0);
    RCAC_UNROLL
    for (int i = 0; i < n; ++i) {
      Scalar pb = P(i, 0) * b(0);
      RCAC_UNROLL
      for (int j = 1; j < n; ++j) pb += P(i, j) * b(j);
      Pb(i) = pb;
      if (i > 0) sab += b(i) * Pa(i);
      sbb += b(i) * pb;
      if (i > 0) eb += b(i) * t(i);
    }
    const Scalar det = saa * sbb - sab * sab;
    if (!(det > Scalar(0))) return false;  // also rejects NaN
    const Scalar inv_det = Scalar(1) / det;
    const Scalar c_aa = saa * inv_det, c_ab = sab * inv_det, c_bb = sbb * inv_det;
    RCAC_UNROLL
    for (int i = 0; i < n; ++i) {
      k1(i) = c_bb * Pa(i) - c_ab * Pb(i);
      k2(i) = c_aa * Pb(i) - c_ab * Pa(i);
      th(i) = t(i) - k1(i) * zhat - k2(i) * eb;
    }
  } else {
    if (!(saa > Scalar(0))) return false;
    const Scalar inv = Scalar(1) / saa;
    RCAC_UNROLL
    for (int i = 0; i < n; ++i) {
      k1(i) = Pa(i) * inv;
      k2(i) = Pb(i) = Scalar(0);
      th(i) = t(i) - k1(i) * zhat;
    }
  }
  // The new upper triangle into locals, then the acceptance test (accept_update(): θ and P's
  // diagonal finite, P positive definite), and only then the write: a refused step leaves θ and P
  // bit for bit as they were.
  Matrix Pn;  // upper triangle only
  RCAC_UNROLL
  for (int j = 0; j < n; ++j) {
    RCAC_UNROLL
    for (int i = 0; i <= j; ++i) {
      Scalar v = TwoRow ? P(i, j) - k1(i) * Pa(j) - k2(i) * Pb(j) : P(i, j) - k1(i) * Pa(j);
      if (Forgetting) v *= lambda_inv_;
      Pn(i, j) = v;
    }
  }
  if (!accept_update(th, [&](int i, int j) { return Pn(i, j); })) return false;
  RCAC_UNROLL
  for (int j = 0; j < n; ++j) {
    RCAC_UNROLL
    for (int i = 0; i <= j; ++i) P_(i, j) = Pn(i, j);  // the upper triangle only: covariance() mirrors it
    theta_(j) = th(j);
  }
  residual_ = zhat;
  return true;
}

#if defined(RCAC_HAVE_SSE)
// The same recursion on four lanes (Kernel::sse): a vector of lθ ≤ 4 entries is one register (lanes
// ≥ lθ are zero), P is held as lθ column registers, P a and P b are column sums, the dot products
// are lane sums, and all of P's columns are updated at once. The updated columns' lower triangle is
// then replaced by the mirror of the upper one (the two triangles' packed results differ in
// rounding), so the stored P is exactly symmetric and the next step's columns read the same entries
// the scalar kernel would.
template <class Scalar, int NTheta, int NF, Kernel K>
template <bool TwoRow, bool Forgetting>
bool Rcac<Scalar, NTheta, NF, K>::update_packed(float z, float uf, simd::f4 b) noexcept {
  using namespace simd;
  constexpr int n = NTheta;
  f4 col[static_cast<std::size_t>(n)];
  for_each<0, n>([&](auto j) { col[j.value] = _mm_load_ps(P_col(j)); });
  const f4 a = _mm_load_ps(acc_col(0));  // Φ_f
  const f4 t = _mm_load_ps(theta_.data());
  f4 pa = mul(col[0], lane<0>(a));
  for_each<1, n>([&](auto j) { pa = mul_add(col[j.value], lane<j>(a), pa); });

  f4 k1, k2 = zero(), pb = zero(), th;
  float zhat;  // ẑ_k(θ_{k−1}) = z + Φ_f θ − u_f
  if constexpr (TwoRow) {
    pb = mul(col[0], lane<0>(b));
    for_each<1, n>([&](auto j) { pb = mul_add(col[j.value], lane<j>(b), pb); });
    // (a·Pa + λ/R_z, b·Pa, b·Pb + λ/R_u, a·θ) in one register: S and the ẑ sum.
    const f4 s = add(sums<n>(mul(a, pa), mul(b, pa), mul(b, pb), mul(a, t)), _mm_load_ps(lambda_over_r_));
    const float saa = _mm_cvtss_f32(s), sab = _mm_cvtss_f32(lane<1>(s));
    const float sbb = _mm_cvtss_f32(_mm_movehl_ps(s, s));
    zhat = (z - uf) + _mm_cvtss_f32(lane<3>(s));
    const float eb = sum<n>(mul(b, t));
    const float det = saa * sbb - sab * sab;
    if (!(det > 0.0f)) return false;  // also rejects NaN
    const f4 c = mul(s, splat(1.0f / det));  // (c_aa, c_ab, c_bb, ·) = (saa, sab, sbb, ·) / det
    const f4 c_aa = lane<0>(c), c_ab = lane<1>(c), c_bb = lane<2>(c);
    k1 = neg_mul_add(c_ab, pb, mul(c_bb, pa));
    k2 = neg_mul_add(c_ab, pa, mul(c_aa, pb));
    th = neg_mul_add(k2, splat(eb), neg_mul_add(k1, splat(zhat), t));
  } else {
    const float saa = lambda_over_r_[0] + sum<n>(mul(a, pa));
    zhat = (z - uf) + sum<n>(mul(a, t));
    if (!(saa > 0.0f)) return false;
    k1 = mul(pa, splat(1.0f / saa));
    th = neg_mul_add(k1, splat(zhat), t);
  }
  // P_k = (P − k1 Paᵀ − k2 Pbᵀ)/λ, column j at once; kept only if accept_update() takes it, as in
  // the scalar kernel.
  for_each<0, n>([&](auto j) {
    f4 c = neg_mul_add(k1, lane<j>(pa), col[j.value]);
    if constexpr (TwoRow) c = neg_mul_add(k2, lane<j>(pb), c);
    if constexpr (Forgetting) c = mul(c, splat(lambda_inv_));
    col[j.value] = c;
  });
  mirror_upper<n>(col);
  alignas(16) float upper[static_cast<std::size_t>(n)][4];
  for_each<0, n>([&](auto j) { _mm_store_ps(upper[j.value], col[j.value]); });
  alignas(16) float thv[4];
  _mm_store_ps(thv, th);
  const auto at = [](int i) { return static_cast<std::size_t>(i); };
  if (!accept_update([&](int i) { return thv[at(i)]; }, [&](int i, int j) { return upper[at(j)][at(i)]; }))
    return false;
  for_each<0, n>([&](auto j) { _mm_store_ps(P_col(j), col[j.value]); });
  _mm_store_ps(theta_.data(), th);
  residual_ = zhat;
  return true;
}
#endif

// The acceptance test of an update (docs/algorithm.md §3, "What a committed state satisfies"): θ_k and
// the diagonal of P_k finite (one NaN test: x·0 is NaN exactly for a non-finite x) and P_k positive
// definite, tested on the computed entries themselves, so nothing the rounding did is assumed away.
// With a finite diagonal, a passed positive-definiteness test also implies finite off-diagonal
// entries (an infinite or NaN P_ij makes a later pivot −inf or NaN). th(i) reads θ_k and upper(i, j),
// i ≤ j, P_k.
template <class Scalar, int NTheta, int NF, Kernel K>
template <class Theta, class Upper>
bool Rcac<Scalar, NTheta, NF, K>::accept_update(Theta&& th, Upper&& upper) noexcept {
  Scalar probe = th(0) * Scalar(0) + upper(0, 0) * Scalar(0);
  RCAC_UNROLL
  for (int i = 1; i < NTheta; ++i) probe += th(i) * Scalar(0) + upper(i, i) * Scalar(0);
  return !std::isnan(probe) && positive_definite_upper(upper);
}

// Whether the symmetric matrix with upper triangle upper(i, j), i ≤ j, and a finite diagonal is
// positive definite, by the cheapest test that is exact for its size:
//   lθ = 1: P_00 > 0;
//   lθ = 2: P_00 > 0 and P_00 P_11 > P_01² (two products compared, not subtracted: rounding is
//           monotone, so fl(P_00 P_11) > fl(P_01²) implies P_00 P_11 > P_01², and an expression
//           without a subtraction cannot be contracted into a fused multiply-add);
//   lθ ≥ 3: the pivots of the root-free Cholesky factorisation L D Lᵀ of P − c·diag(P) all > 0,
//           c = 2(lθ + 1)ε. The factorisation is backward stable (it is exact for a matrix within
//           about (lθ + 1)ε·√(P_ii P_jj) of P entry by entry), and the shift makes its success imply
//           that of the exact P in practice (the randomised test of tests/test_robustness.cpp checks
//           every committed P in long double); without it, float P at the edge were accepted.
template <class Scalar, int NTheta, int NF, Kernel K>
template <class Upper>
bool Rcac<Scalar, NTheta, NF, K>::positive_definite_upper(Upper&& upper) noexcept {
  if constexpr (NTheta == 1) {
    return upper(0, 0) > Scalar(0);
  } else if constexpr (NTheta == 2) {
    const Scalar p00 = upper(0, 0), p01 = upper(0, 1), p11 = upper(1, 1);
    return p00 > Scalar(0) && p00 * p11 > p01 * p01;
  } else {
    // Row j of L D (w) and of L (l) from the rows above: w_jk = P_kj − Σ_{m<k} w_jm l_km,
    // l_jk = w_jk / d_k, d_j = P_jj − Σ_{k<j} w_jk l_jk.
    Matrix w, l;
    Vector dinv;
    constexpr Scalar keep = Scalar(1) - Scalar(2 * (NTheta + 1)) * std::numeric_limits<Scalar>::epsilon();
    RCAC_UNROLL
    for (int j = 0; j < NTheta; ++j) {
      Scalar d = keep * upper(j, j);
      RCAC_UNROLL
      for (int k = 0; k < j; ++k) {
        Scalar v = upper(k, j);
        RCAC_UNROLL
        for (int m = 0; m < k; ++m) v -= w(j, m) * l(k, m);
        w(j, k) = v;
        l(j, k) = v * dinv(k);
        d -= v * l(j, k);
      }
      if (!(d > Scalar(0))) return false;  // also rejects NaN
      dinv(j) = Scalar(1) / d;
    }
    return true;
  }
}

// Whether a symmetric A (P₀ in configure(), a protection's P in adjust()) is positive definite, by the
// same test as a step's acceptance: a P₀ or an adjusted P that a step would then reject as indefinite
// must not be accepted either (a plain working-precision Cholesky accepted float matrices at the edge
// that are not positive definite in exact arithmetic).
template <class Scalar, int NTheta, int NF, Kernel K>
bool Rcac<Scalar, NTheta, NF, K>::positive_definite(const Matrix& A) noexcept {
  return positive_definite_upper([&A](int i, int j) { return A(i, j); });
}

template <class Scalar, int NTheta, int NF, Kernel K>
template <class F>
bool Rcac<Scalar, NTheta, NF, K>::adjust(F&& f) noexcept {
  Vector theta = this->theta();
  Matrix P = covariance();
  f(theta, P);
  if (!all_finite(theta) || !all_finite(P)) return false;
  P = (Scalar(0.5) * P + Scalar(0.5) * P.transpose()).eval();  // no overflow for any finite P
  if (!positive_definite(P)) return false;
  theta_.template head<NTheta>() = theta;
  P_ = padded(P);
  return true;
}

}  // namespace rcac
