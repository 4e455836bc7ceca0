// Small numeric helpers shared by the per-step paths of the core.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

namespace rcac {

/// True when every argument is finite. x*0 is 0 for a finite x and NaN for ±inf or NaN, and
/// adding the products cannot overflow, so one NaN test covers them all. (Requires IEEE
/// semantics: do not build rcac with -ffinite-math-only / -ffast-math.)
template <class Scalar, std::enable_if_t<std::is_floating_point<Scalar>::value, int> = 0>
inline bool all_finite(Scalar x) noexcept {
  return !std::isnan(x * Scalar(0));
}

template <class Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  using Scalar = typename Derived::Scalar;
  return !std::isnan((m.derived() * Scalar(0)).sum());
}

template <class Scalar>
constexpr Scalar clamp_abs(Scalar x, Scalar limit) noexcept {
  return x > limit ? limit : (x < -limit ? -limit : x);
}

template <class Scalar>
constexpr Scalar sign_of(Scalar x) noexcept {
  return x > Scalar(0) ? Scalar(1) : (x < Scalar(0) ? Scalar(-1) : Scalar(0));
}

}  // namespace rcac
