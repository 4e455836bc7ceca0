// The vocabulary of the RCAC updater core (updater_core.hpp): the kernels, the step's status and
// result, and the two shapes of hyperparameters (scalar weights for one control, matrix weights for
// l_u coupled controls).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <type_traits>

#include "rcac/core/enum_names.hpp"
#include "rcac/core/simd.hpp"

namespace rcac {

/// The arithmetic of an updater's step, a template parameter of the updater (so it is part of the
/// type: two kernels are two types, with their own layouts and mangled names).
///   scalar  the closed-form two-row recursion (one control, l_z = l_u = 1) in element-by-element
///           loops: every target, float and double, any lθ (core/kernel_two_row.hpp);
///   sse     the same recursion on four SSE lanes: float with 2 ≤ lθ ≤ 4, x86-64 builds with SSE2 and
///           without RCAC_NO_SIMD, P held as 4 × 4 columns padded with zeros
///           (core/kernel_two_row_sse.hpp); it agrees with `scalar` to rounding, not bit for bit;
///   block   the general recursion for l_z performance variables and l_u controls, S factorised as
///           L D Lᵀ (core/kernel_block.hpp); any sizes, float and double.
enum class Kernel : std::uint8_t { scalar, sse, block };
/// \var Kernel::scalar
/// Closed-form two-row recursion in element-by-element loops: every target, float and double, any lθ.
/// \var Kernel::sse
/// The two-row recursion on four SSE lanes: float with 2 ≤ lθ ≤ 4 on x86-64 (SSE2) builds without
/// RCAC_NO_SIMD.
/// \var Kernel::block
/// The general l_z × l_u recursion (LDLᵀ of S): any sizes.

/// The names of Kernel: "scalar", "sse", "block".
inline constexpr EnumName<Kernel> kKernelNames[] = {
    {Kernel::scalar, "scalar", nullptr},
    {Kernel::sse, "sse", nullptr},
    {Kernel::block, "block", nullptr},
};
/// The name table of Kernel (found by argument-dependent lookup).
constexpr const auto& enum_names(Kernel) noexcept { return kKernelNames; }

/// True when this translation unit can use Kernel::sse: RCAC_HAVE_SSE (macros.hpp) is defined exactly
/// when the compiler targets SSE2 (__SSE2__, every x86-64 build) and RCAC_NO_SIMD is not defined.
constexpr bool sse_kernel_available() noexcept {
#if defined(RCAC_HAVE_SSE)
  return true;
#else
  return false;
#endif
}

/// The default kernel of a single-control updater: `sse` for float with 2 ≤ lθ ≤ 4 when
/// sse_kernel_available(), else `scalar`. The choice depends on the build flags (-msse2 is implied by
/// x86-64, RCAC_NO_SIMD turns it off), and so does the type `Rcac<float, 3>` names: two translation
/// units built with different flags name two different types (different layouts, different mangled
/// names), never one type with two layouts. A class that holds a default-kernel updater as a member
/// must therefore carry the kernel in its own template arguments (RcacAugmentation does, defaulted
/// the same way, and so do AxisLoop and the autopilot, which take the augmentation as an argument):
/// otherwise it would be one type with two layouts, an ODR violation no linker reports.
template <class Scalar, int NTheta>
constexpr Kernel default_kernel() noexcept {
  return sse_kernel_available() && std::is_same<Scalar, float>::value && NTheta >= 2 && NTheta <= 4
             ? Kernel::sse
             : Kernel::scalar;
}

/// The default kernel for l_z performance variables and l_u controls: default_kernel<Scalar, LTheta>()
/// for l_z = l_u = 1, Kernel::block otherwise.
template <class Scalar, int LZ, int LU, int LTheta>
constexpr Kernel default_kernel_for() noexcept {
  return LZ == 1 && LU == 1 ? default_kernel<Scalar, LTheta>() : Kernel::block;
}

/// What one step did. Every status still returns a control u = φ_k θ (θ is always finite, so u is
/// finite unless that product overflows; RcacAugmentation replaces a non-finite u by 0).
enum class StepStatus : std::uint8_t {
  updated,           ///< θ and P were updated; u = φ_k θ_k
  warming_up,        ///< not enough history yet (warm-up after a (re)start); θ kept
  frozen,            ///< adaptation frozen by the caller; u = φ_k θ
  non_finite_input,  ///< z, φ or u_prev non-finite: θ, P untouched, history restarted
  numerical_guard,   ///< the update would have produced a non-finite or non-positive-definite P: rejected
  not_configured,    ///< configure() has not succeeded; u = 0
};

/// The names of StepStatus: the enumerators' own, e.g. "updated".
inline constexpr EnumName<StepStatus> kStepStatusNames[] = {
    {StepStatus::updated, "updated", nullptr},
    {StepStatus::warming_up, "warming_up", nullptr},
    {StepStatus::frozen, "frozen", nullptr},
    {StepStatus::non_finite_input, "non_finite_input", nullptr},
    {StepStatus::numerical_guard, "numerical_guard", nullptr},
    {StepStatus::not_configured, "not_configured", nullptr},
};
/// The name table of StepStatus (found by argument-dependent lookup).
constexpr const auto& enum_names(StepStatus) noexcept { return kStepStatusNames; }

/// The control and status one step returns. Control: Scalar for one control (Rcac), an l_u-vector for
/// l_u controls (MimoRcac).
template <class Scalar, class Control = Scalar>
struct StepResult {
  Control u;          ///< control to apply: φ_k θ_k (an entry whose row of φ_k is not finite: 0)
  StepStatus status;  ///< what the step did

  /// True when θ and P were updated (status == StepStatus::updated).
  constexpr bool updated() const noexcept { return status == StepStatus::updated; }
};

/// The result of a step of l_u controls.
template <class Scalar, int LU>
using MimoStepResult = StepResult<Scalar, Eigen::Matrix<Scalar, LU, 1>>;

/// Hyperparameters of an updater of one control (docs/algorithm.md §1, §9). Defaults are valid except
/// `filter`, which has no sensible default: its sign encodes the sign of the plant's response and must
/// be chosen.
template <class Scalar, int NTheta, int NF>
struct RcacConfig {
  /// θ's type, lθ × 1.
  using Vector = Eigen::Matrix<Scalar, NTheta, 1>;
  /// P's type, lθ × lθ.
  using Matrix = Eigen::Matrix<Scalar, NTheta, NTheta>;
  /// The target filter's taps N_1 … N_nf.
  using Filter = Eigen::Matrix<Scalar, NF, 1>;

  Matrix p0 = Matrix::Identity();  ///< P₀ ≻ 0, the initial covariance (inverse regularisation)
  Vector theta0 = Vector::Zero();  ///< θ₀, the initial gains (and the regularisation centre)
  Scalar rz = Scalar(1);           ///< R_z > 0, weight of the retrospective performance ẑ
  Scalar ru = Scalar(0);           ///< R_u ≥ 0, weight of the control φθ (0: one-row form)
  Scalar lambda = Scalar(1);       ///< λ ∈ [0.5, 1], forgetting factor
  Filter filter = Filter::Zero();  ///< N_1 … N_nf of G_f(q) = Σ N_i q^{−i}; at least one ≠ 0
  int warmup = NF;                 ///< steps without update after (re)start; ≥ 0

  /// P₀ = p·I (p > 0 for configure() to accept it); returns *this for chaining.
  RcacConfig& set_p0(Scalar p) {
    p0 = p * Matrix::Identity();
    return *this;
  }
};

/// Hyperparameters of an updater of l_u controls from l_z performance variables (docs/algorithm.md
/// §8). The same parameters as RcacConfig with matrix weights and taps; defaults are valid except
/// `filter` (all zero: it encodes the sign and delay of the plant's response and must be chosen).
template <class Scalar, int LZ, int LU, int LTheta, int NF>
struct MimoRcacConfig {
  using Vector = Eigen::Matrix<Scalar, LTheta, 1>;       ///< θ's type, lθ × 1
  using Matrix = Eigen::Matrix<Scalar, LTheta, LTheta>;  ///< P's type, lθ × lθ
  using Tap = Eigen::Matrix<Scalar, LZ, LU>;             ///< one tap N_i, l_z × l_u
  /// The taps side by side: [N_1 N_2 … N_nf], l_z × (n_f·l_u).
  using Filter = Eigen::Matrix<Scalar, LZ, LU * NF>;

  Matrix p0 = Matrix::Identity();                                                ///< P₀ ≻ 0
  Vector theta0 = Vector::Zero();                                                ///< θ₀
  Eigen::Matrix<Scalar, LZ, LZ> rz = Eigen::Matrix<Scalar, LZ, LZ>::Identity();  ///< R_z ≻ 0
  Eigen::Matrix<Scalar, LU, LU> ru = Eigen::Matrix<Scalar, LU, LU>::Zero();      ///< R_u ⪰ 0
  Scalar lambda = Scalar(1);       ///< λ ∈ [0.5, 1], forgetting factor
  Filter filter = Filter::Zero();  ///< N_1 … N_nf; at least one entry ≠ 0
  int warmup = NF;                 ///< steps without update after (re)start; ≥ 0

  /// N_i, i = 1 … n_f (a writable block of `filter`).
  auto tap(int i) noexcept { return filter.template block<LZ, LU>(0, (i - 1) * LU); }
  /// N_i, i = 1 … n_f (a read-only block of `filter`).
  auto tap(int i) const noexcept { return filter.template block<LZ, LU>(0, (i - 1) * LU); }
  /// P₀ = p·I (p > 0 for configure() to accept it); returns *this for chaining.
  MimoRcacConfig& set_p0(Scalar p) {
    p0 = p * Matrix::Identity();
    return *this;
  }
};

namespace detail {

/// What the next finite step of an updater does, precomputed from configured, samples < warmup,
/// frozen, R_u ≠ 0 ("all rows": S has the control rows) and λ < 1 (RcacCore::set_mode() after any of
/// them changes): one test on the per-step path.
enum class UpdaterMode : std::uint8_t {
  not_configured,
  warming_up,
  frozen,
  z_rows,
  z_rows_forgetting,
  all_rows,
  all_rows_forgetting,
};

}  // namespace detail
}  // namespace rcac
