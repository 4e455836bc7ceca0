// Drift protections other than the deadzones (docs/algorithm.md §6.4): σ-modification (leakage toward θ₀),
// e-modification, projection of θ onto a box or an ellipsoid, and bounds on the covariance P.
// (Freezing is the updater's freeze().) None is in the flight-tested code; each is an option that composes
// with the deadzones and with the others.
//
// Every protection is a functor acting on the adapted state after an update,
//
//     template <class Vec, class Mat>
//     void operator()(Vec& theta, Mat& P, const Vec& theta0, const Mat& p0, Scalar z) const;
//
// with a Params struct, configure() validation (a rejected Params changes nothing) and a valid default.
// They are applied through the updater's adjust() (RcacCore::adjust(), every size), which works on copies
// and commits only a finite θ and a P that, symmetrised, passes the step's positive-definiteness test
// (definiteness.hpp), so a protection can never corrupt the updater. ProtectionChain is the one place
// that composes them: after a step that updated it applies those switched on, in order, and recomputes
// the step's u with the protected θ. Protected<Updater, Protections...> is an updater with a chain of
// fixed protections; DriftProtections is the chain of the four that RcacAugmentation switches at run
// time. z is the step's performance variable; for an updater of l_z > 1 performance variables
// (MimoRcac) it is ‖z‖₂, the magnitude e-modification scales with.
//
// Cost: each protection is O(lθ) (the covariance floor and reset O(lθ²)), with divisions only on the
// rare branch where a bound is active.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/core/updater.hpp"

namespace rcac {

/// σ-modification (leakage): θ ← θ − σ(θ − θ₀) after each update, i.e. a pull toward θ₀ by the fixed
/// fraction σ per step. Bounds θ when the excitation vanishes (drift) at the price of a bias toward θ₀
/// when it does not: the equilibrium gain solves the cost and the leak together.
template <class Scalar>
class Leakage {
 public:
  /// float or double.
  using scalar_type = Scalar;
  /// What configure() accepts; the default is valid.
  struct Params {
    Scalar sigma = Scalar(1e-4);  ///< σ ∈ (0, 1]: fraction of θ − θ₀ removed per updating step
  };

  /// σ finite and in (0, 1] (σ > 1 would overshoot θ₀); on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = check_positive(p.sigma, "sigma")) return e;
    if (p.sigma > Scalar(1)) {
      return config_error(ErrorCode::out_of_range, "sigma", "must be <= 1 (larger overshoots theta0)");
    }
    params_ = p;
    return config_ok();
  }
  /// The parameters of the last successful configure() (the defaults before).
  const Params& params() const noexcept { return params_; }

  /// θ ← θ − σ(θ − θ₀); P and z are not used.
  template <class Vec, class Mat>
  void operator()(Vec& theta, Mat&, const Vec& theta0, const Mat&, typename Vec::Scalar) const noexcept {
    static_assert(std::is_same<typename Vec::Scalar, Scalar>::value, "Scalar mismatch");
    theta -= params_.sigma * (theta - theta0);
  }

 private:
  Params params_{};
};

/// e-modification: leakage scaled by the error, θ ← θ − min(σ|z|, 1)(θ − θ₀). The leak vanishes as z → 0,
/// so a well-tuned loop keeps its gains, yet a persistent error cannot wind them up unopposed. The factor is
/// capped at 1 (θ₀ itself) so that one large z cannot overshoot θ₀. A non-finite z makes θ non-finite and
/// the update is rejected by adjust() rather than silently reset to θ₀.
template <class Scalar>
class EModification {
 public:
  /// float or double.
  using scalar_type = Scalar;
  /// What configure() accepts; the default is valid.
  struct Params {
    Scalar sigma = Scalar(1e-3);  ///< σ > 0: leak per unit |z| per updating step
  };

  /// σ finite and > 0; on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = check_positive(p.sigma, "sigma")) return e;
    params_ = p;
    return config_ok();
  }
  /// The parameters of the last successful configure() (the defaults before).
  const Params& params() const noexcept { return params_; }

  /// The fraction of θ − θ₀ removed for this z (NaN for a NaN z).
  Scalar factor(Scalar z) const noexcept {
    const Scalar f = params_.sigma * std::abs(z);
    return f > Scalar(1) ? Scalar(1) : f;  // written so that NaN propagates
  }

  /// θ ← θ − factor(z)(θ − θ₀); P is not used.
  template <class Vec, class Mat>
  void operator()(Vec& theta, Mat&, const Vec& theta0, const Mat&, typename Vec::Scalar z) const noexcept {
    static_assert(std::is_same<typename Vec::Scalar, Scalar>::value, "Scalar mismatch");
    theta -= factor(z) * (theta - theta0);
  }

 private:
  Params params_{};
};

/// Projection onto the box lower ≤ θ ≤ upper (element-wise clamp: the Euclidean projection, and the
/// projection in any diagonal metric). Infinite bounds are allowed and mean "unbounded" (the default is
/// the whole space). θ₀ should lie in the box, or the first update moves θ off it.
template <class Scalar, int N>
class BoxProjection {
 public:
  /// float or double.
  using scalar_type = Scalar;
  /// θ's type (N = lθ).
  using Vector = Eigen::Matrix<Scalar, N, 1>;
  /// The bounds; the default (−inf, +inf) is valid and leaves θ unconstrained.
  struct Params {
    /// Per-gain lower bound, < +inf (−inf: none).
    Vector lower = Vector::Constant(-std::numeric_limits<Scalar>::infinity());
    /// Per-gain upper bound, ≥ lower and > −inf (+inf: none).
    Vector upper = Vector::Constant(std::numeric_limits<Scalar>::infinity());
  };

  /// No NaN, lower_i < +inf, upper_i > −inf and lower_i ≤ upper_i for every i; on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    if (p.lower.hasNaN()) return config_error(ErrorCode::non_finite, "lower", "must not be NaN");
    if (p.upper.hasNaN()) return config_error(ErrorCode::non_finite, "upper", "must not be NaN");
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    for (int i = 0; i < N; ++i) {
      if (!(p.lower(i) < inf)) return config_error(ErrorCode::out_of_range, "lower", "must be < +inf");
      if (!(p.upper(i) > -inf)) return config_error(ErrorCode::out_of_range, "upper", "must be > -inf");
      if (!(p.lower(i) <= p.upper(i)))
        return config_error(ErrorCode::inconsistent, "upper", "must be >= lower");
    }
    params_ = p;
    return config_ok();
  }
  /// The parameters of the last successful configure() (the defaults before).
  const Params& params() const noexcept { return params_; }

  /// True when θ satisfies the bounds.
  template <class Vec>
  bool contains(const Vec& theta) const noexcept {
    return (theta.array() >= params_.lower.array()).all() && (theta.array() <= params_.upper.array()).all();
  }

  /// Clamps each θ_i into [lower_i, upper_i] (a NaN θ_i stays NaN, for adjust() to reject); P, θ₀ and
  /// z are not used.
  template <class Vec, class Mat>
  void operator()(Vec& theta, Mat&, const Vec&, const Mat&, typename Vec::Scalar) const noexcept {
    static_assert(std::is_same<typename Vec::Scalar, Scalar>::value, "Scalar mismatch");
    static_assert(Vec::RowsAtCompileTime == N && Vec::ColsAtCompileTime == 1, "theta must be N x 1");
    for (int i = 0; i < N; ++i) {
      // Not cwiseMax/cwiseMin: those may turn a NaN into a bound, which adjust() would then accept.
      const Scalar t = theta(i);
      theta(i) = t < params_.lower(i) ? params_.lower(i) : (t > params_.upper(i) ? params_.upper(i) : t);
    }
  }

 private:
  Params params_{};
};

/// Projection onto the ellipsoid (θ − c)ᵀ W (θ − c) ≤ r², W = diag(weights) ≻ 0. A point outside is
/// scaled radially toward c onto the boundary: that is the exact projection in the W-weighted norm (in
/// which the ellipsoid is a ball), needs no iteration, and keeps θ − c's direction. The landing point is
/// pulled in by a relative 4ε so that it is inside despite rounding and a second projection is a no-op;
/// where the rounding of c + f·(θ − c) still leaves it outside (|c| much larger than r), f is halved up
/// to four times and then θ = c, so the result is always inside by contains().
/// radius = +inf (the default) means unconstrained. c should be θ₀ or contain it.
template <class Scalar, int N>
class EllipsoidProjection {
 public:
  /// float or double.
  using scalar_type = Scalar;
  /// θ's type (N = lθ).
  using Vector = Eigen::Matrix<Scalar, N, 1>;
  /// The ellipsoid; the default (r = +inf) is valid and leaves θ unconstrained.
  struct Params {
    Vector center = Vector::Zero();                           ///< c
    Vector weights = Vector::Ones();                          ///< diagonal of W, each > 0
    Scalar radius = std::numeric_limits<Scalar>::infinity();  ///< r > 0
  };

  /// Configured with the default Params (unconstrained).
  EllipsoidProjection() noexcept { (void)configure(Params{}); }

  /// center and weights finite, every weight in (0, weight_max()], radius > 0 and not NaN (+inf: no
  /// constraint); on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = check_finite(p.center, "center")) return e;
    if (auto e = check_finite(p.weights, "weights")) return e;
    if (!(p.weights.array() > Scalar(0)).all()) {
      return config_error(ErrorCode::not_positive, "weights", "must all be > 0");
    }
    // Bounded so that the level of a direction scaled to |θ − c|∞ = 1 is finite (operator()).
    if (!(p.weights.maxCoeff() <= weight_max())) {
      return config_error(ErrorCode::out_of_range, "weights",
                          "must not exceed 1.8e19 (float) / 1.3e154 (double)");
    }
    if (std::isnan(p.radius)) return config_error(ErrorCode::non_finite, "radius", "must not be NaN");
    if (!(p.radius > Scalar(0))) return config_error(ErrorCode::not_positive, "radius", "must be > 0");
    params_ = p;
    sqrt_weights_ = p.weights.array().sqrt();
    radius_sq_ = p.radius * p.radius;  // overflows to inf for an enormous r: still "no constraint"
    return config_ok();
  }
  /// The parameters of the last successful configure() (the defaults before).
  const Params& params() const noexcept { return params_; }

  /// (θ − c)ᵀ W (θ − c), computed as Σ (√w_i (θ_i − c_i))²: finite whenever the level is, also for a
  /// subnormal w_i and a large θ_i − c_i, where w_i (θ_i − c_i)² would overflow on the way.
  template <class Vec>
  Scalar level(const Vec& theta) const noexcept {
    return ((theta - params_.center).array() * sqrt_weights_.array()).square().sum();
  }
  /// True when θ is inside or on the ellipsoid, level(θ) ≤ r² (false for a NaN θ).
  template <class Vec>
  bool contains(const Vec& theta) const noexcept {
    return level(theta) <= radius_sq_;
  }

  /// A θ outside is scaled radially toward c to just inside the boundary (see the class comment); θ
  /// inside, or NaN, is left as it is. P, θ₀ and z are not used.
  template <class Vec, class Mat>
  void operator()(Vec& theta, Mat&, const Vec&, const Mat&, typename Vec::Scalar) const noexcept {
    static_assert(std::is_same<typename Vec::Scalar, Scalar>::value, "Scalar mismatch");
    static_assert(Vec::RowsAtCompileTime == N && Vec::ColsAtCompileTime == 1, "theta must be N x 1");
    const Scalar q = level(theta);
    if (q > radius_sq_) {  // false for NaN: a NaN θ stays NaN and adjust() rejects it
      const Scalar shrink = Scalar(1) - Scalar(4) * std::numeric_limits<Scalar>::epsilon();
      const Vector dir = theta - params_.center;  // non-finite only if θ is far beyond max: rejected
      Scalar factor;
      if (std::isinf(q)) {
        // The level overflowed for a finite θ: measure dir/s, s = |dir|∞, whose level is at most
        // N·weight_max(), and divide by s separately (√q = s·√q_s would overflow again).
        const Scalar s = dir.cwiseAbs().maxCoeff();
        const Scalar qs = ((dir / s).array() * sqrt_weights_.array()).square().sum();
        factor = shrink * params_.radius / s / std::sqrt(qs);
      } else {
        factor = shrink * params_.radius / std::sqrt(q);
      }
      theta = params_.center + factor * dir;
      // Rounding of c + f·dir can leave θ outside (see the class note): halve f, at most 4 times.
      for (int halvings = 0; !contains(theta); ++halvings) {
        if (halvings == 4) {
          theta = params_.center;
          break;
        }
        factor *= Scalar(0.5);
        theta = params_.center + factor * dir;
      }
    }
  }

  /// The largest weight configure() accepts: 2^e, e = half the exponent range (float ≈ 1.8e19).
  static Scalar weight_max() noexcept { return config_bound<Scalar>(); }

 private:
  Params params_{};
  Vector sqrt_weights_ = Vector::Ones();
  Scalar radius_sq_ = std::numeric_limits<Scalar>::infinity();
};

/// What CovarianceBound measures of P.
enum class CovarianceMeasure {
  trace,         ///< tr P: the sum of the eigenvalues (bounds all of them)
  max_diagonal,  ///< max_i P_ii: the largest per-gain variance
};

/// What CovarianceBound does when P exceeds the upper bound.
enum class CovarianceAction {
  rescale,  ///< P ← P·(max / m(P)): keeps P's shape (its learned directions), caps its size
  reset,  ///< P ← P₀: forgets what was learned (covariance resetting); rescaled if P₀ itself exceeds max
};

/// The names of CovarianceMeasure: "trace", "max_diagonal".
inline constexpr EnumName<CovarianceMeasure> kCovarianceMeasureNames[] = {
    {CovarianceMeasure::trace, "trace", nullptr},
    {CovarianceMeasure::max_diagonal, "max_diagonal", nullptr},
};
/// The name table of CovarianceMeasure (found by argument-dependent lookup).
constexpr const auto& enum_names(CovarianceMeasure) noexcept { return kCovarianceMeasureNames; }

/// The names of CovarianceAction: "rescale", "reset".
inline constexpr EnumName<CovarianceAction> kCovarianceActionNames[] = {
    {CovarianceAction::rescale, "rescale", nullptr},
    {CovarianceAction::reset, "reset", nullptr},
};
/// The name table of CovarianceAction (found by argument-dependent lookup).
constexpr const auto& enum_names(CovarianceAction) noexcept { return kCovarianceActionNames; }

/// Bounds on the covariance: an upper bound against covariance wind-up (P grows without bound when λ < 1
/// and the excitation vanishes, so one burst of noise then moves θ far), and an optional floor against
/// covariance wind-down (P → 0 stops adaptation altogether). The floor adds δI with δ chosen to bring the
/// measure up to `min`, which lifts every eigenvalue. Both keep P symmetric positive definite: a positive
/// scale, P₀, or P + δI with δ > 0.
template <class Scalar>
class CovarianceBound {
 public:
  /// float or double.
  using scalar_type = Scalar;
  /// The bounds; the default (no bound, no floor) is valid.
  struct Params {
    Scalar max = std::numeric_limits<Scalar>::infinity();  ///< upper bound on m(P), > 0 (inf: none)
    Scalar min = Scalar(0);                                ///< floor on m(P), ≥ 0 and < max (0: none)
    /// m(P): what is compared with max and min.
    CovarianceMeasure measure = CovarianceMeasure::trace;
    /// What is done when m(P) > max.
    CovarianceAction action = CovarianceAction::rescale;
  };

  /// max not NaN and at least min_bound() (+inf: no bound), min finite with 0 ≤ min < max, measure
  /// and action valid enumerators; on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    if (std::isnan(p.max)) return config_error(ErrorCode::non_finite, "max", "must not be NaN");
    if (!(p.max > Scalar(0))) return config_error(ErrorCode::not_positive, "max", "must be > 0");
    // A bound below 2^−e (e = half the exponent range, as for the updater's P₀) would make P's entries
    // so small that their products underflow and the updater's positive-definiteness test fails.
    if (p.max < min_bound()) {
      return config_error(ErrorCode::out_of_range, "max", "must be at least 5.4e-20 (float) / 7.5e-155 (double)");
    }
    if (auto e = check_nonnegative(p.min, "min")) return e;
    if (!(p.min < p.max)) return config_error(ErrorCode::inconsistent, "min", "must be < max");
    if (p.measure != CovarianceMeasure::trace && p.measure != CovarianceMeasure::max_diagonal) {
      return config_error(ErrorCode::out_of_range, "measure", "is not a CovarianceMeasure");
    }
    if (p.action != CovarianceAction::rescale && p.action != CovarianceAction::reset) {
      return config_error(ErrorCode::out_of_range, "action", "is not a CovarianceAction");
    }
    params_ = p;
    return config_ok();
  }
  /// The parameters of the last successful configure() (the defaults before).
  const Params& params() const noexcept { return params_; }

  /// The smallest upper bound configure() accepts: 2^−e, e = half the exponent range.
  static Scalar min_bound() noexcept { return Scalar(1) / config_bound<Scalar>(); }

  /// m(P) as configured.
  template <class Mat>
  Scalar measure(const Mat& P) const noexcept {
    return params_.measure == CovarianceMeasure::trace ? P.trace() : P.diagonal().maxCoeff();
  }

  /// m(P) > max: P rescaled to m = max, or (action reset) P ← P₀, rescaled if P₀ exceeds max too;
  /// m(P) < min: P ← P + δI with m(P + δI) = min. θ and z are not used.
  template <class Vec, class Mat>
  void operator()(Vec&, Mat& P, const Vec&, const Mat& p0, typename Vec::Scalar) const noexcept {
    static_assert(std::is_same<typename Mat::Scalar, Scalar>::value, "Scalar mismatch");
    Scalar m = measure(P);
    if (m > params_.max) {
      if (params_.action == CovarianceAction::reset) {
        P = p0;
        m = measure(P);
      }
      if (m > params_.max) {
        if (std::isinf(m)) {
          // tr P overflowed (finite entries, each below max): scale with tr(P)/n, which cannot.
          constexpr Scalar inv_n = Scalar(1) / Scalar(Mat::RowsAtCompileTime);
          P *= (params_.max * inv_n) / (P.diagonal() * inv_n).sum();
        } else {
          P *= params_.max / m;
        }
      }
    } else if (m < params_.min) {
      // tr(P + δI) = tr P + nδ;  max_i (P + δI)_ii = max_i P_ii + δ.
      const Scalar gap = params_.min - m;
      constexpr Scalar inv_n = Scalar(1) / Scalar(Mat::RowsAtCompileTime);
      const Scalar delta = params_.measure == CovarianceMeasure::trace ? gap * inv_n : gap;
      P.diagonal().array() += delta;
    }
  }

 private:
  Params params_{};
};

/// The one composition of protections: a list of protections, each switched on or off at run time
/// (all on after construction), applied after a step that updated (StepStatus::updated) in list order.
/// Each goes through Updater::adjust() separately, so one that would produce a non-finite θ or an
/// indefinite P is dropped (and counted) without blocking the others. The step's u is then recomputed
/// as φ_k θ_k with the protected θ_k, so the control applied always uses gains that satisfy the
/// protections (e.g. inside the box), not the unprotected update. Updater: any updater of the core
/// (Rcac, MimoRcac); with l_z > 1 the protections see z as ‖z‖₂.
///
/// Protected<> applies one with every protection on; DriftProtections (below) is the chain of the four
/// run-time protections RcacAugmentation switches from its Params.
template <class... Protections>
class ProtectionChain {
 public:
  /// The number of protections.
  static constexpr std::size_t size = sizeof...(Protections);

  /// Every protection default-constructed (its valid default) and switched on.
  ProtectionChain() noexcept { on_.fill(true); }
  /// Copies of already configured protections, in list order, each switched on.
  explicit ProtectionChain(const Protections&... protections) noexcept : protections_(protections...) {
    on_.fill(true);
  }

  /// The I-th protection (list order), e.g. to configure() it.
  template <std::size_t I>
  auto& get() noexcept {
    return std::get<I>(protections_);
  }
  /// The I-th protection (list order).
  template <std::size_t I>
  const auto& get() const noexcept {
    return std::get<I>(protections_);
  }
  /// Switches the I-th protection on or off.
  template <std::size_t I>
  void enable(bool on) noexcept {
    std::get<I>(on_) = on;
  }
  /// True when the I-th protection is switched on.
  template <std::size_t I>
  bool enabled() const noexcept {
    return std::get<I>(on_);
  }
  /// True when some protection is switched on.
  bool any() const noexcept {
    for (const bool on : on_)
      if (on) return true;
    return false;
  }

  /// After `result = updater.step(z, phi, …)`: when the step updated, applies the protections switched
  /// on, in order, each through adjust(), and recomputes result.u with the protected θ; any other
  /// status changes nothing. Returns how many applications adjust() refused.
  template <class Updater, class Derived>
  long apply(Updater& updater, typename Updater::Result& result, typename Updater::ZArg z,
             const Eigen::MatrixBase<Derived>& phi) const noexcept {
    using S = typename Updater::scalar_type;
    if (result.status != StepStatus::updated) return 0;
    S zm;
    if constexpr (std::is_floating_point<std::decay_t<typename Updater::ZArg>>::value) {
      zm = z;
    } else {
      zm = z.norm();
    }
    long refused = 0;
    apply_each(updater, zm, refused, std::index_sequence_for<Protections...>{});
    const typename Updater::Vector theta = updater.theta();
    if constexpr (std::is_floating_point<decltype(result.u)>::value) {
      // Summed in index order from 0, the order the flown loops' control has always used.
      S u = S(0);
      for (int i = 0; i < Updater::n_theta; ++i) u += S(phi(0, i)) * theta(i);
      result.u = u;
    } else {
      const typename Updater::Regressor rows = phi.template cast<S>();
      result.u = rows * theta;
    }
    return refused;
  }

 private:
  template <class Updater, std::size_t... I>
  void apply_each(Updater& updater, typename Updater::scalar_type z, long& refused,
                  std::index_sequence<I...>) const noexcept {
    const auto& c = updater.config();
    const auto one = [&](bool on, const auto& protection) {
      if (!on) return;
      const bool ok = updater.adjust([&](typename Updater::Vector& theta, typename Updater::Matrix& P) {
        protection(theta, P, c.theta0, c.p0, z);
      });
      if (!ok) ++refused;
    };
    (one(std::get<I>(on_), std::get<I>(protections_)), ...);
  }

  std::tuple<Protections...> protections_{};
  std::array<bool, sizeof...(Protections)> on_{};
};

/// The drift protections switched on at run time, in the order they are applied: σ-modification
/// (Leakage), e-modification (EModification), box projection (BoxProjection; after the two leaks, so
/// the gains flown satisfy the box) and the covariance bound (CovarianceBound, on P only). N = lθ.
template <class Scalar, int N>
class DriftProtections {
 public:
  /// The chain the switches and parameters configure.
  using Chain = ProtectionChain<Leakage<Scalar>, EModification<Scalar>, BoxProjection<Scalar, N>,
                                CovarianceBound<Scalar>>;

  /// Each protection off unless its switch is set; only those switched on are validated.
  struct Params {
    bool sigma_mod = false;                                   ///< Leakage toward theta0
    typename Leakage<Scalar>::Params leakage{};                ///< its sigma
    bool e_mod = false;                                       ///< EModification, leak ~ |z_k|
    typename EModification<Scalar>::Params e_modification{};  ///< its sigma
    bool projection = false;                                  ///< BoxProjection of theta
    typename BoxProjection<Scalar, N>::Params box{};          ///< lower, upper
    bool covariance_bound = false;                            ///< CovarianceBound on P
    typename CovarianceBound<Scalar>::Params covariance{};    ///< max, min, measure, action

    /// True when some protection is switched on.
    bool any() const noexcept { return sigma_mod || e_mod || projection || covariance_bound; }
  };

  /// Every protection off.
  DriftProtections() noexcept { switch_on(Params{}); }

  /// Validates the parameters of the protections switched on. The error names the parameter as
  /// "protection.<switch>.<parameter>" (e.g. "protection.sigma_mod.sigma",
  /// "protection.projection.upper"): its place under a Params member called `protection`.
  static ConfigError validate(const Params& p) noexcept {
    DriftProtections d;
    return d.configure(p);
  }

  /// validate(), then the protections configured and switched as p says; on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    Chain chain;
    if (p.sigma_mod)
      if (auto e = chain.template get<0>().configure(p.leakage)) return named(e, "protection.sigma_mod.sigma");
    if (p.e_mod)
      if (auto e = chain.template get<1>().configure(p.e_modification))
        return named(e, "protection.e_mod.sigma");
    if (p.projection)
      if (auto e = chain.template get<2>().configure(p.box))
        return named(e, std::strcmp(e.parameter, "lower") == 0 ? "protection.projection.lower"
                                                               : "protection.projection.upper");
    if (p.covariance_bound)
      if (auto e = chain.template get<3>().configure(p.covariance)) {
        static constexpr const char* names[4][2] = {{"max", "protection.covariance_bound.max"},
                                                    {"min", "protection.covariance_bound.min"},
                                                    {"measure", "protection.covariance_bound.measure"},
                                                    {"action", "protection.covariance_bound.action"}};
        for (const auto& n : names)
          if (std::strcmp(e.parameter, n[0]) == 0) return named(e, n[1]);
        return e;
      }
    chain_ = chain;
    switch_on(p);
    return config_ok();
  }

  /// True when some protection is switched on.
  bool any() const noexcept { return any_; }
  /// The configured chain.
  const Chain& chain() const noexcept { return chain_; }

  /// ProtectionChain::apply() with the protections switched on.
  template <class Updater, class Derived>
  long apply(Updater& updater, typename Updater::Result& result, typename Updater::ZArg z,
             const Eigen::MatrixBase<Derived>& phi) const noexcept {
    return chain_.apply(updater, result, z, phi);
  }

 private:
  void switch_on(const Params& p) noexcept {
    chain_.template enable<0>(p.sigma_mod);
    chain_.template enable<1>(p.e_mod);
    chain_.template enable<2>(p.projection);
    chain_.template enable<3>(p.covariance_bound);
    any_ = p.any();
  }
  static ConfigError named(const ConfigError& e, const char* name) noexcept {
    return config_error(e.code, name, e.message);
  }

  Chain chain_{};
  bool any_ = false;
};

/// An updater with protections applied, in order, after every step that updated: the updater and a
/// ProtectionChain with every protection on (see there for what is applied and how u is recomputed).
///
///     Protected<Rcac<float, 2>, BoxProjection<float, 2>, CovarianceBound<float>> rcac;
///     rcac.configure(cfg);  rcac.protection<0>().configure(box);  rcac.protection<1>().configure(bound);
///     auto [u, status] = rcac.step(z, phi, u_prev);
template <class Updater, class... Protections>
class Protected {
 public:
  /// The wrapped updater (e.g. Rcac<float, 2>).
  using updater_type = Updater;
  /// θ's type, the updater's.
  using Vector = typename Updater::Vector;
  /// P's type, the updater's.
  using Matrix = typename Updater::Matrix;
  /// The updater's configuration (the protections have their own Params).
  using Config = typename Updater::Config;
  /// float or double.
  using scalar_type = typename Vector::Scalar;
  /// What step() returns, the updater's.
  using Result = typename Updater::Result;
  /// How step() takes z_k, the updater's.
  using ZArg = typename Updater::ZArg;
  /// How step() takes u_{k−1}, the updater's.
  using UArg = typename Updater::UArg;

  /// Updater and protections default-constructed (not configured; every protection in its valid default).
  Protected() = default;
  /// Copies of already configured protections, in the order of the template arguments.
  explicit Protected(const Protections&... protections) noexcept : chain_(protections...) {}

  /// Configures the updater (Updater::configure(); on error it keeps its previous configuration).
  /// The protections are configured separately, through protection<I>().
  ConfigError configure(const Config& config) noexcept { return updater_.configure(config); }

  /// Updater::step(), then ProtectionChain::apply(): if the step updated, every protection in order
  /// through adjust(), and u recomputed as φ_k θ_k with the protected θ_k. The status is the updater's.
  template <class Derived>
  Result step(ZArg z, const Eigen::MatrixBase<Derived>& phi, UArg u_prev) noexcept {
    Result result = updater_.step(z, phi, u_prev);
    rejected_ += chain_.apply(updater_, result, z, phi);
    return result;
  }

  /// Updater::reset(): θ = θ₀, P = P₀, filter state cleared (rejected() keeps its count).
  void reset() noexcept { updater_.reset(); }
  /// Updater::freeze(): keep u = φθ but stop adapting (no update, so no protection is applied).
  void freeze(bool frozen = true) noexcept { updater_.freeze(frozen); }
  /// Updater::frozen().
  bool frozen() const noexcept { return updater_.frozen(); }
  /// θ_k, after the protections.
  Vector theta() const noexcept { return updater_.theta(); }
  /// P_k, after the protections.
  Matrix covariance() const noexcept { return updater_.covariance(); }
  /// The updater's configuration.
  const Config& config() const noexcept { return updater_.config(); }
  /// Updater::configured().
  bool configured() const noexcept { return updater_.configured(); }
  /// Updater::residual(): ẑ_k(θ_{k−1}) of the last updating step.
  typename Updater::Residual residual() const noexcept { return updater_.residual(); }

  /// Protection applications that adjust() refused since construction (each one left θ, P as they were).
  long rejected() const noexcept { return rejected_; }

  /// The wrapped updater. A step taken on it directly bypasses the protections.
  Updater& updater() noexcept { return updater_; }
  /// The wrapped updater.
  const Updater& updater() const noexcept { return updater_; }
  /// The I-th protection (template order), e.g. to configure() it.
  template <std::size_t I>
  auto& protection() noexcept {
    return chain_.template get<I>();
  }
  /// The I-th protection (template order).
  template <std::size_t I>
  const auto& protection() const noexcept {
    return chain_.template get<I>();
  }

 private:
  Updater updater_{};
  ProtectionChain<Protections...> chain_{};
  long rejected_ = 0;
};

}  // namespace rcac
