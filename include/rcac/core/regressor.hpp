// PidRegressor: the digital PID regressor φ_k of one axis (the class comment below).
#pragma once

#include <Eigen/Core>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac {

/// Which entries φ_k has besides e_k (and the feedforward r_k, a separate template flag).
enum class RegressorKind {
  P,    ///< φ = [e]
  PI,   ///< φ = [e, γ]
  PD,   ///< φ = [e, Δe]
  PID   ///< φ = [e, γ, Δe]
};

/// The names of RegressorKind: "P", "PI", "PD", "PID".
inline constexpr EnumName<RegressorKind> kRegressorKindNames[] = {
    {RegressorKind::P, "P", nullptr},
    {RegressorKind::PI, "PI", nullptr},
    {RegressorKind::PD, "PD", nullptr},
    {RegressorKind::PID, "PID", nullptr},
};
/// The name table of RegressorKind (found by argument-dependent lookup).
constexpr const auto& enum_names(RegressorKind) noexcept { return kRegressorKindNames; }

/// The digital PID regressor φ_k of one axis (docs/algorithm.md §6.3), from the (possibly deadzoned) error e:
///
///     φ_k = [ e_k,  γ_k,  e_k − e_{k−1},  r_k ]     entries present by kind, always in this order
///     γ_k = clamp(γ_{k−1} + e_{k−1}·Δt, ±γ_max)
///
/// so θ holds (K_p, K_i, K_d[, K_ff]) of the adaptive part and u_k = φ_k θ_k. The integrator uses the
/// previous error: γ_k is known before e_k arrives, which is what makes the discrete PI/PID strictly
/// causal in its integral term (as flown). The size of φ is a compile-time constant of the kind, so the
/// updater's lθ follows from the regressor type:
///
///     using Phi = PidRegressor<float, RegressorKind::PI>;   // Phi::size == 2
///     Rcac<float, Phi::size> rcac;
///
/// Start-up (after construction or reset()): e_{−1} is taken as 0 for the integrator (γ₀ = 0) and as e₀
/// for the difference (Δe₀ = 0), so the first sample causes no derivative kick.
///
/// A non-finite e (or r) must not poison the state: step() then returns a φ that contains the non-finite
/// value (the updater rejects the step and leaves θ, P untouched) and commits nothing, so the next finite
/// sample continues from the last finite one.
template <class Scalar, RegressorKind Kind, bool Feedforward = false>
class PidRegressor {
 public:
  using scalar_type = Scalar;                ///< float or double
  static constexpr RegressorKind kind = Kind;  ///< the template's kind
  /// True when φ has the integral γ (PI, PID).
  static constexpr bool has_integral = Kind == RegressorKind::PI || Kind == RegressorKind::PID;
  /// True when φ has the difference Δe (PD, PID).
  static constexpr bool has_derivative = Kind == RegressorKind::PD || Kind == RegressorKind::PID;
  /// True when φ ends with the set point r (then call step(e, r)).
  static constexpr bool has_feedforward = Feedforward;
  /// lθ: the number of entries of φ (and of gains θ).
  static constexpr int size = 1 + int{has_integral} + int{has_derivative} + int{has_feedforward};

  /// Position of e_k in φ: always 0. Each index_* is an entry's position in φ, in the order
  /// [e, γ, Δe, r], or −1 when the kind has none.
  static constexpr int index_error = 0;
  /// Position of γ_k in φ, or −1 (P, PD).
  static constexpr int index_integral = has_integral ? 1 : -1;
  /// Position of Δe_k in φ, or −1 (P, PI).
  static constexpr int index_derivative = has_derivative ? 1 + int{has_integral} : -1;
  /// Position of r_k in φ (the last), or −1 without feedforward.
  static constexpr int index_feedforward = has_feedforward ? size - 1 : -1;

  using Row = Eigen::Matrix<Scalar, 1, size>;  ///< φ_k, a 1 × lθ row

  /// What configure() accepts; the defaults are valid.
  struct Params {
    Scalar dt = Scalar(0.0025);             ///< Δt > 0 [s]; PX4's rate loop runs at 400 Hz
    Scalar integrator_limit = Scalar(0.3);  ///< γ_max > 0: |γ| ≤ γ_max (flown rate loop: ±0.3)
  };

  /// Both parameters are validated for every kind (defaults are valid), so switching a loop from P to
  /// PI never meets a silently unvalidated Δt. On error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = check_positive(p.dt, "dt")) return e;
    if (auto e = check_positive(p.integrator_limit, "integrator_limit")) return e;
    params_ = p;
    return config_ok();
  }
  /// The parameters of the last successful configure() (the defaults before).
  const Params& params() const noexcept { return params_; }

  /// φ_k from e_k, and advance the state. For regressors without feedforward.
  Row step(Scalar e) noexcept {
    static_assert(!Feedforward, "this regressor has a feedforward entry: call step(e, r)");
    return advance(e, Scalar(0));
  }

  /// φ_k from e_k and the set point r_k, and advance the state. For regressors with feedforward.
  Row step(Scalar e, Scalar r) noexcept {
    static_assert(Feedforward, "this regressor has no feedforward entry: call step(e)");
    return advance(e, r);
  }

  /// Back to the start-up state (take-off): γ = 0, no previous error.
  void reset() noexcept {
    integral_ = Scalar(0);
    previous_error_ = Scalar(0);
    has_previous_ = false;
  }

  /// γ_k of the last accepted step (0 after reset, and always 0 for kinds without integral).
  Scalar integral() const noexcept { return integral_; }
  /// e of the last accepted step (0 after reset).
  Scalar previous_error() const noexcept { return previous_error_; }

 private:
  Row advance(Scalar e, Scalar r) noexcept {
    // Only the committed state enters γ_k; a non-finite e_k enters φ through its own entry.
    Scalar gamma = integral_;
    if constexpr (has_integral) {
      gamma = clamp_abs_ordered(integral_ + previous_error_ * params_.dt, params_.integrator_limit);
    }

    Row phi;
    phi(index_error) = e;
    if constexpr (has_integral) phi(index_integral) = gamma;
    if constexpr (has_derivative) phi(index_derivative) = has_previous_ ? e - previous_error_ : Scalar(0);
    if constexpr (has_feedforward) phi(index_feedforward) = r;

    if (all_finite(e) && all_finite(r)) {
      integral_ = gamma;
      previous_error_ = e;
      has_previous_ = true;
    }
    return phi;
  }

  Params params_{};
  Scalar integral_ = Scalar(0);        ///< γ_{k−1}
  Scalar previous_error_ = Scalar(0);  ///< e_{k−1}
  bool has_previous_ = false;
};

}  // namespace rcac
