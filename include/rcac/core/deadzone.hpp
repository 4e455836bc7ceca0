// Deadzones 𝒩₁, 𝒩₂, 𝒩₃ of the deadzone-augmented autopilot (docs/algorithm.md §6.1), plus the identity.
//
// A deadzone replaces the performance variable z by 𝒩(z) so that small errors (sensor noise, limit-cycle
// ripple) do not drive the adaptation, which is what makes the gains drift. All maps are odd: they are
// evaluated on |x| and the sign is restored, so 𝒩(−x) = −𝒩(x) holds bit for bit.
//
// Every functor
//   - has a Params struct and a valid default state (usable without configure()),
//   - validates once in configure(); a rejected Params leaves the previous state in place,
//   - precomputes everything that depends only on the parameters, so a call costs a few multiplies
//     and compares and never divides,
//   - propagates NaN and ±inf (a non-finite z must reach the updater, which then rejects the step),
//   - maps any fixed-size Eigen matrix/array element-wise.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac {

namespace detail {

/// Adds the element-wise overload to a scalar map. Derived classes must say
/// `using detail::ElementwiseMap<Derived, Scalar>::operator();` so that their scalar overload does not
/// hide this one.
template <class Derived, class Scalar>
struct ElementwiseMap {
  template <class M>
  typename M::PlainObject operator()(const Eigen::DenseBase<M>& x) const {
    static_assert(M::SizeAtCompileTime != Eigen::Dynamic,
                  "fixed-size only: the per-step path never allocates");
    static_assert(std::is_same<typename M::Scalar, Scalar>::value,
                  "element type must match the map's Scalar");
    const Derived& self = static_cast<const Derived&>(*this);
    typename M::PlainObject y;
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
      for (Eigen::Index i = 0; i < x.rows(); ++i) y(i, j) = self(x.derived().coeff(i, j));
    }
    return y;
  }
};

}  // namespace detail

/// No deadzone: lets a loop be written once with the deadzone as a template parameter.
template <class Scalar>
class IdentityDeadzone : public detail::ElementwiseMap<IdentityDeadzone<Scalar>, Scalar> {
 public:
  struct Params {};            ///< no parameters
  using scalar_type = Scalar;  ///< float or double
  using detail::ElementwiseMap<IdentityDeadzone<Scalar>, Scalar>::operator();

  /// Always accepts.
  ConfigError configure(const Params&) noexcept { return config_ok(); }
  /// The (empty) parameters.
  Params params() const noexcept { return {}; }

  /// x itself (NaN and ±inf included).
  Scalar operator()(Scalar x) const noexcept { return x; }
  /// 1 everywhere.
  Scalar derivative(Scalar) const noexcept { return Scalar(1); }
};

/// 𝒩₁, the hard deadzone: 0 for |x| ≤ s, x otherwise (docs/algorithm.md §6.1). Discontinuous at ±s, with a jump
/// of height s; the paper found it gave the least drift.
template <class Scalar>
class HardDeadzone : public detail::ElementwiseMap<HardDeadzone<Scalar>, Scalar> {
 public:
  /// What configure() accepts; the default is valid.
  struct Params {
    Scalar s = Scalar(0.02);  ///< half-width of the zero band; the paper's figures use 0.02 rad/s
  };
  using scalar_type = Scalar;  ///< float or double
  using detail::ElementwiseMap<HardDeadzone<Scalar>, Scalar>::operator();

  /// s must be finite and > 0; on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = check_positive(p.s, "s")) return e;
    params_ = p;
    return config_ok();
  }
  /// The parameters of the last successful configure() (the defaults before).
  const Params& params() const noexcept { return params_; }

  /// 𝒩₁(x): 0 for |x| ≤ s, else x. NaN fails the comparison and is returned as is.
  Scalar operator()(Scalar x) const noexcept { return std::abs(x) <= params_.s ? Scalar(0) : x; }

  /// Slope away from the jump (0 inside, 1 outside); at |x| = s it reports the inside value.
  Scalar derivative(Scalar x) const noexcept { return std::abs(x) <= params_.s ? Scalar(0) : Scalar(1); }

 private:
  Params params_{};
};

/// 𝒩₂: zero band, cubic a(|x| − s₁)³ up to s₂ = s₁ + d, d = 1/√(3a), then slope 1 (docs/algorithm.md §6.1).
/// Because 3ad² = 1, the outer branch a d³ + 3ad²(|x| − s₂) is |x| − (s₁ + 2d/3): the output lags the
/// input by that constant bias, unlike 𝒩₃. C¹ everywhere (C² at ±s₁).
///
/// The paper's first case reads "x < s₂"; it must be x < −s₂ (docs/algorithm.md §6.1). Its "α" is `a` here.
template <class Scalar>
class CubicDeadzone : public detail::ElementwiseMap<CubicDeadzone<Scalar>, Scalar> {
 public:
  /// What configure() accepts; the defaults are valid.
  struct Params {
    Scalar s1 = Scalar(0.02);  ///< s₁: half-width of the zero band
    Scalar a = Scalar(1000);   ///< α in the paper: curvature of the transition (d = 1/√(3a))
  };
  using scalar_type = Scalar;  ///< float or double
  using detail::ElementwiseMap<CubicDeadzone<Scalar>, Scalar>::operator();

  /// Configured with the default Params.
  CubicDeadzone() noexcept { (void)configure(Params{}); }

  /// s₁ and a finite and > 0; ErrorCode::out_of_range (named `a`) when s₂ = s₁ + d rounds to s₁
  /// or overflows. On error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = check_positive(p.s1, "s1")) return e;
    if (auto e = check_positive(p.a, "a")) return e;
    const Scalar d = Scalar(1) / std::sqrt(Scalar(3) * p.a);
    const Scalar s2 = p.s1 + d;
    const Scalar offset = p.s1 + Scalar(2) / Scalar(3) * d;
    // A huge s1 swallows d, and the cubic band s2 - s1 vanishes in rounding.
    if (!all_finite(s2) || !all_finite(offset) || !(s2 > p.s1)) {
      return config_error(ErrorCode::out_of_range, "a",
                          "is too large for s1: s2 = s1 + 1/sqrt(3a) rounds to s1");
    }
    params_ = p;
    s2_ = s2;
    d_ = d;
    offset_ = offset;
    return config_ok();
  }
  /// The parameters of the last successful configure().
  const Params& params() const noexcept { return params_; }
  Scalar s2() const noexcept { return s2_; }  ///< s₂ = s₁ + d
  Scalar d() const noexcept { return d_; }    ///< d = 1/√(3a)
  /// The constant bias of the outer branch, s₁ + 2d/3: 𝒩₂(x) = x − sign(x)·bias for |x| > s₂.
  Scalar bias() const noexcept { return offset_; }

  /// 𝒩₂(x): 0 for |x| ≤ s₁, sign(x)·a(|x| − s₁)³ up to s₂, x − sign(x)·bias() beyond; NaN gives NaN.
  Scalar operator()(Scalar x) const noexcept {
    const Scalar ax = std::abs(x);
    Scalar y;
    if (ax <= params_.s1) {
      y = Scalar(0);
    } else if (ax <= s2_) {
      const Scalar t = ax - params_.s1;
      y = params_.a * t * t * t;
    } else {
      y = ax - offset_;  // NaN lands here and stays NaN
    }
    return x < Scalar(0) ? -y : y;
  }

  /// 𝒩₂′(x): 0 in the zero band, 3a(|x| − s₁)² ∈ [0, 1] in the cubic band, 1 beyond.
  Scalar derivative(Scalar x) const noexcept {
    const Scalar ax = std::abs(x);
    if (ax <= params_.s1) return Scalar(0);
    if (ax <= s2_) {
      const Scalar t = ax - params_.s1;
      return Scalar(3) * (params_.a * t * t);  // a t² ≤ a d² = 1/3: 3a itself may overflow
    }
    return Scalar(1);
  }

 private:
  Params params_{};
  Scalar s2_{};
  Scalar d_{};
  Scalar offset_{};
};

/// 𝒩₃: zero band, cubic S from (s₁, 0) to (s₂, s₂), then exactly the identity (docs/algorithm.md §6.1). The cubic
/// p_u has p(s₁) = 0, p′(s₁) = 0, p(s₂) = s₂, p′(s₂) = 1; with t = x − s₁, d = s₂ − s₁ and τ = t/d ∈ [0, 1)
/// it is
///     p_u = (s₁ + 2s₂) τ² − (s₁ + s₂) τ³ = τ²(A − Bτ),   A = s₁ + 2s₂,  B = s₁ + s₂,
/// and p_l(x) = −p_u(−x). The paper's coefficient matrix has 3s₁³ where 3s₁² belongs; that typo would give
/// a slope of ≈9.9 at −s₁ for s₁ = 0.02, s₂ = 0.05 instead of 0.
///
/// Evaluated in τ rather than t (t²·(A/d² − B t/d³)): t² overflows once t exceeds √max (≈ 1.8e19 in
/// float), while τ ≤ 1 keeps every intermediate below A. configure() accepts only parameters for which
/// A, 2A, 3B and 1/d are finite, so the map and its derivative are finite for every finite input.
template <class Scalar>
class SmoothDeadzone : public detail::ElementwiseMap<SmoothDeadzone<Scalar>, Scalar> {
 public:
  /// What configure() accepts; the defaults are valid.
  struct Params {
    Scalar s1 = Scalar(0.02);  ///< s₁: half-width of the zero band
    Scalar s2 = Scalar(0.05);  ///< s₂: where the map becomes the identity
  };
  using scalar_type = Scalar;  ///< float or double
  using detail::ElementwiseMap<SmoothDeadzone<Scalar>, Scalar>::operator();

  /// Configured with the default Params.
  SmoothDeadzone() noexcept { (void)configure(Params{}); }

  /// s₁ > 0 and s₂ > s₁, both finite, with s₂ ≤ max/6 (so that 3(s₁ + s₂) is finite) and
  /// s₂ − s₁ ≥ 1/max (so that 1/d is finite); on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = check_positive(p.s1, "s1")) return e;
    if (auto e = check_finite(p.s2, "s2")) return e;
    if (!(p.s2 > p.s1)) return config_error(ErrorCode::inconsistent, "s2", "must be > s1");
    const Scalar d = p.s2 - p.s1;
    const Scalar inv_d = Scalar(1) / d;
    const Scalar a = p.s1 + Scalar(2) * p.s2, b = p.s1 + p.s2;
    if (!all_finite(Scalar(2) * a) || !all_finite(Scalar(3) * b)) {
      return config_error(ErrorCode::out_of_range, "s2", "is too large: 3 (s1 + s2) overflows");
    }
    if (!all_finite(inv_d)) {
      return config_error(ErrorCode::out_of_range, "s2", "is too close to s1: 1/(s2 - s1) overflows");
    }
    params_ = p;
    inv_d_ = inv_d;
    a_ = a;
    b_ = b;
    return config_ok();
  }
  /// The parameters of the last successful configure().
  const Params& params() const noexcept { return params_; }

  /// 𝒩₃(x): 0 for |x| ≤ s₁, sign(x)·p_u(|x|) for s₁ < |x| < s₂, exactly x beyond (NaN, ±inf too).
  Scalar operator()(Scalar x) const noexcept {
    const Scalar ax = std::abs(x);
    if (ax <= params_.s1) return Scalar(0);
    if (ax < params_.s2) {
      const Scalar tau = (ax - params_.s1) * inv_d_;
      const Scalar y = tau * tau * (a_ - b_ * tau);
      return x < Scalar(0) ? -y : y;
    }
    return x;  // exactly the identity (and NaN/inf pass through)
  }

  /// p′ = τ(2A − 3Bτ)/d inside the band: at most ≈ A/(2d) ≤ 1.5 (s₁ + s₂)/d, finite because d is at
  /// least an ulp of s₂.
  Scalar derivative(Scalar x) const noexcept {
    const Scalar ax = std::abs(x);
    if (ax <= params_.s1) return Scalar(0);
    if (ax < params_.s2) {
      const Scalar tau = (ax - params_.s1) * inv_d_;
      return tau * (Scalar(2) * a_ - Scalar(3) * b_ * tau) * inv_d_;
    }
    return Scalar(1);
  }

 private:
  Params params_{};
  Scalar inv_d_{};  ///< 1/(s₂ − s₁)
  Scalar a_{};      ///< A = s₁ + 2s₂
  Scalar b_{};      ///< B = s₁ + s₂
};

/// Which deadzone a run-time-configured loop uses (an experiment runner compares them without
/// recompiling).
enum class DeadzoneKind {
  none,   ///< IdentityDeadzone
  hard,   ///< HardDeadzone, 𝒩₁
  cubic,  ///< CubicDeadzone, 𝒩₂
  smooth  ///< SmoothDeadzone, 𝒩₃
};

/// The names of DeadzoneKind: "none", "hard", "cubic", "smooth", each map also by the paper's
/// name of it ("n1", "n2", "n3" for 𝒩₁, 𝒩₂, 𝒩₃; the quadcopter program's hyperparameter file
/// spells them so).
inline constexpr EnumName<DeadzoneKind> kDeadzoneKindNames[] = {
    {DeadzoneKind::none, "none", nullptr},
    {DeadzoneKind::hard, "hard", "n1"},
    {DeadzoneKind::cubic, "cubic", "n2"},
    {DeadzoneKind::smooth, "smooth", "n3"},
};
/// The name table of DeadzoneKind (found by argument-dependent lookup).
constexpr const auto& enum_names(DeadzoneKind) noexcept { return kDeadzoneKindNames; }

/// Run-time choice among 𝒩₁, 𝒩₂, 𝒩₃ and the identity. Holds all three (a few scalars each) rather than a
/// union so that switching kind keeps each one's last valid parameters. Costs one switch per call; use the
/// concrete functors when the kind is known at compile time.
template <class Scalar>
class Deadzone : public detail::ElementwiseMap<Deadzone<Scalar>, Scalar> {
 public:
  /// The kind and the parameters of each map; only those of `kind` are used and validated.
  struct Params {
    DeadzoneKind kind = DeadzoneKind::none;            ///< which map operator() applies
    typename HardDeadzone<Scalar>::Params hard{};      ///< for DeadzoneKind::hard
    typename CubicDeadzone<Scalar>::Params cubic{};    ///< for DeadzoneKind::cubic
    typename SmoothDeadzone<Scalar>::Params smooth{};  ///< for DeadzoneKind::smooth
  };
  using scalar_type = Scalar;  ///< float or double
  using detail::ElementwiseMap<Deadzone<Scalar>, Scalar>::operator();

  /// Validates only the parameters of the selected kind (a `kind` outside DeadzoneKind is
  /// ErrorCode::out_of_range); on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    HardDeadzone<Scalar> hard = hard_;
    CubicDeadzone<Scalar> cubic = cubic_;
    SmoothDeadzone<Scalar> smooth = smooth_;
    ConfigError err{};
    switch (p.kind) {
      case DeadzoneKind::none: break;
      case DeadzoneKind::hard: err = hard.configure(p.hard); break;
      case DeadzoneKind::cubic: err = cubic.configure(p.cubic); break;
      case DeadzoneKind::smooth: err = smooth.configure(p.smooth); break;
      default: return config_error(ErrorCode::out_of_range, "kind", "is not a DeadzoneKind");
    }
    if (err) return err;
    kind_ = p.kind;
    hard_ = hard;
    cubic_ = cubic;
    smooth_ = smooth;
    return config_ok();
  }
  /// The kind of the last successful configure() (none before).
  DeadzoneKind kind() const noexcept { return kind_; }

  /// 𝒩(x) of the selected kind (x itself for none).
  Scalar operator()(Scalar x) const noexcept {
    if (kind_ == DeadzoneKind::none) return x;  // the common case first: one compare
    switch (kind_) {
      case DeadzoneKind::hard: return hard_(x);
      case DeadzoneKind::cubic: return cubic_(x);
      case DeadzoneKind::smooth: return smooth_(x);
      case DeadzoneKind::none: break;
    }
    return x;
  }
  /// 𝒩′(x) of the selected kind (1 for none).
  Scalar derivative(Scalar x) const noexcept {
    switch (kind_) {
      case DeadzoneKind::hard: return hard_.derivative(x);
      case DeadzoneKind::cubic: return cubic_.derivative(x);
      case DeadzoneKind::smooth: return smooth_.derivative(x);
      case DeadzoneKind::none: break;
    }
    return Scalar(1);
  }

 private:
  DeadzoneKind kind_ = DeadzoneKind::none;
  HardDeadzone<Scalar> hard_{};
  CubicDeadzone<Scalar> cubic_{};
  SmoothDeadzone<Scalar> smooth_{};
};

}  // namespace rcac
