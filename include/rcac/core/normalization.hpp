// Error normalisations g (docs/algorithm.md §6.2): odd, increasing, saturating maps with slope ν at 0 and bound μ,
// applied to z in the retrospective cost so that one large error (a gust, a set-point step) cannot
// throw the gains far in a single update. The flown rate and velocity loops use erf with μ = 1, ν = 1.1.
//
//     rational    g(z) = μνz / (μ + ν|z|)
//     arctangent  g(z) = (2μ/π) · atan(πνz / (2μ))
//     algebraic   g(z) = μνz / √(μ² + ν²z²)
//     tanh        g(z) = μ · tanh(νz/μ)
//     erf         g(z) = μ · erf(√π νz / (2μ))
//
// Correction: docs/algorithm.md §6.2 prints the arctangent map as (2ν/π)·atan(πνz/(2μ)). That has slope ν²/μ at 0
// and bound ν, so it meets the stated (ν, μ) only when μ = ν. Since atan′(0) = 1 and atan → π/2, the map
// with slope ν and bound μ needs the prefactor 2μ/π: d/dz (2μ/π)·atan(πνz/(2μ)) at 0 = (2μ/π)(πν/(2μ)) = ν.
// The other four check out as printed (each is μ·h(νz/μ·c) with h′(0)·c = 1, h → 1).
//
// Non-finite z is returned unchanged. A saturating map would otherwise turn a failed sensor (±inf) into a
// plausible error of ±μ, and the updater downstream could no longer see it and reject the step.
//
// A deadzone and a normalisation compose, g(𝒩(z)): compose(g, n) returns one functor for that.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "rcac/core/deadzone.hpp"  // detail::ElementwiseMap
#include "rcac/core/erf.hpp"
#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac {

/// μ and ν of every saturating map (docs/algorithm.md §6.2).
template <class Scalar>
struct NormalizationParams {
  Scalar mu = Scalar(1);  ///< μ > 0: the bound, |g(z)| < μ
  Scalar nu = Scalar(1);  ///< ν > 0: the slope at 0, g′(0) = ν
};

namespace detail {

template <class Scalar>
ConfigError check_normalization(const NormalizationParams<Scalar>& p) noexcept {
  if (auto e = check_positive(p.mu, "mu")) return e;
  return check_positive(p.nu, "nu");
}

/// Shared state: the parameters and the two constants every map uses, k (inner scale) and c (outer
/// scale), so that g(z) = c·h(k·z) costs two multiplies plus h.
template <class Scalar>
class SaturatingMapBase {
 public:
  using Params = NormalizationParams<Scalar>;
  const Params& params() const noexcept { return params_; }

 protected:
  ConfigError set(const Params& p, Scalar inner_per_nu_over_mu, Scalar outer_per_mu) noexcept {
    if (auto err = check_normalization(p)) return err;
    const Scalar k = inner_per_nu_over_mu * (p.nu / p.mu);
    const Scalar c = outer_per_mu * p.mu;
    // ν/μ can overflow (ν huge, μ tiny): the map would be a sign function, not a normalisation.
    if (!all_finite(k) || !(k > Scalar(0))) {
      return config_error(ErrorCode::out_of_range, "nu", "gives a non-finite or zero nu/mu");
    }
    params_ = p;
    k_ = k;
    c_ = c;
    return config_ok();
  }

  Params params_{};
  Scalar k_ = Scalar(1);
  Scalar c_ = Scalar(1);
};

}  // namespace detail

/// g(z) = z: lets a loop take the normalisation as a template parameter.
template <class Scalar>
class IdentityNormalization : public detail::ElementwiseMap<IdentityNormalization<Scalar>, Scalar> {
 public:
  using scalar_type = Scalar;                    ///< float or double
  using Params = NormalizationParams<Scalar>;  ///< accepted for interface parity; ignored
  using detail::ElementwiseMap<IdentityNormalization<Scalar>, Scalar>::operator();
  /// Accepts anything: the identity has no parameters (μ, ν are ignored).
  ConfigError configure(const Params&) noexcept { return config_ok(); }
  /// z itself (NaN and ±inf included).
  Scalar operator()(Scalar z) const noexcept { return z; }
  /// 1 everywhere.
  Scalar derivative(Scalar) const noexcept { return Scalar(1); }
};

/// g(z) = μνz/(μ + ν|z|) = μ·sign(z)·w/(1 + w), w = (ν/μ)|z|. Slowest to saturate (1 − g/μ ~ 1/w).
template <class Scalar>
class RationalNormalization : public detail::SaturatingMapBase<Scalar>,
                              public detail::ElementwiseMap<RationalNormalization<Scalar>, Scalar> {
  using Base = detail::SaturatingMapBase<Scalar>;

 public:
  using scalar_type = Scalar;  ///< float or double
  using typename Base::Params;
  using detail::ElementwiseMap<RationalNormalization<Scalar>, Scalar>::operator();

  /// Configured with the default Params (μ = ν = 1).
  RationalNormalization() noexcept { (void)configure(Params{}); }
  /// μ, ν finite and > 0, and ν/μ finite and nonzero (ErrorCode::out_of_range, named `nu`); on error
  /// nothing changes.
  ConfigError configure(const Params& p) noexcept { return this->set(p, Scalar(1), Scalar(1)); }

  /// g(z), |g(z)| ≤ μ; a non-finite z is returned unchanged.
  Scalar operator()(Scalar z) const noexcept {
    if (!all_finite(z)) return z;
    // Beyond 1/ε² the quotient rounds to 1 anyway; clamping keeps 1 + w from overflowing to inf/inf.
    const Scalar w_max =
        Scalar(1) / (std::numeric_limits<Scalar>::epsilon() * std::numeric_limits<Scalar>::epsilon());
    Scalar w = this->k_ * std::abs(z);
    w = w < w_max ? w : w_max;
    // Scale after dividing: w/(1 + w) ≤ 1 exactly in IEEE arithmetic, so |g| ≤ μ holds after rounding.
    const Scalar y = this->c_ * (w / (Scalar(1) + w));
    return z < Scalar(0) ? -y : y;
  }
  /// g′(z) = ν/(1 + w)², w = (ν/μ)|z|: ν at 0, → 0 as |z| → ∞.
  Scalar derivative(Scalar z) const noexcept {
    const Scalar q = Scalar(1) / (Scalar(1) + this->k_ * std::abs(z));
    return this->params_.nu * q * q;
  }
};

/// g(z) = (2μ/π)·atan(πνz/(2μ)) (corrected from docs/algorithm.md §6.2's print; see the file comment).
template <class Scalar>
class AtanNormalization : public detail::SaturatingMapBase<Scalar>,
                          public detail::ElementwiseMap<AtanNormalization<Scalar>, Scalar> {
  using Base = detail::SaturatingMapBase<Scalar>;
  static constexpr double kPi = 3.14159265358979323846;

 public:
  using scalar_type = Scalar;  ///< float or double
  using typename Base::Params;
  using detail::ElementwiseMap<AtanNormalization<Scalar>, Scalar>::operator();

  /// Configured with the default Params (μ = ν = 1).
  AtanNormalization() noexcept { (void)configure(Params{}); }
  /// μ, ν finite and > 0, and ν/μ finite and nonzero (ErrorCode::out_of_range, named `nu`); on error
  /// nothing changes.
  ConfigError configure(const Params& p) noexcept {
    return this->set(p, static_cast<Scalar>(kPi / 2.0), static_cast<Scalar>(2.0 / kPi));
  }

  /// g(z), |g(z)| ≤ μ; a non-finite z is returned unchanged.
  Scalar operator()(Scalar z) const noexcept {
    if (!all_finite(z)) return z;
    // (2/π rounded)·(atan's π/2 rounded) can exceed 1 by an ulp; keep the documented bound exact.
    return clamp_abs(this->c_ * std::atan(this->k_ * z), this->params_.mu);
  }
  /// g′(z) = ν/(1 + (πνz/(2μ))²).
  Scalar derivative(Scalar z) const noexcept {
    const Scalar kz = this->k_ * z;
    return this->params_.nu / (Scalar(1) + kz * kz);
  }
};

/// g(z) = μνz/√(μ² + ν²z²) = μ·sign(z)·w/√(1 + w²), w = (ν/μ)|z|.
template <class Scalar>
class AlgebraicNormalization : public detail::SaturatingMapBase<Scalar>,
                               public detail::ElementwiseMap<AlgebraicNormalization<Scalar>, Scalar> {
  using Base = detail::SaturatingMapBase<Scalar>;

 public:
  using scalar_type = Scalar;  ///< float or double
  using typename Base::Params;
  using detail::ElementwiseMap<AlgebraicNormalization<Scalar>, Scalar>::operator();

  /// Configured with the default Params (μ = ν = 1).
  AlgebraicNormalization() noexcept { (void)configure(Params{}); }
  /// μ, ν finite and > 0, and ν/μ finite and nonzero (ErrorCode::out_of_range, named `nu`); on error
  /// nothing changes.
  ConfigError configure(const Params& p) noexcept { return this->set(p, Scalar(1), Scalar(1)); }

  /// g(z), |g(z)| ≤ μ; a non-finite z is returned unchanged.
  Scalar operator()(Scalar z) const noexcept {
    if (!all_finite(z)) return z;
    // Beyond 1/ε the quotient rounds to 1; clamping keeps w² finite (w/√(inf) would give 0).
    const Scalar w_max = Scalar(1) / std::numeric_limits<Scalar>::epsilon();
    Scalar w = this->k_ * std::abs(z);
    w = w < w_max ? w : w_max;
    Scalar q = w / std::sqrt(Scalar(1) + w * w);
    q = q < Scalar(1) ? q : Scalar(1);  // rounding of w² and √ could leave q an ulp above 1
    const Scalar y = this->c_ * q;
    return z < Scalar(0) ? -y : y;
  }
  /// g′(z) = ν/(1 + w²)^{3/2}, w = νz/μ.
  Scalar derivative(Scalar z) const noexcept {
    const Scalar kz = this->k_ * z;
    const Scalar s = Scalar(1) + kz * kz;
    return this->params_.nu / (s * std::sqrt(s));
  }
};

/// g(z) = μ·tanh(νz/μ).
template <class Scalar>
class TanhNormalization : public detail::SaturatingMapBase<Scalar>,
                          public detail::ElementwiseMap<TanhNormalization<Scalar>, Scalar> {
  using Base = detail::SaturatingMapBase<Scalar>;

 public:
  using scalar_type = Scalar;  ///< float or double
  using typename Base::Params;
  using detail::ElementwiseMap<TanhNormalization<Scalar>, Scalar>::operator();

  /// Configured with the default Params (μ = ν = 1).
  TanhNormalization() noexcept { (void)configure(Params{}); }
  /// μ, ν finite and > 0, and ν/μ finite and nonzero (ErrorCode::out_of_range, named `nu`); on error
  /// nothing changes.
  ConfigError configure(const Params& p) noexcept { return this->set(p, Scalar(1), Scalar(1)); }

  /// g(z), |g(z)| ≤ μ; a non-finite z is returned unchanged.
  Scalar operator()(Scalar z) const noexcept {
    if (!all_finite(z)) return z;
    return this->c_ * std::tanh(this->k_ * z);
  }
  /// g′(z) = ν(1 − tanh²(νz/μ)).
  Scalar derivative(Scalar z) const noexcept {
    const Scalar t = std::tanh(this->k_ * z);
    return this->params_.nu * (Scalar(1) - t * t);
  }
};

/// g(z) = μ·erf(√π νz/(2μ)); erf′(0) = 2/√π, hence the √π/2. The flown choice (μ = 1, ν = 1.1).
template <class Scalar>
class ErfNormalization : public detail::SaturatingMapBase<Scalar>,
                         public detail::ElementwiseMap<ErfNormalization<Scalar>, Scalar> {
  using Base = detail::SaturatingMapBase<Scalar>;
  static constexpr double kSqrtPiOver2 = 0.88622692545275801365;  // √π/2

 public:
  using scalar_type = Scalar;  ///< float or double
  using typename Base::Params;
  using detail::ElementwiseMap<ErfNormalization<Scalar>, Scalar>::operator();

  /// Configured with the default Params (μ = ν = 1).
  ErfNormalization() noexcept { (void)configure(Params{}); }
  /// μ, ν finite and > 0, and ν/μ finite and nonzero (ErrorCode::out_of_range, named `nu`); on error
  /// nothing changes.
  ConfigError configure(const Params& p) noexcept {
    return this->set(p, static_cast<Scalar>(kSqrtPiOver2), Scalar(1));
  }

  /// g(z), |g(z)| ≤ μ; a non-finite z is returned unchanged.
  Scalar operator()(Scalar z) const noexcept {
    if (!all_finite(z)) return z;
    return this->c_ * rcac::erf(this->k_ * z);  // float: rcac's polynomial (erf.hpp)
  }
  /// g′(z) = ν·exp(−(√π νz/(2μ))²).
  Scalar derivative(Scalar z) const noexcept {
    const Scalar kz = this->k_ * z;
    return this->params_.nu * std::exp(-kz * kz);
  }
};

/// Which normalisation a run-time-configured loop uses.
enum class NormalizationKind {
  none,        ///< IdentityNormalization
  rational,    ///< RationalNormalization
  arctangent,  ///< AtanNormalization
  algebraic,   ///< AlgebraicNormalization
  tanh,        ///< TanhNormalization
  erf          ///< ErfNormalization (the flown choice)
};

/// The names of NormalizationKind: "none", "rational", "arctangent", "algebraic", "tanh", "erf".
inline constexpr EnumName<NormalizationKind> kNormalizationKindNames[] = {
    {NormalizationKind::none, "none", nullptr},
    {NormalizationKind::rational, "rational", nullptr},
    {NormalizationKind::arctangent, "arctangent", nullptr},
    {NormalizationKind::algebraic, "algebraic", nullptr},
    {NormalizationKind::tanh, "tanh", nullptr},
    {NormalizationKind::erf, "erf", nullptr},
};
/// The name table of NormalizationKind (found by argument-dependent lookup).
constexpr const auto& enum_names(NormalizationKind) noexcept { return kNormalizationKindNames; }

/// Run-time choice of the normalisation (one switch per call; the concrete maps are cheaper when the
/// kind is fixed at compile time).
template <class Scalar>
class Normalization : public detail::ElementwiseMap<Normalization<Scalar>, Scalar> {
 public:
  using scalar_type = Scalar;  ///< float or double
  /// The kind and the μ, ν of the selected map; the defaults are valid (none).
  struct Params {
    NormalizationKind kind = NormalizationKind::none;  ///< which map operator() applies
    Scalar mu = Scalar(1);                             ///< μ > 0: the bound (unused for none)
    Scalar nu = Scalar(1);                             ///< ν > 0: the slope at 0 (unused for none)
  };
  using detail::ElementwiseMap<Normalization<Scalar>, Scalar>::operator();

  /// μ and ν are validated for every kind but `none`, as by the selected map's configure() (a
  /// `kind` outside NormalizationKind is ErrorCode::out_of_range); on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    const NormalizationParams<Scalar> mn{p.mu, p.nu};
    Normalization next = *this;
    ConfigError err{};
    switch (p.kind) {
      case NormalizationKind::none: break;
      case NormalizationKind::rational: err = next.rational_.configure(mn); break;
      case NormalizationKind::arctangent: err = next.atan_.configure(mn); break;
      case NormalizationKind::algebraic: err = next.algebraic_.configure(mn); break;
      case NormalizationKind::tanh: err = next.tanh_.configure(mn); break;
      case NormalizationKind::erf: err = next.erf_.configure(mn); break;
      default: return config_error(ErrorCode::out_of_range, "kind", "is not a NormalizationKind");
    }
    if (err) return err;
    next.kind_ = p.kind;
    *this = next;
    return config_ok();
  }
  /// The kind of the last successful configure() (none before).
  NormalizationKind kind() const noexcept { return kind_; }

  /// g(z) of the selected kind (z itself for none; a non-finite z is returned unchanged).
  // The identity inline (no call on a loop without normalisation); the maps out of line, erf (the
  // flown map) tested first. On 32-bit Arm erf is inlined into the caller instead: that saves a call
  // and apply()'s prologue (s16–s31 survive calls there), while on x86-64, where every vector register
  // is caller-saved, it makes the axis loop spill around the call (std::erf beyond |x| = 1 is still a
  // call). docs/benchmarks.md ("Numbers behind the code's choices") has the measurements.
#if defined(__arm__)
  Scalar operator()(Scalar z) const noexcept {
    if (kind_ == NormalizationKind::none) return z;
    return kind_ == NormalizationKind::erf ? erf_(z) : apply(z);
  }
#else
  Scalar operator()(Scalar z) const noexcept { return kind_ == NormalizationKind::none ? z : apply(z); }
#endif
  /// g′(z) of the selected kind (1 for none).
  Scalar derivative(Scalar z) const noexcept {
    switch (kind_) {
      case NormalizationKind::rational: return rational_.derivative(z);
      case NormalizationKind::arctangent: return atan_.derivative(z);
      case NormalizationKind::algebraic: return algebraic_.derivative(z);
      case NormalizationKind::tanh: return tanh_.derivative(z);
      case NormalizationKind::erf: return erf_.derivative(z);
      case NormalizationKind::none: break;
    }
    return Scalar(1);
  }

 private:
  // The maps (erf, tanh, atan with their libm calls) are large: the compiler may keep this a call.
  Scalar apply(Scalar z) const noexcept {
    if (kind_ == NormalizationKind::erf) return erf_(z);
    switch (kind_) {
      case NormalizationKind::rational: return rational_(z);
      case NormalizationKind::arctangent: return atan_(z);
      case NormalizationKind::algebraic: return algebraic_(z);
      case NormalizationKind::tanh: return tanh_(z);
      case NormalizationKind::erf:  // taken above
      case NormalizationKind::none: break;
    }
    return z;
  }
  NormalizationKind kind_ = NormalizationKind::none;
  RationalNormalization<Scalar> rational_{};
  AtanNormalization<Scalar> atan_{};
  AlgebraicNormalization<Scalar> algebraic_{};
  TanhNormalization<Scalar> tanh_{};
  ErfNormalization<Scalar> erf_{};
};

/// outer ∘ inner as one functor, e.g. g(𝒩(z)) (docs/algorithm.md §6.2). Holds copies; configure them through
/// outer()/inner(). Both must map scalar_type to scalar_type.
template <class Outer, class Inner>
class Composed : public detail::ElementwiseMap<Composed<Outer, Inner>, typename Outer::scalar_type> {
 public:
  using scalar_type = typename Outer::scalar_type;  ///< the Scalar both maps share
  static_assert(std::is_same<scalar_type, typename Inner::scalar_type>::value,
                "composed maps must share their Scalar");
  using detail::ElementwiseMap<Composed<Outer, Inner>, scalar_type>::operator();

  /// Both maps default-constructed (each in its valid default state).
  Composed() = default;
  /// Copies of `outer` and `inner`, as configured.
  Composed(Outer outer, Inner inner) noexcept : outer_(std::move(outer)), inner_(std::move(inner)) {}

  /// outer(inner(z)).
  scalar_type operator()(scalar_type z) const noexcept { return outer_(inner_(z)); }
  /// Chain rule; needs derivative() on both.
  scalar_type derivative(scalar_type z) const noexcept {
    return outer_.derivative(inner_(z)) * inner_.derivative(z);
  }

  /// The held outer map, e.g. to configure() it.
  Outer& outer() noexcept { return outer_; }
  /// The held outer map.
  const Outer& outer() const noexcept { return outer_; }
  /// The held inner map, e.g. to configure() it.
  Inner& inner() noexcept { return inner_; }
  /// The held inner map.
  const Inner& inner() const noexcept { return inner_; }

 private:
  Outer outer_{};
  Inner inner_{};
};

/// compose(g, n)(z) = g(n(z)): the normalisation applied to the deadzoned error.
template <class Outer, class Inner>
Composed<Outer, Inner> compose(const Outer& outer, const Inner& inner) noexcept {
  return Composed<Outer, Inner>(outer, inner);
}

}  // namespace rcac
