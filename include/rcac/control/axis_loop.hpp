// Layer 2: the one per-axis control-loop block every loop of the cascade is built from
// (G_r, G_v, G_q, G_omega; docs/quadcopter.md "Autopilot / Axis loop").
//
//   y_fixed = K_p e + I - K_d d                   (d: measured derivative, supplied by the caller)
//   u_raw   = alpha y_fixed + ff + u_adaptive     (docs/algorithm.md §1)
//   u       = clamp(u_raw, output_min, output_max)
//
// I holds K_i * integral(e dt) in output units (as PX4 does, so that its limit is an output
// limit: the rate loop's +-0.3 is normalised torque). It is advanced after the output is formed:
// the output at step k uses the integral of e_0..e_{k-1}, the order PX4 and the flown RCAC
// regressor (gamma_k = clamp(gamma_{k-1} + e_{k-1} dt)) both use. Optionally (PX4's rate
// controller) the increment is scaled by max(0, 1 - (e/e_r)^2), and the anti-windup follows
// either this step's clipping (AntiWindup::conditional) or the previous step's saturation
// (AntiWindup::previous_saturation).
//
// The feedforward is a reference, not a gain, so alpha does not scale it: detuning the gains must
// not change the trajectory being tracked.
//
// Everything here is allocation-free, exception-free and virtual-free; Scalar is float or double.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "rcac/core/enum_names.hpp"
#include "rcac/core/error.hpp"
#include "rcac/core/macros.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac::control {

/// The default adaptive slot: contributes nothing and costs nothing once inlined.
///
/// An Augmentation is any type with
///   Scalar step(Scalar error, Scalar setpoint, Scalar applied_prev);  // returns u_adaptive
///   void reset();
/// (or step_adaptive() instead of step(), see takes_adaptive_share below), where applied_prev is the loop's total output actually applied at the previous step (after
/// this loop's limits and any later limiting reported through AxisLoop::report_applied), which is
/// what the retrospective cost needs (docs/algorithm.md §1). The adaptive share of it, if wanted,
/// is applied_prev - (alpha y_fixed + ff) of that step, available from AxisLoop::state().
///
/// The optional capabilities below are explicit: a type declares each one it has as a
///   static constexpr bool NAME = true;   (NAME: one of the capabilities listed below)
/// and must then have the member(s), or the loop does not compile (a misspelt member is an error,
/// never a silently ignored one); a type with the member(s) but no declaration does not compile
/// either. Absent declaration and members: the capability is not used.
///
///   takes_adaptive_share  Scalar step_adaptive(Scalar error, Scalar setpoint,
///                                              Scalar adaptive_applied_prev);
///                         used instead of step(): the loop hands it AxisLoopState::adaptive_applied
///                         of the previous step, the adaptive share of what was applied (what
///                         RCAC's retrospective cost needs, rcac_augmentation.hpp).
///   holds_adaptation      void hold(bool on);   keep adapting (false) or hold the adapted state
///                         (true); for the cascade's adaptation hold (AxisLoop::hold_adaptation).
///   has_gate              bool gate_frozen() const;   its own plausibility gate distrusts the
///                         measurement (AxisLoop::degraded).
/// (supervisor.hpp adds `supervisable`, for the autopilot's AdaptationSupervisor.)
template <class Scalar>
struct NoAugmentation {
  constexpr Scalar step(Scalar, Scalar, Scalar) noexcept { return Scalar(0); }
  constexpr void reset() noexcept {}
};

/// How the integrator is kept from winding up against a limit.
enum class AntiWindup {
  /// Conditional integration within the step: the step's own limits, and a later stage's
  /// clipping reported through report_applied() in the same step, stop (undo) the integration
  /// of an error that pushes the output further out.
  conditional,
  /// PX4's rate controller (RateControl::updateIntegral): the saturation seen in the previous
  /// step (the loop's own limits and any later clipping reported through report_applied(), PX4's
  /// allocator status) removes the error's part toward the saturated side before integrating:
  /// e <- min(e, 0) after a high saturation, max(e, 0) after a low one.
  previous_saturation,
};

/// The names of AntiWindup: "conditional", "previous_saturation".
inline constexpr EnumName<AntiWindup> kAntiWindupNames[] = {
    {AntiWindup::conditional, "conditional", nullptr},
    {AntiWindup::previous_saturation, "previous_saturation", nullptr},
};
constexpr const auto& enum_names(AntiWindup) noexcept { return kAntiWindupNames; }

/// Hyperparameters of one axis; units are those of the loop's error and output.
template <class Scalar>
struct AxisLoopParams {
  Scalar kp = Scalar(0);  ///< output per unit error
  Scalar ki = Scalar(0);  ///< output per unit error-second
  Scalar kd = Scalar(0);  ///< output per unit of the measured derivative
  /// |I| <= integrator_limit (output units). +inf is allowed (no clamp).
  Scalar integrator_limit = std::numeric_limits<Scalar>::infinity();
  Scalar output_min = -std::numeric_limits<Scalar>::infinity();  ///< < 0 (or -inf)
  Scalar output_max = std::numeric_limits<Scalar>::infinity();   ///< > 0 (or +inf)
  Scalar alpha = Scalar(1);  ///< scale of the fixed-gain output, >= 0 (docs/algorithm.md §1)
  Scalar dt = Scalar(0);     ///< period at which this loop runs, s, > 0
  /// PX4's integrator reduction (RateControl's i_factor): the integration of e is scaled by
  /// max(0, 1 - (e / e_r)^2), so a large error (a flip, a set-point step) builds less integral.
  /// e_r in the error's units, > 0; +inf (the default): no reduction.
  Scalar integrator_reduction_error = std::numeric_limits<Scalar>::infinity();
  AntiWindup antiwindup = AntiWindup::conditional;
};

/// Everything a log (or an augmentation wanting its applied share) needs from the last step.
template <class Scalar>
struct AxisLoopState {
  Scalar error = Scalar(0);       ///< e = setpoint - measurement (or the caller's error)
  Scalar fixed = Scalar(0);       ///< y_fixed, before alpha
  Scalar adaptive = Scalar(0);    ///< u_adaptive
  Scalar feedforward = Scalar(0);
  Scalar output = Scalar(0);      ///< u after this loop's limits
  Scalar applied = Scalar(0);     ///< what was finally applied (output unless report_applied)
  /// The adaptive share of `applied`: `adaptive` when nothing clipped, else
  /// applied - (alpha fixed + feedforward) (the fixed part keeps priority).
  Scalar adaptive_applied = Scalar(0);
  Scalar integrator = Scalar(0);  ///< I, output units
  bool saturated = false;         ///< the limits (or a later limiter) clipped the output
  bool valid = true;              ///< false: a non-finite input; the output was the trim alpha I + ff
};

namespace detail {
// A capability an augmentation declares: `static constexpr bool <name> = true` (see NoAugmentation).
template <class A, class = void>
struct declares_adaptive_share : std::false_type {};
template <class A>
struct declares_adaptive_share<A, std::void_t<decltype(A::takes_adaptive_share)>>
    : std::bool_constant<bool(A::takes_adaptive_share)> {};
template <class A, class = void>
struct declares_hold : std::false_type {};
template <class A>
struct declares_hold<A, std::void_t<decltype(A::holds_adaptation)>>
    : std::bool_constant<bool(A::holds_adaptation)> {};
template <class A, class = void>
struct declares_gate : std::false_type {};
template <class A>
struct declares_gate<A, std::void_t<decltype(A::has_gate)>> : std::bool_constant<bool(A::has_gate)> {};

// The members themselves, found only to check a declaration against them.
template <class A, class S, class = void>
struct has_step_adaptive : std::false_type {};
template <class A, class S>
struct has_step_adaptive<
    A, S,
    std::enable_if_t<std::is_same<decltype(std::declval<A&>().step_adaptive(S(), S(), S())), S>::value>>
    : std::true_type {};
template <class A, class = void>
struct has_hold_member : std::false_type {};
template <class A>
struct has_hold_member<A, std::void_t<decltype(std::declval<A&>().hold(true))>> : std::true_type {};
template <class A, class = void>
struct has_gate_member : std::false_type {};
template <class A>
struct has_gate_member<A, std::void_t<decltype(bool(std::declval<const A&>().gate_frozen()))>>
    : std::true_type {};

/// The augmentation declares takes_adaptive_share (and has step_adaptive).
template <class A, class S>
struct takes_adaptive_share {
  static_assert(!declares_adaptive_share<A>::value || has_step_adaptive<A, S>::value,
                "the augmentation declares takes_adaptive_share = true but has no member "
                "Scalar step_adaptive(Scalar error, Scalar setpoint, Scalar adaptive_applied_prev)");
  static_assert(declares_adaptive_share<A>::value || !has_step_adaptive<A, S>::value,
                "the augmentation has step_adaptive() but does not declare "
                "static constexpr bool takes_adaptive_share = true");
  static constexpr bool value = declares_adaptive_share<A>::value;
};
/// The augmentation declares holds_adaptation (and has hold(bool)).
template <class A>
struct can_hold {
  static_assert(!declares_hold<A>::value || has_hold_member<A>::value,
                "the augmentation declares holds_adaptation = true but has no member void hold(bool)");
  static_assert(declares_hold<A>::value || !has_hold_member<A>::value,
                "the augmentation has hold(bool) but does not declare "
                "static constexpr bool holds_adaptation = true");
  static constexpr bool value = declares_hold<A>::value;
};
/// The augmentation declares has_gate (and has bool gate_frozen() const).
template <class A>
struct has_gate {
  static_assert(!declares_gate<A>::value || has_gate_member<A>::value,
                "the augmentation declares has_gate = true but has no member bool gate_frozen() const");
  static_assert(declares_gate<A>::value || !has_gate_member<A>::value,
                "the augmentation has gate_frozen() but does not declare "
                "static constexpr bool has_gate = true");
  static constexpr bool value = declares_gate<A>::value;
};
/// Every capability of the loop's interface checked (instantiated by AxisLoop itself, so a
/// mismatch is an error wherever the loop is used, not only where a capability is).
template <class A, class S>
constexpr bool augmentation_checked() noexcept {
  return (takes_adaptive_share<A, S>::value || true) && (can_hold<A>::value || true) &&
         (has_gate<A>::value || true);
}
}  // namespace detail

/// Checks the rules of AxisLoopParams; names the field that fails.
template <class Scalar>
ConfigError validate(const AxisLoopParams<Scalar>& p) noexcept {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");
  if (auto e = check_nonnegative(p.kp, "kp")) return e;
  if (auto e = check_nonnegative(p.ki, "ki")) return e;
  if (auto e = check_nonnegative(p.kd, "kd")) return e;
  if (auto e = check_nonnegative(p.alpha, "alpha")) return e;
  if (std::isnan(p.integrator_limit))
    return config_error(ErrorCode::non_finite, "integrator_limit", "must not be NaN");
  if (!(p.integrator_limit > Scalar(0)))
    return config_error(ErrorCode::not_positive, "integrator_limit", "must be > 0");
  // A loop must be able to output zero (hover, no error), so the interval must contain it.
  if (std::isnan(p.output_max))
    return config_error(ErrorCode::non_finite, "output_max", "must not be NaN");
  if (!(p.output_max > Scalar(0)))
    return config_error(ErrorCode::not_positive, "output_max", "must be > 0");
  if (std::isnan(p.output_min))
    return config_error(ErrorCode::non_finite, "output_min", "must not be NaN");
  if (!(p.output_min < Scalar(0)))
    return config_error(ErrorCode::not_positive, "output_min", "must be < 0 (its magnitude > 0)");
  if (std::isnan(p.integrator_reduction_error) || !(p.integrator_reduction_error > Scalar(0)))
    return config_error(ErrorCode::not_positive, "integrator_reduction_error",
                        "must be > 0 (+inf: no reduction)");
  if (p.antiwindup != AntiWindup::conditional && p.antiwindup != AntiWindup::previous_saturation)
    return config_error(ErrorCode::out_of_range, "antiwindup", "is not an AntiWindup value");
  return check_positive(p.dt, "dt");
}

/// One axis: fixed-gain P/PI/PID + feedforward + adaptive slot, limits, anti-windup.
template <class Scalar, class Augmentation = NoAugmentation<Scalar>>
class AxisLoop {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");
  static_assert(detail::augmentation_checked<Augmentation, Scalar>(), "augmentation interface");

 public:
  using Params = AxisLoopParams<Scalar>;
  using State = AxisLoopState<Scalar>;

  /// Validates and stores p; on error the loop keeps its previous parameters. Resets the state.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = validate(p)) return e;
    params_ = p;
    reduce_integration_ = p.integrator_reduction_error < std::numeric_limits<Scalar>::infinity();
    inverse_reduction_error_ = reduce_integration_ ? Scalar(1) / p.integrator_reduction_error : Scalar(0);
    reset();
    return config_ok();
  }

  /// Zeroes integrator and history and resets the augmentation (call at take-off).
  void reset() noexcept {
    // Field by field: a whole-struct `state_ = State{}` inside std::array draws a false
    // -Wstringop-overflow from GCC at -O2 (an error under the project's -Werror).
    state_.error = state_.fixed = state_.adaptive = state_.feedforward = Scalar(0);
    state_.output = state_.applied = state_.integrator = Scalar(0);
    state_.adaptive_applied = Scalar(0);
    state_.saturated = false;
    state_.valid = true;
    integrator_before_ = Scalar(0);
    saturated_high_ = saturated_low_ = false;
    augmentation_.reset();
  }

  /// e = setpoint - measurement.
  Scalar step(Scalar setpoint, Scalar measurement, Scalar measured_derivative = Scalar(0),
              Scalar feedforward = Scalar(0), bool landed = false) noexcept {
    return step_error(setpoint - measurement, setpoint, measured_derivative, feedforward, landed);
  }

  /// For loops whose error is not a difference (the attitude loop's e_q). `setpoint` is only
  /// handed to the augmentation (its optional feedforward regressor entry).
  ///
  /// While landed the integrator holds and the augmentation is neither stepped nor added: on
  /// the ground the output does not move the vehicle, so integrating or adapting there only
  /// stores a wrong answer for the take-off.
  Scalar step_error(Scalar error, Scalar setpoint, Scalar measured_derivative = Scalar(0),
                    Scalar feedforward = Scalar(0), bool landed = false) noexcept {
    State& s = state_;
    integrator_before_ = s.integrator;
    if (!all_finite(error + setpoint + measured_derivative + feedforward))
      return output_trim(feedforward);
    s.valid = true;
    s.error = error;
    s.feedforward = feedforward;
    s.fixed = params_.kp * error + s.integrator - params_.kd * measured_derivative;
    if (landed) {
      s.adaptive = Scalar(0);
    } else if constexpr (detail::takes_adaptive_share<Augmentation, Scalar>::value) {
      s.adaptive = augmentation_.step_adaptive(error, setpoint, s.adaptive_applied);
    } else {
      s.adaptive = augmentation_.step(error, setpoint, s.applied);
    }
    const Scalar raw = params_.alpha * s.fixed + feedforward + s.adaptive;
    const bool high = raw > params_.output_max;
    const bool low = raw < params_.output_min;
    s.output = high ? params_.output_max : (low ? params_.output_min : raw);
    s.applied = s.output;
    s.adaptive_applied =
        high || low ? s.output - (params_.alpha * s.fixed + feedforward) : s.adaptive;
    s.saturated = high || low;
    if (params_.antiwindup == AntiWindup::conditional) {
      // Conditional integration: stop when the output is clipped and e pushes it further out.
      // K_i >= 0 and alpha >= 0, so a positive e always raises the integral's contribution.
      const bool winds_up = (high && error > Scalar(0)) || (low && error < Scalar(0));
      if (!landed && !winds_up) {
        if (RCAC_LIKELY(!reduce_integration_)) {
          s.integrator = clamp_abs_ordered(s.integrator + params_.ki * error * params_.dt,
                                           params_.integrator_limit);
        } else {
          s.integrator = clamp_abs_ordered(
              s.integrator + reduction(error) * params_.ki * error * params_.dt,
              params_.integrator_limit);
        }
      }
    } else {
      integrate_after_saturation(error, landed);
      saturated_high_ = high;
      saturated_low_ = low;
    }
    return s.output;
  }

  /// Tells the loop that a later stage (a norm limit over several axes, the thrust limits, the
  /// mixer) applied `applied` instead of its output. The integration of this step is undone when
  /// that clipping is in the direction the error pushes (same rule as the loop's own limits), and
  /// the augmentation will see `applied` as the previous applied control.
  void report_applied(Scalar applied) noexcept {
    State& s = state_;
    if (!s.valid || !all_finite(applied)) return;
    // Differences at rounding level (a limiter that recomputes its output through a matrix) are
    // not clipping; treating them as such would undo the integration at random.
    const Scalar mag = std::abs(s.output) > Scalar(1) ? std::abs(s.output) : Scalar(1);
    const Scalar tol = Scalar(64) * std::numeric_limits<Scalar>::epsilon() * mag;
    const bool cut_high = applied < s.output - tol;
    const bool cut_low = applied > s.output + tol;
    if (params_.antiwindup == AntiWindup::previous_saturation) {
      // PX4: the allocator's saturation acts on the next step's integration, not this one's.
      saturated_high_ = saturated_high_ || cut_high;
      saturated_low_ = saturated_low_ || cut_low;
    } else if ((cut_high && s.error > Scalar(0)) || (cut_low && s.error < Scalar(0))) {
      s.integrator = integrator_before_;
    }
    s.saturated = s.saturated || cut_high || cut_low;
    s.applied = applied;
    if (cut_high || cut_low)
      s.adaptive_applied = applied - (params_.alpha * s.fixed + s.feedforward);
  }

  /// Sets the integrator (output units, clamped), e.g. to start from a known hover thrust. A
  /// non-finite value is ignored: clamp_abs passes NaN through, and a NaN integrator would stay
  /// NaN (step_error's input check does not cover state).
  void set_integrator(Scalar value) noexcept {
    if (!all_finite(value)) return;
    state_.integrator = clamp_abs(value, params_.integrator_limit);
  }

  const Params& params() const noexcept { return params_; }
  const State& state() const noexcept { return state_; }
  Scalar output() const noexcept { return state_.applied; }
  Augmentation& augmentation() noexcept { return augmentation_; }
  const Augmentation& augmentation() const noexcept { return augmentation_; }

  /// True when the last step did not trust its measurement: it was not finite (the output was
  /// held) or the augmentation's plausibility gate rejected it or still holds after it.
  bool degraded() const noexcept {
    if constexpr (detail::has_gate<Augmentation>::value)
      return !state_.valid || augmentation_.gate_frozen();
    else
      return !state_.valid;
  }

  /// Holds (true) or releases (false) the augmentation's adaptation; its output keeps using the
  /// adapted state. A no-op for an augmentation without hold(bool).
  void hold_adaptation(bool on) noexcept {
    if constexpr (detail::can_hold<Augmentation>::value)
      augmentation_.hold(on);
    else
      static_cast<void>(on);
  }

  /// alpha may be changed in flight (detuning experiments) without resetting the state.
  ConfigError set_alpha(Scalar alpha) noexcept {
    if (auto e = check_nonnegative(alpha, "alpha")) return e;
    params_.alpha = alpha;
    return config_ok();
  }

 private:
  // i_factor = max(0, 1 - (e / e_r)^2), PX4's RateControl.
  Scalar reduction(Scalar error) const noexcept {
    const Scalar r = error * inverse_reduction_error_;
    const Scalar f = Scalar(1) - r * r;
    return f > Scalar(0) ? f : Scalar(0);
  }

  // PX4's RateControl::updateIntegral: the previous step's saturation clips the error toward
  // the saturated side, the integration is scaled by i_factor (when configured) and a
  // non-finite result is not stored. The product is formed in PX4's order,
  // ((i_factor K_i) e) dt, so that a float build matches PX4's arithmetic.
  void integrate_after_saturation(Scalar error, bool landed) noexcept {
    if (landed) return;
    Scalar e = error;
    if (saturated_high_ && e > Scalar(0)) e = Scalar(0);
    if (saturated_low_ && e < Scalar(0)) e = Scalar(0);
    const Scalar gain = reduce_integration_ ? reduction(e) * params_.ki : params_.ki;
    const Scalar next = state_.integrator + gain * e * params_.dt;
    if (all_finite(next)) state_.integrator = clamp_abs_ordered(next, params_.integrator_limit);
  }

  // A non-finite input (a dropout) must neither corrupt the integrator nor reach the
  // augmentation. The output is the loop's trim, alpha I + feedforward: the integral is the
  // loop's estimate of the steady output the axis needs, while the proportional, derivative and
  // adaptive terms of the last step are one noisy instant, which, held for the length of the
  // dropout, drives the axis open-loop (docs/robustness.md, the NaN pitch gyro). Kept out of
  // line: it is off the per-step path.
  RCAC_COLD Scalar output_trim(Scalar feedforward) noexcept {
    State& s = state_;
    s.valid = false;
    const Scalar ff = all_finite(feedforward) ? feedforward : Scalar(0);
    const Scalar raw = params_.alpha * s.integrator + ff;
    const bool high = raw > params_.output_max;
    const bool low = raw < params_.output_min;
    s.fixed = s.integrator;
    s.feedforward = ff;
    s.adaptive = Scalar(0);
    s.output = high ? params_.output_max : (low ? params_.output_min : raw);
    s.applied = s.output;
    s.adaptive_applied = Scalar(0);
    s.saturated = high || low;
    return s.output;
  }

  Params params_{Scalar(0), Scalar(0), Scalar(0), std::numeric_limits<Scalar>::infinity(),
                 -std::numeric_limits<Scalar>::infinity(), std::numeric_limits<Scalar>::infinity(),
                 Scalar(1), Scalar(1)};
  State state_{};
  Scalar integrator_before_ = Scalar(0);
  Scalar inverse_reduction_error_ = Scalar(0);  // 1 / integrator_reduction_error
  bool reduce_integration_ = false;
  bool saturated_high_ = false;  // previous_saturation: the last step ended saturated high
  bool saturated_low_ = false;
  Augmentation augmentation_{};
};

/// Three independent axes (x, y, z of a vector loop, or roll, pitch, yaw), each with its own
/// augmentation instance of the same type.
template <class Scalar, class Augmentation = NoAugmentation<Scalar>>
class AxisLoop3 {
 public:
  using Loop = AxisLoop<Scalar, Augmentation>;
  using Params = AxisLoopParams<Scalar>;
  using Vector = Eigen::Matrix<Scalar, 3, 1>;

  ConfigError configure(const std::array<Params, 3>& p) noexcept {
    // Validate all first so that a rejected set leaves every axis untouched.
    for (const auto& a : p)
      if (auto e = validate(a)) return e;
    for (std::size_t i = 0; i < axes_.size(); ++i) static_cast<void>(axes_[i].configure(p[i]));
    return config_ok();
  }

  void reset() noexcept {
    for (auto& a : axes_) a.reset();
  }

  Vector step(const Vector& setpoint, const Vector& measurement, const Vector& measured_derivative,
              const Vector& feedforward, bool landed) noexcept {
    Vector u;
    for (int i = 0; i < 3; ++i)
      u[i] = axes_[idx(i)].step(setpoint[i], measurement[i], measured_derivative[i], feedforward[i],
                                landed);
    return u;
  }

  Vector step_error(const Vector& error, const Vector& setpoint,
                    const Vector& measured_derivative, const Vector& feedforward,
                    bool landed) noexcept {
    Vector u;
    for (int i = 0; i < 3; ++i)
      u[i] = axes_[idx(i)].step_error(error[i], setpoint[i], measured_derivative[i],
                                      feedforward[i], landed);
    return u;
  }

  void report_applied(const Vector& applied) noexcept {
    for (int i = 0; i < 3; ++i) axes_[idx(i)].report_applied(applied[i]);
  }

  ConfigError set_alpha(Scalar alpha) noexcept {
    for (auto& a : axes_)
      if (auto e = a.set_alpha(alpha)) return e;
    return config_ok();
  }

  Loop& axis(int i) noexcept { return axes_[idx(i)]; }
  const Loop& axis(int i) const noexcept { return axes_[idx(i)]; }

  /// Any axis degraded at its last step (AxisLoop::degraded).
  bool degraded() const noexcept {
    return axes_[0].degraded() || axes_[1].degraded() || axes_[2].degraded();
  }
  /// Any axis handed a non-finite input at its last step (it output its trim).
  bool invalid() const noexcept {
    return !axes_[0].state().valid || !axes_[1].state().valid || !axes_[2].state().valid;
  }
  /// AxisLoop::hold_adaptation on every axis.
  void hold_adaptation(bool on) noexcept {
    for (auto& a : axes_) a.hold_adaptation(on);
  }

  Vector error() const noexcept { return gather([](const auto& s) { return s.error; }); }
  Vector fixed() const noexcept { return gather([](const auto& s) { return s.fixed; }); }
  Vector adaptive() const noexcept { return gather([](const auto& s) { return s.adaptive; }); }
  Vector output() const noexcept { return gather([](const auto& s) { return s.applied; }); }
  Vector integrator() const noexcept {
    return gather([](const auto& s) { return s.integrator; });
  }

 private:
  static constexpr std::size_t idx(int i) noexcept { return static_cast<std::size_t>(i); }
  template <class F>
  Vector gather(F f) const noexcept {
    Vector v;
    for (int i = 0; i < 3; ++i) v[i] = f(axes_[idx(i)].state());
    return v;
  }
  std::array<Loop, 3> axes_{};
};

}  // namespace rcac::control
