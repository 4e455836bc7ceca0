// The cascaded autopilot (paper Fig. 1-3; docs/quadcopter.md "Autopilot"):
//   TrajectorySetpoint -> G_r -> G_v -> thrust vector -> attitude setpoint -> G_q -> G_omega
//   -> mixer -> RotorCommand,
// four uses of the layer-2 loop block, each with its own Augmentation type (RCAC plugs in there)
// and its own alpha, each at its own rate.
//
// Scheduling: step() is called at step_rate_hz. Every loop runs on the ticks that are multiples
// of its decimation step_rate_hz / loop_rate_hz (an integer, checked) and holds its output in
// between; on a tick where several run, they run outer to inner so the inner loop sees the fresh
// setpoint. Defaults (PX4-like): step, rate and attitude loops 400 Hz, velocity and position
// loops 100 Hz.
#pragma once

#include <cmath>
#include <cstdint>

#include "rcac/control/axis_loop.hpp"
#include "rcac/control/supervisor.hpp"
#include "rcac/core/error.hpp"
#include "rcac/core/macros.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/autopilot/attitude_control.hpp"
#include "rcac/autopilot/mixer.hpp"
#include "rcac/autopilot/position_control.hpp"
#include "rcac/autopilot/rate_consistency.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

template <class Scalar>
struct AutopilotParams {
  Scalar step_rate_hz = Scalar(400);      ///< how often step() is called
  Scalar position_rate_hz = Scalar(100);  ///< G_r
  Scalar velocity_rate_hz = Scalar(100);  ///< G_v (+ thrust limits)
  Scalar attitude_rate_hz = Scalar(400);  ///< attitude setpoint + G_q
  Scalar rate_rate_hz = Scalar(400);      ///< G_omega + mixer
  /// Re-initialise every loop and augmentation when `landed` goes from true to false
  /// (docs/algorithm.md §9: RCAC restarts at every take-off).
  bool reset_on_takeoff = true;
  /// The cascade hold: while an inner loop distrusts its measurement (a non-finite sample made it
  /// hold its output, or its augmentation's plausibility gate rejected the sample), every loop
  /// outside it holds its adaptation, and for cascade_hold_s after. An outer loop acts only
  /// through the inner one; while that one ignores its command, the outer error grows whatever
  /// the outer loop does, and adapting on it learns a gain the loop does not have
  /// (docs/robustness.md). Only augmentations with hold(bool) are affected.
  bool cascade_hold = true;
  Scalar cascade_hold_s = Scalar(0.1);  ///< s, >= 0
  /// The supervisor of the adaptation (control/supervisor.hpp; off by default): on an alarm it
  /// restores every augmentation's theta and P saved before the fault, suspends adaptation and
  /// fades the adaptive share out (the fixed gains fly), and brings it back when the alarm has
  /// been clear for a while. Only augmentations that support it (RcacAugmentation) are affected.
  control::SupervisorParams<Scalar> supervisor{};
  /// The gyro's consistency with itself and with the attitude estimate (rate_consistency.hpp; off
  /// unless enabled): a source of the supervisor's alarm and, with `substitute`, the rate the rate
  /// loop flies a distrusted axis on. The alarm's other source: a loop (rate, attitude or
  /// velocity) handed a non-finite measurement for longer than degraded_alarm_s.
  RateConsistencyParams<Scalar> consistency{};
  Scalar degraded_alarm_s = Scalar(1);  ///< s, >= 0
  PositionControlParams<Scalar> position{};  ///< its *_dt are overwritten from the rates
  AttitudeControlParams<Scalar> attitude{};  ///< idem
  RotorGeometry<Scalar> geometry{};
};

/// One loop's view for the log (three axes).
template <class Scalar>
struct LoopLog {
  Vec3<Scalar> setpoint = Vec3<Scalar>::Zero();
  Vec3<Scalar> error = Vec3<Scalar>::Zero();
  Vec3<Scalar> fixed = Vec3<Scalar>::Zero();     ///< y_fixed (before alpha)
  Vec3<Scalar> adaptive = Vec3<Scalar>::Zero();  ///< u_adaptive
  Vec3<Scalar> output = Vec3<Scalar>::Zero();    ///< applied output (after all limits)
  Vec3<Scalar> integrator = Vec3<Scalar>::Zero();
};

/// Everything a flight log needs from one step.
template <class Scalar>
struct AutopilotLog {
  LoopLog<Scalar> position;  ///< setpoint p_sp (m), output v_sp (m/s)
  LoopLog<Scalar> velocity;  ///< setpoint v_sp (m/s), output a_sp (m/s^2)
  LoopLog<Scalar> attitude;  ///< setpoint 0 (error is e_q, rad), output omega_sp (rad/s)
  LoopLog<Scalar> rate;      ///< setpoint omega_sp (rad/s), output normalised moment
  Vec3<Scalar> thrust_vector = Vec3<Scalar>::Zero();  ///< world NED, normalised
  Quat<Scalar> attitude_setpoint = Quat<Scalar>::Identity();
  Scalar collective = Scalar(0);         ///< demanded, normalised
  Scalar collective_applied = Scalar(0); ///< after the mixer
  Vec3<Scalar> moment = Vec3<Scalar>::Zero();          ///< demanded, normalised
  Vec3<Scalar> moment_applied = Vec3<Scalar>::Zero();  ///< after the mixer, normalised
  Vec3<Scalar> moment_nm = Vec3<Scalar>::Zero();       ///< after the mixer, N m
  Vec3<Scalar> angular_acceleration = Vec3<Scalar>::Zero();  ///< filtered, rad/s^2 (rate D)
  Vec3<Scalar> rates_filtered = Vec3<Scalar>::Zero();  ///< the gyro G_omega saw, rad/s
  RotorCommand<Scalar> rotors = RotorCommand<Scalar>::Zero();
  bool mixer_saturated = false;
  bool landed = true;
  /// The supervisor: its state (0 nominal, 1 alarm, 2 recovering), the adaptive share w, the
  /// gyro consistency residual (rad/s) and suspect axes (bits 0..2).
  std::uint8_t supervisor_state = 0;
  Scalar adaptive_share = Scalar(1);
  Vec3<Scalar> rate_residual = Vec3<Scalar>::Zero();
  std::uint8_t rate_suspect = 0;
  /// Which loops ran on this tick: bit 0 position, 1 velocity, 2 attitude, 3 rate.
  std::uint8_t ran = 0;
};

template <class Scalar, class PositionAugmentation = control::NoAugmentation<Scalar>,
          class VelocityAugmentation = control::NoAugmentation<Scalar>,
          class AttitudeAugmentation = control::NoAugmentation<Scalar>,
          class RateAugmentation = control::NoAugmentation<Scalar>>
class Autopilot {
 public:
  using scalar_type = Scalar;
  using Params = AutopilotParams<Scalar>;
  using Log = AutopilotLog<Scalar>;
  using Position = PositionControl<Scalar, PositionAugmentation, VelocityAugmentation>;
  using Attitude = AttitudeControl<Scalar, AttitudeAugmentation, RateAugmentation>;

  ConfigError configure(const Params& p) noexcept {
    if (auto e = check_positive(p.step_rate_hz, "step_rate_hz")) return e;
    std::uint32_t dec[4] = {0, 0, 0, 0};
    const Scalar rates[4] = {p.position_rate_hz, p.velocity_rate_hz, p.attitude_rate_hz,
                             p.rate_rate_hz};
    const char* names[4] = {"position_rate_hz", "velocity_rate_hz", "attitude_rate_hz",
                            "rate_rate_hz"};
    for (int i = 0; i < 4; ++i) {
      const Scalar f = rates[i];
      if (auto e = check_positive(f, names[i])) return e;
      if (f > p.step_rate_hz)
        return config_error(ErrorCode::out_of_range, names[i], "must be <= step_rate_hz");
      const Scalar ratio = p.step_rate_hz / f;
      const Scalar n = std::round(ratio);
      if (std::abs(ratio - n) > Scalar(1e-4) * n)
        return config_error(ErrorCode::inconsistent, names[i],
                            "step_rate_hz must be an integer multiple of it");
      dec[i] = static_cast<std::uint32_t>(n);
    }
    Params q = p;
    // Each loop's dt is its own period, so its integral and its augmentation see real time.
    q.position.position_dt = Scalar(dec[0]) / p.step_rate_hz;
    q.position.velocity_dt = Scalar(dec[1]) / p.step_rate_hz;
    q.attitude.attitude_dt = Scalar(dec[2]) / p.step_rate_hz;
    q.attitude.rate_dt = Scalar(dec[3]) / p.step_rate_hz;
    if (!all_finite(p.cascade_hold_s))
      return config_error(ErrorCode::non_finite, "cascade_hold_s", "must be finite");
    if (!(p.cascade_hold_s >= Scalar(0)))
      return config_error(ErrorCode::negative, "cascade_hold_s", "must be >= 0");
    Mixer<Scalar> mixer;
    if (auto e = mixer.configure(p.geometry)) return e;
    const Scalar tick = Scalar(1) / p.step_rate_hz;
    control::AdaptationSupervisor<Scalar> supervisor;
    if (auto e = supervisor.configure(p.supervisor, tick)) return e;
    RateConsistency<Scalar> consistency;
    if (auto e = consistency.configure(p.consistency, tick)) return e;
    if (auto e = check_nonnegative(p.degraded_alarm_s, "degraded_alarm_s")) return e;
    if (auto e = Position::validate(q.position)) return e;
    if (auto e = Attitude::validate(q.attitude)) return e;
    // All checks passed: commit. The loops are re-configured in place so that their
    // augmentation objects, which the caller may already have set up, are kept.
    static_cast<void>(position_.configure(q.position));
    static_cast<void>(attitude_.configure(q.attitude));
    mixer_ = mixer;
    supervisor_ = supervisor;
    consistency_ = consistency;
    degraded_alarm_ticks_ =
        static_cast<std::uint32_t>(std::round(p.degraded_alarm_s * p.step_rate_hz));
    params_ = q;
    for (int i = 0; i < 4; ++i) decimation_[i] = dec[i];
    hold_ticks_ = static_cast<std::uint32_t>(std::round(q.cascade_hold_s * q.step_rate_hz));
    configured_ = true;
    reset();
    return config_ok();
  }

  /// Re-initialises every loop, augmentation, filter and the schedule (call at take-off).
  void reset() noexcept {
    position_.reset();
    attitude_.reset();
    tick_ = 0;
    velocity_sp_.setZero();
    thrust_ = Vec3<Scalar>(Scalar(0), Scalar(0), -params_.position.hover_thrust);
    attitude_sp_ = AttitudeSetpoint<Scalar>{};
    heading_yaw_ = Scalar(0);
    heading_ = Heading<Scalar>{};
    rate_sp_.setZero();
    mixed_ = MixerOutput<Scalar>{};
    moment_.setZero();
    // The loops' reset() released their augmentations' holds.
    for (int i = 0; i < 3; ++i) {
      hold_left_[i] = 0;
      held_[i] = false;
    }
    supervisor_.reset();
    consistency_.reset();
    degraded_ticks_ = 0;
  }

  /// One tick. Returns the rotor commands (normalised, in [0, 1]); `log` receives the details.
  /// Before configure() succeeds the rotors are idle.
  RotorCommand<Scalar> step(const Estimate<Scalar>& est, const TrajectorySetpoint<Scalar>& sp,
                            Log* log = nullptr) noexcept {
    if (!configured_) return RotorCommand<Scalar>::Zero();
    if (params_.reset_on_takeoff && was_landed_ && !est.landed) reset();
    was_landed_ = est.landed;
    const bool landed = est.landed;
    std::uint8_t ran = 0;
    if (tick_ % decimation_[0] == 0) {
      velocity_sp_ = position_.update_position(est, sp, landed);
      ran |= 1u;
    }
    if (tick_ % decimation_[1] == 0) {
      thrust_ = position_.update_velocity(est, velocity_sp_, sp.acceleration, landed);
      ran |= 2u;
    }
    if (tick_ % decimation_[2] == 0) {
      // The heading's cos and sin only when the yaw setpoint changes (a mission holds it for long
      // stretches); a NaN yaw keeps the last heading.
      if (sp.yaw < heading_yaw_ || sp.yaw > heading_yaw_) {
        heading_yaw_ = sp.yaw;
        heading_ = Heading<Scalar>::of(sp.yaw);
      }
      attitude_sp_ = attitude_from_thrust(thrust_, heading_);
      rate_sp_ = attitude_.update_attitude(est.attitude, attitude_sp_.attitude, sp.yaw_rate, landed);
      ran |= 4u;
    }
    if (params_.consistency.enabled && !landed) consistency_.update(est.rates, est.attitude);
    if (tick_ % decimation_[3] == 0) {
      // The gyro, or, for an axis the consistency check distrusts, the rate observed from the
      // attitude (RateConsistencyParams::substitute).
      moment_ = attitude_.update_rate(
          rate_sp_, consistency_.substituted() != 0 ? consistency_.substitute(est.rates) : est.rates,
          landed);
      mixed_ = mixer_.mix(attitude_sp_.collective, moment_);
      if (mixed_.saturated) attitude_.report_applied_moment(mixed_.moment);
      ran |= 8u;
    }
    if constexpr (kCanHold) {
      // Nothing to do in a healthy flight but to look at the loops' flags.
      if (params_.cascade_hold && !landed && cascade_pending())
        update_cascade_hold();
    }
    if constexpr (kCanSupervise) {
      if (params_.supervisor.enabled && !landed) supervise();
    }
    ++tick_;
    if (log != nullptr) fill_log(*log, sp, ran, landed);
    return mixed_.rotors;
  }

  Position& position_control() noexcept { return position_; }
  Attitude& attitude_control() noexcept { return attitude_; }
  const Position& position_control() const noexcept { return position_; }
  const Attitude& attitude_control() const noexcept { return attitude_; }
  // The four loops, for setting up and inspecting their augmentations (axis(i).augmentation()).
  typename Position::PositionLoop& position_loop() noexcept { return position_.position_loop(); }
  typename Position::VelocityLoop& velocity_loop() noexcept { return position_.velocity_loop(); }
  typename Attitude::AttitudeLoop& attitude_loop() noexcept { return attitude_.attitude_loop(); }
  typename Attitude::RateLoop& rate_loop() noexcept { return attitude_.rate_loop(); }
  const Mixer<Scalar>& mixer() const noexcept { return mixer_; }
  const control::AdaptationSupervisor<Scalar>& supervisor() const noexcept { return supervisor_; }
  const RateConsistency<Scalar>& consistency() const noexcept { return consistency_; }
  const Params& params() const noexcept { return params_; }
  /// Period of step(), s.
  Scalar step_period() const noexcept { return Scalar(1) / params_.step_rate_hz; }

 private:
  static constexpr bool kCanHold = control::detail::can_hold<PositionAugmentation>::value ||
                                   control::detail::can_hold<VelocityAugmentation>::value ||
                                   control::detail::can_hold<AttitudeAugmentation>::value;

  static constexpr bool kCanSupervise =
      control::detail::can_supervise<PositionAugmentation>::value ||
      control::detail::can_supervise<VelocityAugmentation>::value ||
      control::detail::can_supervise<AttitudeAugmentation>::value ||
      control::detail::can_supervise<RateAugmentation>::value;

  // The supervisor's alarm from this tick's consistency check and the loops' flags, its action.
  void supervise() noexcept {
    const bool inconsistent = consistency_.suspect() != 0;
    // Not the gate's rejections: it handles outliers itself, and a real rate beyond its bound
    // (a vehicle spinning up in yaw after a rotor failure) must not hand the vehicle to the
    // fixed gains.
    const bool degraded = attitude_.rate_loop().invalid() || attitude_.attitude_loop().invalid() ||
                          position_.velocity_loop().invalid();
    degraded_ticks_ = degraded ? degraded_ticks_ + 1 : 0;
    const bool alarm = inconsistent || degraded_ticks_ > degraded_alarm_ticks_;
    const control::SupervisorAction a = supervisor_.update(alarm);
    if (a.checkpoint || a.restore || a.resume || a.share_changed) apply(a);
  }
  RCAC_NOINLINE void apply(const control::SupervisorAction& a) noexcept {
    const Scalar w = supervisor_.share();
    const auto act = [&](auto& aug) {
      if (a.checkpoint) aug.checkpoint();
      if (a.restore) {
        static_cast<void>(aug.restore_checkpoint());
        aug.suspend(true);
      }
      if (a.resume) aug.suspend(false);
      if (a.share_changed) aug.set_share(w);
    };
    for (int i = 0; i < 3; ++i) {
      if constexpr (control::detail::can_supervise<PositionAugmentation>::value)
        act(position_.position_loop().axis(i).augmentation());
      if constexpr (control::detail::can_supervise<VelocityAugmentation>::value)
        act(position_.velocity_loop().axis(i).augmentation());
      if constexpr (control::detail::can_supervise<AttitudeAugmentation>::value)
        act(attitude_.attitude_loop().axis(i).augmentation());
      if constexpr (control::detail::can_supervise<RateAugmentation>::value)
        act(attitude_.rate_loop().axis(i).augmentation());
    }
  }

  // A loop is degraded, or a hold is still on.
  bool cascade_pending() const noexcept {
    return (held_[0] || held_[1] || held_[2]) || attitude_.rate_loop().degraded() ||
           attitude_.attitude_loop().degraded() || position_.velocity_loop().degraded();
  }

  // The cascade hold, level 0 G_q, 1 G_v, 2 G_r: a level holds while a loop inside it is degraded
  // (at its last step) and for hold_ticks_ ticks after.
  RCAC_COLD void update_cascade_hold() noexcept {
    const bool rate_bad = attitude_.rate_loop().degraded();
    const bool attitude_bad = rate_bad || attitude_.attitude_loop().degraded();
    const bool velocity_bad = attitude_bad || position_.velocity_loop().degraded();
    hold_level(0, rate_bad, attitude_.attitude_loop());
    hold_level(1, attitude_bad, position_.velocity_loop());
    hold_level(2, velocity_bad, position_.position_loop());
  }
  template <class L>
  void hold_level(int i, bool bad, L& loop) noexcept {
    std::uint32_t& left = hold_left_[i];
    if (bad)
      left = hold_ticks_ + 1;
    else if (left > 0)
      --left;
    const bool on = left > 0;
    if (on != held_[i]) {
      held_[i] = on;
      loop.hold_adaptation(on);
    }
  }

  template <class L>
  static void fill_loop(LoopLog<Scalar>& out, const L& loop) noexcept {
    out.error = loop.error();
    out.fixed = loop.fixed();
    out.adaptive = loop.adaptive();
    out.output = loop.output();
    out.integrator = loop.integrator();
  }

  void fill_log(Log& log, const TrajectorySetpoint<Scalar>& sp, std::uint8_t ran,
                bool landed) const noexcept {
    fill_loop(log.position, position_.position_loop());
    fill_loop(log.velocity, position_.velocity_loop());
    fill_loop(log.attitude, attitude_.attitude_loop());
    fill_loop(log.rate, attitude_.rate_loop());
    log.position.setpoint = sp.position;
    log.velocity.setpoint = velocity_sp_;
    log.attitude.setpoint.setZero();
    log.rate.setpoint = rate_sp_;
    log.thrust_vector = thrust_;
    log.attitude_setpoint = attitude_sp_.attitude;
    log.collective = attitude_sp_.collective;
    log.collective_applied = mixed_.collective;
    log.moment = moment_;
    log.moment_applied = mixed_.moment;
    log.moment_nm = mixed_.moment.cwiseProduct(mixer_.max_moment());
    log.angular_acceleration = attitude_.angular_acceleration();
    log.rates_filtered = attitude_.filtered_rates();
    log.rotors = mixed_.rotors;
    log.mixer_saturated = mixed_.saturated;
    log.landed = landed;
    log.supervisor_state = static_cast<std::uint8_t>(supervisor_.state());
    log.adaptive_share = supervisor_.share();
    log.rate_residual = consistency_.residual();
    log.rate_suspect = consistency_.suspect();
    log.ran = ran;
  }

  Params params_{};
  Position position_{};
  Attitude attitude_{};
  Mixer<Scalar> mixer_{};
  std::uint32_t decimation_[4] = {1, 1, 1, 1};
  std::uint32_t tick_ = 0;
  bool configured_ = false;
  bool was_landed_ = true;
  control::AdaptationSupervisor<Scalar> supervisor_{};
  RateConsistency<Scalar> consistency_{};
  std::uint32_t degraded_alarm_ticks_ = 400;  // degraded_alarm_s in ticks
  std::uint32_t degraded_ticks_ = 0;         // consecutive ticks with a loop degraded
  std::uint32_t hold_ticks_ = 0;               // cascade_hold_s in ticks
  std::uint32_t hold_left_[3] = {0, 0, 0};     // per level: ticks the hold still lasts
  bool held_[3] = {false, false, false};       // per level: the hold is on
  Vec3<Scalar> velocity_sp_ = Vec3<Scalar>::Zero();
  Vec3<Scalar> thrust_ = Vec3<Scalar>::Zero();
  AttitudeSetpoint<Scalar> attitude_sp_{};
  Scalar heading_yaw_ = Scalar(0);  // the yaw setpoint heading_ was computed for
  Heading<Scalar> heading_{};
  Vec3<Scalar> rate_sp_ = Vec3<Scalar>::Zero();
  Vec3<Scalar> moment_ = Vec3<Scalar>::Zero();
  MixerOutput<Scalar> mixed_{};
};

}  // namespace rcac::vehicle
