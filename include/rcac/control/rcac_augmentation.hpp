// Layer 2: the RCAC augmentation of one loop axis (docs/algorithm.md §1–§6; the paper's
// "adaptive G_r / G_v / G_q / G_omega"), to plug into the Augmentation slot of AxisLoop.
//
// A pipeline of five stages, each with its own Params and validate(), built only from the core:
//
//     plausibility gate   PlausibilityGate (below; Params::gate)         e_k, or the last plausible e
//     error map           ErrorMap (below): the run-time deadzone N (Deadzone; Params::deadzone,
//                         deadzone_in_cost, deadzone_in_regressor) and normalisation g
//                         (Normalization; Params::normalization)
//     regressor           PidRegressor (Params::regressor)
//     updater             Rcac (Params::updater)
//     protections         DriftProtections (core/protection.hpp; Params::protection)
//
// Per step, with e_k = setpoint - measurement the loop's raw error (after the gate):
//
//     e'_k  = N(e_k)            if the deadzone is placed in the regressor, else e_k
//     phi_k = regressor(e'_k [, r_k])
//     z_k   = g(N(e_k))         (deadzone in the cost; else g(e_k)); g: normalisation
//     u_k   = Rcac.step(z_k, phi_k, v_{k-1})           the adaptive term, u_k = phi_k theta_k
//     u_k   = phi_k theta_k with theta_k protected      (only when a protection is switched on)
//
// Which control enters the retrospective cost: the paper's loop output is alpha y_fixed + u_rcac,
// and docs/algorithm.md §1 wants the control "actually applied". From the adaptive controller's
// view the fixed-gain loop is part of the plant, so v_{k-1} is the *adaptive share* of what was
// applied at k-1: u_{k-1} itself when nothing clipped, and (applied - alpha y_fixed - ff) when
// this loop's limits or a later limiter (mixer, thrust limits, speed limit) cut the output (the
// fixed part keeps priority). AxisLoop computes that share (AxisLoopState::adaptive_applied) and
// hands it over through step_adaptive() below (the augmentation declares takes_adaptive_share).
//
// Index convention: phi_k is built from the current error and u_k is applied at once, so the
// response of z to u is delayed by one extra sample and the flown filter is N = (0, N) with
// NF = 2 (docs/algorithm.md §2). The filter lives in Params::updater.filter.
//
// With `enabled == false` step_adaptive() returns exactly 0 and touches nothing, so the loop is the
// fixed-gain loop bit for bit (the same arithmetic as NoAugmentation).
//
// Plausibility gate (Params::gate, off by default). A sensor outlier is a sample the loop's
// measurement y_k = r_k - e_k cannot physically take: beyond a magnitude bound, or changed by more
// than a slew bound times dt since the previous sample (a rigid body's rate cannot jump), or not
// finite. One such sample (a single 20 rad/s gyro sample) in φ_k is enough for the least-squares
// update to refit θ to it and flip the sign of the loop's gain. On an implausible sample the gate
//   * feeds the regressor and the cost the last plausible error instead (so neither the
//     integrator nor the filtered regressor history carry the outlier, and u_k = φθ does not
//     amplify it), and
//   * freezes adaptation (Rcac::freeze) for that sample and the next `hold` samples (a burst of
//     outliers keeps it frozen; the fixed-gain part of the loop still sees the raw sample).
// The fixed-gain part and θ's use are untouched; gated() counts the implausible samples.
//
// Supervision from outside (the autopilot's AdaptationSupervisor, control/supervisor.hpp): the
// adaptive share can be scaled by w in [0, 1] (set_share: u_k = w phi_k theta_k, so w = 0 is the
// fixed-gain loop and a ramp of w is a smooth return to theta0 = 0 or away from it; the loop hands
// back w u as the share applied, so the retrospective cost stays consistent), adaptation can be
// suspended independently of the gate and of the cascade hold (suspend), and theta and P can be
// saved and restored: checkpoint() shifts the newer of two saved states into the older slot and
// saves the current one; restore_checkpoint() puts the older one back through Rcac::adjust (so the
// restored state passes the same finiteness and definiteness test as any step). With w = 1 and no
// checkpoint taken the step is the unsupervised one bit for bit (1 * u == u).
//
// Drift protections (core/protection.hpp, DriftProtections: the core's one composition of
// protections, ProtectionChain), each switched on at run time in Params::protection and all off by
// default: sigma-modification (Leakage), e-modification (EModification, driven by z_k
// as it entered the cost, so after the deadzone and the normalisation), box projection of theta
// (BoxProjection) and a covariance bound (CovarianceBound). After every step that updated, the
// ones switched on are applied in that order (the projection after the two leaks, so the gains
// flown satisfy the box; the covariance bound acts on P only), each through Rcac::adjust() (one
// that would leave a non-finite theta or an indefinite P is dropped and counted), and u_k is
// recomputed as phi_k theta_k with the protected theta. They compose with any deadzone. With all
// off the step is the unprotected one bit for bit, and costs one test of a flag set at configure.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "rcac/core/deadzone.hpp"
#include "rcac/core/noise_floor.hpp"
#include "rcac/core/error.hpp"
#include "rcac/core/macros.hpp"
#include "rcac/core/normalization.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/core/protection.hpp"
#include "rcac/core/regressor.hpp"
#include "rcac/core/updater.hpp"

namespace rcac::control {

/// Stage 1, the plausibility gate (see the header comment of this file): on an implausible
/// measurement y_k = r_k - e_k it hands on the last plausible error instead of e_k and holds itself
/// frozen for that sample and the next `hold` samples.
template <class Scalar>
class PlausibilityGate {
 public:
  /// A bound of 0 is not tested.
  struct Params {
    bool enabled = false;
    Scalar max_measurement = Scalar(0);  ///< |y_k| above it is implausible (units of y), >= 0
    Scalar max_slew = Scalar(0);         ///< |y_k - y_{k-1}| / dt above it is implausible, >= 0
    int hold = 0;                        ///< samples kept frozen after the last implausible one
  };

  /// Bounds finite and >= 0, hold >= 0; a gate switched off is not checked. The error names the
  /// parameter "gate.<field>".
  static ConfigError validate(const Params& g) noexcept {
    if (!g.enabled) return config_ok();
    if (!all_finite(g.max_measurement))
      return config_error(ErrorCode::non_finite, "gate.max_measurement", "must be finite");
    if (!(g.max_measurement >= Scalar(0)))
      return config_error(ErrorCode::negative, "gate.max_measurement", "must be >= 0");
    if (!all_finite(g.max_slew))
      return config_error(ErrorCode::non_finite, "gate.max_slew", "must be finite");
    if (!(g.max_slew >= Scalar(0)))
      return config_error(ErrorCode::negative, "gate.max_slew", "must be >= 0");
    if (g.hold < 0) return config_error(ErrorCode::negative, "gate.hold", "must be >= 0");
    return config_ok();
  }

  /// validate(), then the gate takes p and dt (the loop's period, s: the slew bound's time base)
  /// and resets; on error nothing changes.
  ConfigError configure(const Params& p, Scalar dt) noexcept {
    if (auto e = validate(p)) return e;
    params_ = p;
    dt_ = dt;
    reset();
    return config_ok();
  }

  /// No previous measurement, not frozen, nothing counted.
  void reset() noexcept {
    frozen_ = false;
    hold_left_ = 0;
    have_previous_ = false;
    previous_ = Scalar(0);
    plausible_error_ = Scalar(0);
    gated_ = 0;
  }

  /// The error the stages after the gate use this step: `error`, or the last plausible one when the
  /// measurement setpoint - error is implausible. The gate's freeze is one of several reasons to
  /// freeze the owner's updater: frozen_by_any() tells whether any reason (frozen() included)
  /// holds, and sync_freeze() is called when the gate's change of frozen() changes that.
  template <class FrozenByAny, class SyncFreeze>
  Scalar operator()(Scalar error, Scalar setpoint, FrozenByAny&& frozen_by_any,
                    SyncFreeze&& sync_freeze) noexcept {
    const Params& g = params_;
    const Scalar y = setpoint - error;
    const bool finite = all_finite(y);
    const bool big = g.max_measurement > Scalar(0) && !(std::abs(y) <= g.max_measurement);
    const bool jump = g.max_slew > Scalar(0) && have_previous_ &&
                      !(std::abs(y - previous_) <= g.max_slew * dt_);
    if (finite) {
      previous_ = y;
      have_previous_ = true;
    }
    if (!finite || big || jump) {
      ++gated_;
      hold_left_ = g.hold;
      const bool was_frozen = frozen_by_any();
      frozen_ = true;
      if (!was_frozen) sync_freeze();
      return plausible_error_;
    }
    plausible_error_ = error;
    if (hold_left_ > 0) {
      --hold_left_;
    } else if (frozen_) {
      frozen_ = false;
      if (!frozen_by_any()) sync_freeze();
    }
    return error;
  }

  const Params& params() const noexcept { return params_; }
  /// True while the gate holds adaptation frozen.
  bool frozen() const noexcept { return frozen_; }
  /// Samples found implausible since the last reset().
  long gated() const noexcept { return gated_; }

 private:
  Params params_{};
  Scalar dt_ = Scalar(0);
  bool frozen_ = false;
  bool have_previous_ = false;
  int hold_left_ = 0;
  Scalar previous_ = Scalar(0);         // y_{k-1}, the last finite measurement
  Scalar plausible_error_ = Scalar(0);  // the last error that passed
  long gated_ = 0;
};

/// Stage 2, the error map: the deadzone N and the normalisation g, giving the error the regressor
/// is built from (N(e) or e) and the performance variable of the cost (g(N(e)) or g(e)).
template <class Scalar>
class ErrorMap {
 public:
  struct Params {
    typename Deadzone<Scalar>::Params deadzone{};  ///< none / N1 (hard) / N2 (cubic) / N3 (smooth)
    bool deadzone_in_cost = true;                  ///< z_k = g(N(e_k)) (docs/algorithm.md §6.1)
    bool deadzone_in_regressor = true;             ///< phi_k from N(e_k) (Hammerstein)
    typename Normalization<Scalar>::Params normalization{};  ///< g, in the cost only
  };
  /// The two errors of one step.
  struct Mapped {
    Scalar regressor;  ///< what the regressor is built from
    Scalar cost;       ///< z_k
  };

  /// The deadzone's and the normalisation's checks (their parameter names, e.g. "s1", "mu").
  static ConfigError validate(const Params& p) noexcept {
    ErrorMap m;
    return m.configure(p);
  }
  /// validate(), then p is taken; on error nothing changes.
  ConfigError configure(const Params& p) noexcept {
    Deadzone<Scalar> deadzone;
    Normalization<Scalar> normalization;
    if (auto e = deadzone.configure(p.deadzone)) return e;
    if (auto e = normalization.configure(p.normalization)) return e;
    deadzone_ = deadzone;
    deadzone_params_ = p.deadzone;
    normalization_ = normalization;
    in_cost_ = p.deadzone_in_cost;
    in_regressor_ = p.deadzone_in_regressor;
    return config_ok();
  }

  /// Sets the deadzone's width s, its zero band's half-width (N1: s; N2: s1; N3: s1, with s2
  /// moved along so that s2 - s1 is kept); no deadzone: nothing to set. A width the deadzone
  /// refuses changes nothing (its error names the field).
  ConfigError set_width(Scalar s) noexcept {
    typename Deadzone<Scalar>::Params p = deadzone_params_;
    switch (p.kind) {
      case DeadzoneKind::hard: p.hard.s = s; break;
      case DeadzoneKind::cubic: p.cubic.s1 = s; break;
      case DeadzoneKind::smooth:
        p.smooth.s2 = s + (p.smooth.s2 - p.smooth.s1);
        p.smooth.s1 = s;
        break;
      default: return config_ok();
    }
    Deadzone<Scalar> d = deadzone_;
    if (auto e = d.configure(p)) return e;
    deadzone_ = d;
    deadzone_params_ = p;
    return config_ok();
  }
  /// The deadzone's parameters now (after set_width()).
  const typename Deadzone<Scalar>::Params& deadzone_params() const noexcept { return deadzone_params_; }

  // Inlined into the step as the deadzone and normalisation calls it is made of would be: the
  // loops of one autopilot share it, and out of line it costs a call per loop step.
  RCAC_ALWAYS_INLINE Mapped operator()(Scalar error) const noexcept {
    const Scalar dz = deadzone_(error);
    return {in_regressor_ ? dz : error, normalization_(in_cost_ ? dz : error)};
  }

 private:
  Deadzone<Scalar> deadzone_{};
  typename Deadzone<Scalar>::Params deadzone_params_{};
  Normalization<Scalar> normalization_{};
  bool in_cost_ = true;
  bool in_regressor_ = true;
};

/// The augmentation. K, the updater's kernel, is a template argument (defaulted as Rcac's) so that
/// the augmentation's type, like the updater's, names the kernel its layout depends on: translation
/// units built with different SIMD flags name different types rather than one type with two layouts
/// (updater_types.hpp, default_kernel()).
template <class Scalar, RegressorKind Kind, int NF = 2, bool Feedforward = false,
          Kernel K = default_kernel<Scalar, PidRegressor<Scalar, Kind, Feedforward>::size>()>
class RcacAugmentation {
 public:
  using Regressor = PidRegressor<Scalar, Kind, Feedforward>;
  static constexpr int n_theta = Regressor::size;
  static constexpr int n_filter = NF;
  using Updater = Rcac<Scalar, n_theta, NF, K>;
  using Vector = typename Updater::Vector;
  using scalar_type = Scalar;
  using Gate = PlausibilityGate<Scalar>;
  using Protections = DriftProtections<Scalar, n_theta>;

  /// The capabilities AxisLoop, the autopilot and its supervisor use (axis_loop.hpp,
  /// supervisor.hpp): step_adaptive(), hold(), gate_frozen(), and checkpoint(),
  /// restore_checkpoint(), suspend(), set_share().
  static constexpr bool takes_adaptive_share = true;
  static constexpr bool holds_adaptation = true;
  static constexpr bool has_gate = true;
  static constexpr bool supervisable = true;

  /// The plausibility gate's Params (see the header comment). A bound of 0 is not tested.
  using GateParams = typename Gate::Params;
  /// The drift protections, each off unless its switch is set (then its Params are validated).
  using ProtectionParams = typename Protections::Params;

  /// Every stage's parameters, flat as the configuration files hold them.
  struct Params {
    bool enabled = true;                              ///< false: u = 0, the fixed-gain loop
    typename Updater::Config updater{};               ///< P0, theta0, R_z, R_u, lambda, N_i
    typename Regressor::Params regressor{};           ///< dt (the loop's period), integrator limit
    typename Deadzone<Scalar>::Params deadzone{};     ///< none / N1 (hard) / N2 (cubic) / N3 (smooth)
    bool deadzone_in_cost = true;                     ///< z_k = g(N(e_k)) (docs/algorithm.md §6.1)
    bool deadzone_in_regressor = true;                ///< phi_k from N(e_k) (Hammerstein)
    typename Normalization<Scalar>::Params normalization{};  ///< g, in the cost only
    GateParams gate{};                                ///< plausibility gate (off)
    ProtectionParams protection{};                    ///< drift protections (all off)

    /// The error map's part of these.
    typename ErrorMap<Scalar>::Params error_map() const noexcept {
      return {deadzone, deadzone_in_cost, deadzone_in_regressor, normalization};
    }
  };

  /// Every stage's checks, in the order updater, regressor, error map, gate, protections (the
  /// first error is returned): the error names the
  /// rejected parameter as the stage calls it (e.g. "filter", "p0", "dt", "s1", "mu",
  /// "gate.max_slew"), a protection's as "protection.<switch>.<parameter>" (e.g.
  /// "protection.sigma_mod.sigma", "protection.projection.upper"). Only the protections switched
  /// on are validated.
  static ConfigError validate(const Params& p) noexcept {
    RcacAugmentation a;
    return a.configure(p);
  }

  /// validate(), then every stage configured; on error nothing changes. Resets the state.
  ConfigError configure(const Params& p) noexcept {
    Updater updater;
    Regressor regressor;
    ErrorMap<Scalar> error_map;
    Gate gate;
    Protections protections;
    if (auto e = updater.configure(p.updater)) return e;
    if (auto e = regressor.configure(p.regressor)) return e;
    if (auto e = error_map.configure(p.error_map())) return e;
    if (auto e = gate.configure(p.gate, p.regressor.dt)) return e;
    if (auto e = protections.configure(p.protection)) return e;
    params_ = p;
    updater_ = updater;
    regressor_ = regressor;
    error_map_ = error_map;
    gate_ = gate;
    protections_ = protections;
    rejected_ = 0;
    auto_width_ = false;
    reset();
    return config_ok();
  }

  /// The deadzone's width from the error's noise floor while flying (NoiseFloor, off until this
  /// is called with on; configure() switches it off): at every step the estimator takes the
  /// error e_k (after the gate) and the set-point r_k, and the deadzone's width follows its
  /// width() (ErrorMap::set_width). p.initial_width is the width until the estimate is ready,
  /// and again after reset() (take-off). A rejected p changes nothing.
  ConfigError configure_auto_width(bool on, const NoiseFloorParams<Scalar>& p) noexcept {
    NoiseFloor<Scalar> nf;
    if (auto e = nf.configure(p)) return e;
    if (on) {
      ErrorMap<Scalar> m = error_map_;
      if (auto e = m.set_width(p.initial_width)) return e;
    }
    noise_floor_ = nf;
    auto_width_ = on;
    if (on) static_cast<void>(error_map_.set_width(p.initial_width));
    return config_ok();
  }
  /// The noise-floor estimator that sets the width (configure_auto_width()).
  const NoiseFloor<Scalar>& noise_floor() const noexcept { return noise_floor_; }
  /// The deadzone's parameters now (its width moves with configure_auto_width()).
  const typename Deadzone<Scalar>::Params& deadzone_params() const noexcept {
    return error_map_.deadzone_params();
  }

  /// Take-off: P = P0, theta = theta0, histories and regressor state cleared.
  void reset() noexcept {
    updater_.reset();
    regressor_.reset();
    if (auto_width_) {
      noise_floor_.reset();
      static_cast<void>(error_map_.set_width(noise_floor_.width()));
    }
    output_ = Scalar(0);
    z_ = Scalar(0);
    status_ = StepStatus::not_configured;
    const bool was_frozen = frozen_by_any();
    gate_.reset();
    held_ = false;
    suspended_ = false;
    if (was_frozen) sync_freeze();
    share_ = Scalar(1);
    for (auto& c : saved_) {
      c.theta = updater_.theta();
      c.P = updater_.covariance();
    }
  }

  /// One step: error = e_k, setpoint = r_k (the gate's measurement r_k - e_k, and the feedforward
  /// regressor entry), adaptive_applied_prev = v_{k-1}, the adaptive share of the control applied
  /// at k-1 (see the header comment). Returns u_k.
  Scalar step_adaptive(Scalar error, Scalar setpoint, Scalar adaptive_applied_prev) noexcept {
    // Before a successful configure() the regressor must not advance either, so not only the
    // updater's own not_configured answer is needed here.
    if (!params_.enabled || !updater_.configured()) return Scalar(0);
    // 1. Plausibility gate; the updater's freeze follows it.
    if (params_.gate.enabled)
      error = gate_(
          error, setpoint, [this] { return frozen_by_any(); }, [this] { sync_freeze(); });
    // 2. Error map: deadzone (its width from the noise floor, when that is on) and normalisation.
    if (!RCAC_LIKELY(!auto_width_)) update_width(error, setpoint);
    const typename ErrorMap<Scalar>::Mapped mapped = error_map_(error);
    z_ = mapped.cost;
    // 3. Regressor.
    typename Regressor::Row phi;
    if constexpr (Feedforward) {
      phi = regressor_.step(mapped.regressor, setpoint);
    } else {
      phi = regressor_.step(mapped.regressor);
    }
    // 4. Updater.
    const StepResult<Scalar> r = updater_.step(z_, phi, adaptive_applied_prev);
    status_ = r.status;
    // 5. Protections (off the flown path unless one is switched on).
    const Scalar u = RCAC_LIKELY(!protections_.any()) ? r.u : protect(r, phi);
    output_ = all_finite(u) ? share_ * u : Scalar(0);
    return output_;
  }

  Vector theta() const noexcept { return updater_.theta(); }
  /// u_k of the last step (0 while disabled or after reset).
  Scalar output() const noexcept { return output_; }
  /// z_k that entered the cost at the last step (after deadzone and normalisation).
  Scalar performance() const noexcept { return z_; }
  StepStatus status() const noexcept { return status_; }
  bool enabled() const noexcept { return params_.enabled; }
  const Params& params() const noexcept { return params_; }
  const Updater& updater() const noexcept { return updater_; }
  Updater& updater() noexcept { return updater_; }
  const Regressor& regressor() const noexcept { return regressor_; }
  /// Samples the gate found implausible since the last reset().
  long gated() const noexcept { return gate_.gated(); }
  /// True while the gate holds adaptation frozen.
  bool gate_frozen() const noexcept { return gate_.frozen(); }

  /// Holds adaptation (Rcac::freeze) from outside, independently of the gate: adaptation resumes
  /// when neither holds it. The autopilot holds an outer loop's adaptation while an inner loop
  /// distrusts its measurement (AutopilotParams::cascade_hold). reset() releases it.
  void hold(bool on) noexcept {
    held_ = on;
    sync_freeze();
  }
  bool held() const noexcept { return held_; }

  /// Suspends adaptation for the supervisor, independently of the gate and of hold(); reset()
  /// releases it.
  void suspend(bool on) noexcept {
    suspended_ = on;
    sync_freeze();
  }
  bool suspended() const noexcept { return suspended_; }

  /// Scale w of the adaptive share, clamped to [0, 1] (NaN: ignored). reset() sets 1.
  void set_share(Scalar w) noexcept {
    if (std::isnan(w)) return;
    share_ = w < Scalar(0) ? Scalar(0) : (w > Scalar(1) ? Scalar(1) : w);
  }
  Scalar share() const noexcept { return share_; }

  /// Saves theta and P (the newer saved state moves to the older slot). reset() fills both slots
  /// with theta0, P0.
  void checkpoint() noexcept {
    saved_[0] = saved_[1];
    saved_[1].theta = updater_.theta();
    saved_[1].P = updater_.covariance();
  }
  /// Restores the older saved theta and P (both slots then hold it). Returns false, changing
  /// nothing, when Rcac::adjust refuses it (not configured, or the state does not pass its test).
  bool restore_checkpoint() noexcept {
    const Saved old = saved_[0];
    const bool ok = updater_.adjust([&](Vector& theta, typename Updater::Matrix& P) {
      theta = old.theta;
      P = old.P;
    });
    if (ok) saved_[1] = old;
    return ok;
  }
  /// The older saved theta (the one restore_checkpoint() would restore).
  const Vector& checkpoint_theta() const noexcept { return saved_[0].theta; }

  /// PlausibilityGate::validate().
  static ConfigError validate_gate(const GateParams& g) noexcept { return Gate::validate(g); }

  /// Protection applications Rcac::adjust() refused since configure() (each left theta, P as
  /// they were).
  long protections_rejected() const noexcept { return rejected_; }

 private:
  // Off the flown path (all protections off): the protections after an updating step, and u_k
  // recomputed with the protected theta (ProtectionChain::apply()).
  RCAC_COLD Scalar protect(const StepResult<Scalar>& r, const typename Regressor::Row& phi) noexcept {
    StepResult<Scalar> result = r;
    rejected_ += protections_.apply(updater_, result, z_, phi);
    return result.u;
  }

  // The noise floor's step; the deadzone is re-configured only when the width moved (once per
  // block of the estimator at most). Out of line: off, the flown step keeps one test.
  RCAC_COLD void update_width(Scalar error, Scalar setpoint) noexcept {
    const Scalar w_before = noise_floor_.width();
    const Scalar w = noise_floor_.update(error, setpoint);
    if (w < w_before || w > w_before) static_cast<void>(error_map_.set_width(w));
  }

  // Adaptation is frozen while any of the three reasons holds: the gate, hold() (the cascade hold)
  // and suspend() (the supervisor); the updater's freeze follows them from this one place.
  bool frozen_by_any() const noexcept { return gate_.frozen() || held_ || suspended_; }
  void sync_freeze() noexcept { updater_.freeze(frozen_by_any()); }

  Params params_{};
  // The stages (the gate last: its state is only read while it is switched on).
  Updater updater_{};
  Regressor regressor_{};
  ErrorMap<Scalar> error_map_{};
  Protections protections_{};
  long rejected_ = 0;
  Scalar output_ = Scalar(0);
  Scalar z_ = Scalar(0);
  StepStatus status_ = StepStatus::not_configured;
  // Supervision (set_share, suspend, checkpoints) and the cascade hold.
  struct Saved {
    Vector theta = Vector::Zero();
    typename Updater::Matrix P = Updater::Matrix::Zero();
  };
  Scalar share_ = Scalar(1);
  bool suspended_ = false;
  Saved saved_[2]{};
  Gate gate_{};
  bool held_ = false;  // hold() from outside
  NoiseFloor<Scalar> noise_floor_{};
  bool auto_width_ = false;  // configure_auto_width(true, ...)
};

}  // namespace rcac::control
