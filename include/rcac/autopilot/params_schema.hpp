// The descriptions of the autopilot layer's Params structs (the conventions of
// core/params_schema.hpp). AdaptiveParams, the twelve augmentations of the adaptive autopilot, is
// described as loops of axes: "position.x" ... "rate.yaw", each an augmentation
// (control/params_schema.hpp), so that a rejected field is named
// "rate.pitch.protection.sigma_mod.sigma". AutopilotParams and the structs it holds
// (PositionControlParams, AttitudeControlParams, RateConsistencyParams, RotorGeometry) are
// described by their member names.
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>

#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/control/params_schema.hpp"
#include "rcac/core/params_schema.hpp"

namespace rcac::vehicle {

/// The axis names of a loop: x, y, z for position and velocity, roll, pitch, yaw for attitude and
/// rate.
inline constexpr const char* kLinearAxisNames[3] = {"x", "y", "z"};
inline constexpr const char* kAngularAxisNames[3] = {"roll", "pitch", "yaw"};

/// The loops of AdaptiveParams in their order, with their axis names.
struct AdaptiveLoopName {
  const char* name;
  const char* const* axes;
};
inline constexpr AdaptiveLoopName kAdaptiveLoops[4] = {
    {"position", kLinearAxisNames}, {"velocity", kLinearAxisNames},
    {"attitude", kAngularAxisNames}, {"rate", kAngularAxisNames}};

namespace detail {
template <class P>
struct is_adaptive_params : std::false_type {};
template <class S>
struct is_adaptive_params<AdaptiveParams<S>> : std::true_type {};
template <class P>
struct is_autopilot_params : std::false_type {};
template <class S>
struct is_autopilot_params<AutopilotParams<S>> : std::true_type {};
template <class P>
struct is_position_control_params : std::false_type {};
template <class S>
struct is_position_control_params<PositionControlParams<S>> : std::true_type {};
template <class P>
struct is_attitude_control_params : std::false_type {};
template <class S>
struct is_attitude_control_params<AttitudeControlParams<S>> : std::true_type {};
template <class P>
struct is_rate_consistency_params : std::false_type {};
template <class S>
struct is_rate_consistency_params<RateConsistencyParams<S>> : std::true_type {};
template <class P>
struct is_rotor_geometry : std::false_type {};
template <class S>
struct is_rotor_geometry<RotorGeometry<S>> : std::true_type {};
template <template <class> class Trait, class P>
using if_t = std::enable_if_t<Trait<std::remove_const_t<P>>::value, int>;

template <class V, class Axes>
constexpr void describe_loop(V& v, const AdaptiveLoopName& loop, Axes& axes) {
  schema::group(v, loop.name, [&] {
    for (std::size_t i = 0; i < 3; ++i) schema::nested(v, loop.axes[i], axes[i]);
  });
}
}  // namespace detail

/// The augmentations of the adaptive autopilot (AdaptiveParams): position, velocity, attitude,
/// rate, each of three axes.
template <class V, class P, std::enable_if_t<detail::is_adaptive_params<std::remove_const_t<P>>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  detail::describe_loop(v, kAdaptiveLoops[0], p.position);
  detail::describe_loop(v, kAdaptiveLoops[1], p.velocity);
  detail::describe_loop(v, kAdaptiveLoops[2], p.attitude);
  detail::describe_loop(v, kAdaptiveLoops[3], p.rate);
}

/// The cascade's fixed-gain position and velocity loops (PositionControlParams).
template <class V, class P, detail::if_t<detail::is_position_control_params, P> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds nonneg = schema::nonnegative(), pos = schema::positive();
  v.field("position_p", p.position_p, Field{"1/s", nonneg, "G_r gains x, y, z (PX4 MPC_XY_P, MPC_Z_P)"});
  v.field("velocity_p", p.velocity_p, Field{"1/s", nonneg, "G_v proportional gains (PX4 MPC_*_VEL_P_ACC)"});
  v.field("velocity_i", p.velocity_i, Field{"1/s^2", nonneg, "G_v integral gains (PX4 MPC_*_VEL_I_ACC)"});
  v.field("velocity_d", p.velocity_d, Field{"", nonneg, "G_v derivative gains (PX4 MPC_*_VEL_D_ACC)"});
  v.field("velocity_integrator_limit", p.velocity_integrator_limit, Field{"m/s^2", pos, "|G_v integrator| bound"});
  v.field("max_speed_xy", p.max_speed_xy, Field{"m/s", pos, "horizontal speed limit (PX4 MPC_XY_VEL_MAX)"});
  v.field("max_speed_up", p.max_speed_up, Field{"m/s", pos, "climb speed limit (PX4 MPC_Z_VEL_MAX_UP)"});
  v.field("max_speed_down", p.max_speed_down, Field{"m/s", pos, "descent speed limit (PX4 MPC_Z_VEL_MAX_DN)"});
  v.field("hover_thrust", p.hover_thrust, Field{"", pos, "normalised hover collective, strictly between thrust_min and thrust_max"});
  v.field("thrust_min", p.thrust_min, Field{"", pos, "minimum normalised collective (PX4 MPC_THR_MIN)"});
  v.field("thrust_max", p.thrust_max, Field{"", schema::interval(0.0, true, 1.0, false, "must lie in (0, 1]"), "maximum normalised collective (PX4 MPC_THR_MAX)"});
  v.field("thrust_xy_margin", p.thrust_xy_margin, Field{"", nonneg, "horizontal thrust kept when z saturates, < thrust_max"});
  v.field("tilt_max", p.tilt_max, Field{"rad", schema::interval(0.0, true, 1.5707963267948966, true, "must lie in (0, pi/2)"), "tilt limit (PX4 MPC_TILTMAX_AIR)"});
  v.field("gravity", p.gravity, Field{"m/s^2", pos, "gravitational acceleration"});
  v.field("alpha_position", p.alpha_position, Field{"", nonneg, "alpha of G_r"});
  v.field("alpha_velocity", p.alpha_velocity, Field{"", nonneg, "alpha of G_v"});
  v.field("position_dt", p.position_dt, Field{"s", pos, "G_r's period (set by the autopilot from its rates)"});
  v.field("velocity_dt", p.velocity_dt, Field{"s", pos, "G_v's period (idem)"});
}

/// The cascade's fixed-gain attitude and rate loops and the gyro path (AttitudeControlParams).
template <class V, class P, detail::if_t<detail::is_attitude_control_params, P> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds nonneg = schema::nonnegative(), pos = schema::positive();
  const schema::Bounds unit = schema::interval(0.0, true, 1.0, false, "must lie in (0, 1]");
  v.field("attitude_p", p.attitude_p, Field{"1/s", nonneg, "G_q gains roll, pitch, yaw (PX4 MC_*_P)"});
  v.field("yaw_weight", p.yaw_weight, Field{"", unit, "weight of yaw in the attitude error (PX4 MC_YAW_WEIGHT)"});
  v.field("rate_limit", p.rate_limit, Field{"rad/s", pos, "body-rate setpoint limits (PX4 MC_*RATE_MAX)"});
  v.field("rate_p", p.rate_p, Field{"1/(rad/s)", nonneg, "G_omega proportional gains (PX4 MC_*RATE_P)"});
  v.field("rate_i", p.rate_i, Field{"1/rad", nonneg, "G_omega integral gains (PX4 MC_*RATE_I)"});
  v.field("rate_d", p.rate_d, Field{"1/(rad/s^2)", nonneg, "G_omega derivative gains (PX4 MC_*RATE_D)"});
  v.field("rate_integrator_limit", p.rate_integrator_limit, Field{"", schema::positive_or_infinite(), "|G_omega integrator| bounds (PX4 MC_*R_INT_LIM)"});
  v.field("rate_k", p.rate_k, Field{"", nonneg, "G_omega gain K multiplying P, I, D (PX4 MC_*RATE_K)"});
  v.field("rate_ff", p.rate_ff, Field{"1/(rad/s)", nonneg, "G_omega rate set-point feed-forward (PX4 MC_*RATE_FF)"});
  v.field("rate_integrator_reduction", p.rate_integrator_reduction, Field{"rad/s", schema::positive_or_infinite(), "PX4's i_factor rate error e_r (PX4: 400 deg/s; +inf: none)"});
  v.field("rate_antiwindup", p.rate_antiwindup, Field{"", schema::finite(), "G_omega's anti-windup: conditional or previous_saturation (PX4)"});
  v.field("limit_moment", p.limit_moment, Field{"", schema::finite(), "clamp the moment inside G_omega (PX4: false, the mixer limits)"});
  v.field("moment_limit", p.moment_limit, Field{"", unit, "|normalised moment| per axis"});
  v.field("angular_acceleration_cutoff_hz", p.angular_acceleration_cutoff_hz, Field{"Hz", pos, "low-pass of the differentiated gyro (PX4 IMU_DGYRO_CUTOFF)"});
  v.field("angular_acceleration_input", p.angular_acceleration_input, Field{"", schema::finite(), "what D differentiates: notched_gyro or filtered_gyro (PX4 since v1.11)"});
  v.field("angular_acceleration_filter", p.angular_acceleration_filter, Field{"", schema::finite(), "the D filter: exponential or alpha (PX4's AlphaFilter)"});
  v.field("yaw_torque_cutoff_hz", p.yaw_torque_cutoff_hz, Field{"Hz", nonneg, "first-order low-pass on the yaw moment (PX4 MC_YAW_TQ_CUTOFF; 0: off)"});
  v.field("gyro_cutoff_hz", p.gyro_cutoff_hz, Field{"Hz", nonneg, "gyro low-pass (PX4 IMU_GYRO_CUTOFF; 0: off), below half the rate loop's rate"});
  v.field("gyro_notch_hz", p.gyro_notch_hz, Field{"Hz", nonneg, "gyro notch centre (PX4 IMU_GYRO_NF0_FRQ; 0: off)"});
  v.field("gyro_notch_bandwidth_hz", p.gyro_notch_bandwidth_hz, Field{"Hz", pos, "gyro notch width (PX4 IMU_GYRO_NF0_BW)"});
  v.field("gain_compression", p.gain_compression, Field{"", schema::finite(), "multiply G_omega's moment by PX4's gain compression k in [k_min, 1]"});
  schema::nested(v, "compression", p.compression);
  v.field("alpha_attitude", p.alpha_attitude, Field{"", nonneg, "alpha of G_q"});
  v.field("alpha_rate", p.alpha_rate, Field{"", nonneg, "alpha of G_omega"});
  v.field("attitude_dt", p.attitude_dt, Field{"s", pos, "G_q's period (set by the autopilot from its rates)"});
  v.field("rate_dt", p.rate_dt, Field{"s", pos, "G_omega's period (idem)"});
}

/// The gyro's consistency check (RateConsistencyParams).
template <class V, class P, detail::if_t<detail::is_rate_consistency_params, P> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds any = schema::finite(), pos = schema::positive();
  v.field("enabled", p.enabled, Field{"", any, "check the gyro against itself and the attitude estimate"});
  v.field("threshold", p.threshold, Field{"rad/s", pos, "|residual| above it: suspect"});
  v.field("tau", p.tau, Field{"s", pos, "pull of the predicted attitude toward the estimate, >= the period"});
  v.field("tau_residual", p.tau_residual, Field{"s", pos, "low-pass of the residual, >= the period"});
  v.field("stale_samples", p.stale_samples, Field{"samples", schema::nonnegative(), "equal consecutive readings that make an axis stale (0: off)"});
  v.field("max_slew", p.max_slew, Field{"rad/s^2", pos, "a reading that moved faster is skipped"});
  v.field("max_skipped", p.max_skipped, Field{"samples", schema::nonnegative(), "consecutive skipped readings before a restart"});
  v.field("substitute", p.substitute, Field{"", any, "fly a suspect axis on the rate observed from the attitude estimate"});
  v.field("observer_hz", p.observer_hz, Field{"Hz", pos, "natural frequency of that observer, below 0.08 times the tick rate"});
}

/// The rotors' geometry (RotorGeometry; no valid default: taken from the plant).
template <class V, class P, detail::if_t<detail::is_rotor_geometry, P> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("x", p.x, Field{"m", schema::finite(), "rotor positions forward"});
  v.field("y", p.y, Field{"m", schema::finite(), "rotor positions right"});
  v.field("spin", p.spin, Field{"", schema::finite(), "spin directions (+1, -1)"});
  v.field("max_thrust", p.max_thrust, Field{"N", schema::positive(), "thrust of one rotor at full command"});
  v.field("yaw_per_thrust", p.yaw_per_thrust, Field{"m", schema::positive(), "reaction torque per newton of thrust"});
}

/// The autopilot (AutopilotParams): loop rates, switches and the structs it holds.
template <class V, class P, detail::if_t<detail::is_autopilot_params, P> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds any = schema::finite(), pos = schema::positive(), nonneg = schema::nonnegative();
  v.field("step_rate_hz", p.step_rate_hz, Field{"Hz", pos, "how often step() is called"});
  v.field("position_rate_hz", p.position_rate_hz, Field{"Hz", pos, "G_r's rate, dividing step_rate_hz"});
  v.field("velocity_rate_hz", p.velocity_rate_hz, Field{"Hz", pos, "G_v's rate, dividing step_rate_hz"});
  v.field("attitude_rate_hz", p.attitude_rate_hz, Field{"Hz", pos, "G_q's rate, dividing step_rate_hz"});
  v.field("rate_rate_hz", p.rate_rate_hz, Field{"Hz", pos, "G_omega's rate, dividing step_rate_hz"});
  v.field("reset_on_takeoff", p.reset_on_takeoff, Field{"", any, "re-initialise every loop and augmentation at take-off"});
  v.field("cascade_hold", p.cascade_hold, Field{"", any, "outer loops hold their adaptation while an inner one distrusts its measurement"});
  v.field("cascade_hold_s", p.cascade_hold_s, Field{"s", nonneg, "how long after"});
  schema::nested(v, "supervisor", p.supervisor);
  schema::nested(v, "consistency", p.consistency);
  v.field("degraded_alarm_s", p.degraded_alarm_s, Field{"s", nonneg, "a loop's non-finite measurement for longer raises the supervisor's alarm"});
  schema::nested(v, "position", p.position);
  schema::nested(v, "attitude", p.attitude);
  schema::nested(v, "geometry", p.geometry);
}

}  // namespace rcac::vehicle
