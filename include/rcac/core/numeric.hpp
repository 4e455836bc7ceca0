// Small numeric helpers shared by the per-step paths of the core.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <type_traits>

#include "rcac/core/macros.hpp"

namespace rcac {

/// True when every argument is finite. x*0 is 0 for a finite x and NaN for ±inf or NaN, and
/// adding the products cannot overflow, so one NaN test covers them all. (Requires IEEE
/// semantics: do not build rcac with -ffinite-math-only / -ffast-math.)
template <class Scalar, std::enable_if_t<std::is_floating_point<Scalar>::value, int> = 0>
inline bool all_finite(Scalar x) noexcept {
  return !std::isnan(x * Scalar(0));
}

/// True when every entry of m is finite (one NaN test of Σ m_ij·0; same IEEE requirement).
template <class Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  using Scalar = typename Derived::Scalar;
  return !std::isnan((m.derived() * Scalar(0)).sum());
}

/// x limited to [-limit, limit]; a NaN x passes through as NaN.
template <class Scalar>
constexpr Scalar clamp_abs(Scalar x, Scalar limit) noexcept {
  return x > limit ? limit : (x < -limit ? -limit : x);
}

namespace detail {
/// An array bound from a positive int size parameter (a plain int bound is a sign conversion).
constexpr std::size_t dim(int n) noexcept { return static_cast<std::size_t>(n); }

/// clamp_abs from minNum/maxNum (a NaN x gives −limit). Defined on every target so that the host
/// tests check it against clamp_abs.
template <class Scalar>
inline Scalar clamp_abs_minmax(Scalar x, Scalar limit) noexcept {
  return std::fmin(std::fmax(x, -limit), limit);
}
}  // namespace detail

/// clamp_abs for an x that cannot be NaN (±inf is fine), where the caller has excluded it: on
/// cores with minNum/maxNum instructions two of them and no compare, flag transfer or branch (a
/// NaN x would come out as −limit there); elsewhere clamp_abs itself.
template <class Scalar>
inline Scalar clamp_abs_ordered(Scalar x, Scalar limit) noexcept {
#if defined(RCAC_HAVE_MINMAXNM)
  return detail::clamp_abs_minmax(x, limit);
#else
  return clamp_abs(x, limit);
#endif
}

/// sign(x): 1 for x > 0, −1 for x < 0, 0 for ±0 and for NaN.
template <class Scalar>
constexpr Scalar sign_of(Scalar x) noexcept {
  return x > Scalar(0) ? Scalar(1) : (x < Scalar(0) ? Scalar(-1) : Scalar(0));
}

}  // namespace rcac
