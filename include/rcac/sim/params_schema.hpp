// The descriptions of the simulator's configurable structs, in the conventions of
// core/params_schema.hpp: the plant (PlantParams), the wind (WindParams), the sensors
// (SensorParams), the injected faults (FaultParams), the vehicle changes (VehicleChange), the
// mission (MissionParams) and the Hilbert-curve waypoints (HilbertParams). Each field's own
// interval only: the rules between fields stay in each struct's validate() (or configure()), which
// remains the authority: the inertia's triangle inequality, two rotors of each spin direction,
// rotor drag only with the quadratic thrust model, a controllable rotor layout (PlantParams); a
// window's end_time >= its start_time, a gyro lag's samples >= 1 when it has an axis, the
// attitude bias's norm below pi (FaultParams); a battery sag's end_time > start_time when it has a
// loss (VehicleChange). The wind's and the sensors' own validate() are the description's walk
// (their descriptions are in wind.hpp and sensors.hpp). `rcac::schema::validate(p, "sensors")` names a rejected field by its full
// path ("sensors.gyro_noise"); the structs' own validate() name it without the root
// ("gyro_noise", "rotor_fault.beta"; "change.mass_scale" for VehicleChange), as the quadcopter
// program's flags are looked up by those names.
#pragma once

#include <type_traits>

#include "rcac/core/params_schema.hpp"
#include "rcac/sim/faults.hpp"
#include "rcac/sim/mission.hpp"
#include "rcac/sim/plant_params.hpp"
#include "rcac/sim/sensors.hpp"
#include "rcac/sim/vehicle_change.hpp"
#include "rcac/sim/wind.hpp"

namespace rcac::vehicle {

/// The rigid body, rotors, motors, drag and integration step of the plant (PlantParams).
template <class V, class P, std::enable_if_t<std::is_same<std::remove_const_t<P>, PlantParams>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds any = schema::finite(), pos = schema::positive(), nonneg = schema::nonnegative();
  v.field("mass", p.mass, Field{"kg", pos, "vehicle mass"});
  v.field("inertia", p.inertia, Field{"kg m^2", pos, "principal moments, body FRD (a triangle: each <= the sum of the others)"});
  v.field("rotor_x", p.rotor_x, Field{"m", any, "rotor positions forward, body FRD"});
  v.field("rotor_y", p.rotor_y, Field{"m", any, "rotor positions right, body FRD"});
  v.field("rotor_spin", p.rotor_spin, Field{"", schema::interval(-1.0, false, 1.0, false, "must be +1 or -1"), "spin directions, +1 or -1, two of each"});
  v.field("thrust_model", p.thrust_model, Field{"", any, "quadratic (T = k_f omega^2, lag on speed) or linear (lag on thrust)"});
  v.field("thrust_coefficient", p.thrust_coefficient, Field{"N/(rad/s)^2", pos, "k_f (quadratic model)"});
  v.field("max_rotor_speed", p.max_rotor_speed, Field{"rad/s", pos, "omega_max (quadratic model)"});
  v.field("rotor_command_map", p.rotor_command_map, Field{"", any, "command to rotor speed: sqrt (omega_max sqrt(u)) or linear_speed (PX4 gz: omega_min + (omega_max - omega_min) u)"});
  v.field("min_rotor_speed", p.min_rotor_speed, Field{"rad/s", schema::nonnegative(), "omega_min at u = 0 (linear_speed map only)"});
  v.field("max_thrust", p.max_thrust, Field{"N", pos, "T_max per rotor (linear model)"});
  v.field("yaw_torque_model", p.yaw_torque_model, Field{"", any, "reaction torque from the lagged thrust or the unlagged command"});
  v.field("yaw_moment_per_thrust", p.yaw_moment_per_thrust, Field{"m", pos, "k_q, reaction torque per newton of thrust"});
  v.field("motor_time_constant_up", p.motor_time_constant_up, Field{"s", nonneg, "motor lag while rising (0: none)"});
  v.field("motor_time_constant_down", p.motor_time_constant_down, Field{"s", nonneg, "motor lag while falling (0: none)"});
  v.field("linear_drag", p.linear_drag, Field{"N/(m/s)", nonneg, "F = -c v_air"});
  v.field("quadratic_drag", p.quadratic_drag, Field{"N/(m/s)^2", nonneg, "F = -c |v_air| v_air"});
  v.field("rotor_drag", p.rotor_drag, Field{"N/((m/s)(rad/s))", nonneg, "in-plane rotor drag per rotor speed (quadratic model only)"});
  v.field("angular_drag", p.angular_drag, Field{"N m/(rad/s)", nonneg, "M = -c omega"});
  v.field("dt", p.dt, Field{"s", schema::interval(0.0, true, PlantParams::max_dt, false, "must lie in (0, 1e-3] s"), "integration step"});
  v.field("gravity", p.gravity, Field{"m/s^2", nonneg, "gravitational acceleration, +z world (NED)"});
}

namespace detail {
template <class P, class T>
using if_same_t = std::enable_if_t<std::is_same<std::remove_const_t<P>, T>::value, int>;
template <class P>
struct is_mission_params : std::false_type {};
template <class S>
struct is_mission_params<MissionParams<S>> : std::true_type {};
template <class P>
struct is_hilbert_params : std::false_type {};
template <class S>
struct is_hilbert_params<HilbertParams<S>> : std::true_type {};
/// A time window's start (inclusive) and end (exclusive), both finite; end >= start is checked by
/// validate(FaultParams).
template <class V, class P>
constexpr void describe_window(V& v, P& p) {
  v.field("start_time", p.start_time, schema::Field{"s", schema::finite(), "the window's start, inclusive"});
  v.field("end_time", p.end_time, schema::Field{"s", schema::finite(), "the window's end, exclusive, >= start_time (equal: empty)"});
}
/// The rotor numbers of the plant, -1 for none.
constexpr schema::Bounds rotor_bounds() noexcept {
  return schema::interval(-1.0, false, 3.0, false, "must be -1 (none) or 0..3");
}
/// A fraction of thrust lost, in [0, 1).
constexpr schema::Bounds loss_bounds() noexcept {
  return schema::interval(0.0, false, 1.0, true, "must be in [0, 1)");
}
}  // namespace detail

// WindParams and SensorParams are described in wind.hpp and sensors.hpp, whose validate() walks
// the description.

/// The injected faults (FaultParams), one group per fault; each is off by default.
template <class V, class P, detail::if_same_t<P, FaultParams> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds any = schema::finite();
  schema::group(v, "rotor_fault", [&] {
    v.field("rotor", p.rotor_fault.rotor, Field{"", detail::rotor_bounds(), "the capped rotor (plant numbering), -1: none"});
    v.field("beta", p.rotor_fault.beta, Field{"", schema::interval(0.0, false, 1.0, false, "must be in [0, 1]"), "its thrust cap as a fraction of max thrust"});
    v.field("start_time", p.rotor_fault.start_time, Field{"s", any, "when the cap starts"});
  });
  schema::group(v, "dropout", [&] { detail::describe_window(v, p.dropout); });
  schema::group(v, "gyro_burst", [&] {
    v.field("sigma", p.gyro_burst.sigma, Field{"rad/s", schema::nonnegative(), "standard deviation of the added gyro noise per axis (0: no burst)"});
    detail::describe_window(v, p.gyro_burst);
  });
  schema::group(v, "gyro_spike", [&] {
    v.field("axis", p.gyro_spike.axis, Field{"", schema::interval(-1.0, false, 2.0, false, "must be -1 (none) or 0..2"), "0 roll, 1 pitch, 2 yaw; -1: no spike"});
    v.field("value", p.gyro_spike.value, Field{"rad/s", any, "the replaced samples' value (not an offset)"});
    v.field("time", p.gyro_spike.time, Field{"s", any, "the first sample at or after it is replaced"});
    v.field("samples", p.gyro_spike.samples, Field{"samples", schema::interval(1.0, false, schema::kInf, true, "must be >= 1"), "consecutive samples replaced"});
  });
  schema::group(v, "stuck", [&] {
    v.field("channel", p.stuck.channel, Field{"", any, "the channel that repeats its value from the window's first sample (none: no fault)"});
    detail::describe_window(v, p.stuck);
  });
  schema::group(v, "nan", [&] {
    v.field("channel", p.nan.channel, Field{"", any, "the channel that reads NaN in the window (none: no fault)"});
    detail::describe_window(v, p.nan);
  });
  schema::group(v, "bias_step", [&] {
    v.field("bias", p.bias_step.bias, Field{"rad/s", any, "gyro bias added from `time` on, body FRD (zero: no step)"});
    v.field("time", p.bias_step.time, Field{"s", any, "when the step happens"});
  });
  schema::group(v, "gyro_scale", [&] {
    v.field("error", p.gyro_scale.error, Field{"", schema::interval(-1.0, true, schema::kInf, true, "must be > -1"), "per axis, the reading is (1 + error_i) omega_i"});
    v.field("time", p.gyro_scale.time, Field{"s", any, "from then on"});
  });
  schema::group(v, "gyro_lag", [&] {
    v.field("axis", p.gyro_lag.axis, Field{"", schema::interval(-1.0, false, 3.0, false, "must be -1 (none), 0..2 or 3 (all)"), "0 roll, 1 pitch, 2 yaw, 3 all three; -1: no lag"});
    v.field("samples", p.gyro_lag.samples, Field{"samples", schema::interval(0.0, false, double(kMaxGyroLag), false, "must be in 0..64"), "autopilot periods of delay, 1..64 when there is an axis"});
    detail::describe_window(v, p.gyro_lag);
  });
  schema::group(v, "attitude_bias", [&] {
    v.field("angle", p.attitude_bias.angle, Field{"rad", schema::interval(-3.14159, true, 3.14159, true, "must be below pi rad"), "rotation vector of the attitude estimate's error, body FRD, its norm below pi (zero: none)"});
    v.field("time", p.attitude_bias.time, Field{"s", any, "from then on"});
  });
  v.field("seed", p.seed, Field{"", any, "seed of the burst noise's generator (any value)"});
}

/// The vehicle's changes against the nominal plant (VehicleChange).
template <class V, class P, detail::if_same_t<P, VehicleChange> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds any = schema::finite(), pos = schema::positive();
  v.field("mass_scale", p.mass_scale, Field{"", pos, "factor on the mass"});
  v.field("inertia_scale", p.inertia_scale, Field{"", pos, "factors on the principal moments"});
  v.field("com_offset", p.com_offset, Field{"m", any, "offset of the centre of mass, body FRD x, y"});
  v.field("motor_time_constant_scale", p.motor_time_constant_scale, Field{"", pos, "factor on the motor time constants"});
  schema::group(v, "rotor_loss", [&] {
    v.field("rotor", p.rotor_loss.rotor, Field{"", detail::rotor_bounds(), "the rotor that loses thrust (plant numbering), -1: none"});
    v.field("loss", p.rotor_loss.loss, Field{"", detail::loss_bounds(), "fraction of its thrust lost"});
    v.field("time", p.rotor_loss.time, Field{"s", any, "from then on"});
  });
  schema::group(v, "battery_sag", [&] {
    v.field("loss", p.battery_sag.loss, Field{"", detail::loss_bounds(), "fraction of thrust per command lost at end_time, linear from start_time (0: none)"});
    v.field("start_time", p.battery_sag.start_time, Field{"s", any, "when the sag starts"});
    v.field("end_time", p.battery_sag.end_time, Field{"s", any, "when it reaches its loss, > start_time when loss > 0"});
  });
}

/// The mission's speeds and switches (MissionParams; the waypoints are given to configure()).
template <class V, class P, std::enable_if_t<detail::is_mission_params<std::remove_const_t<P>>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds pos = schema::positive();
  v.field("cruise_speed", p.cruise_speed, Field{"m/s", pos, "v_max along legs (also bounds a leg's 3-D speed)"});
  v.field("climb_speed", p.climb_speed, Field{"m/s", pos, "vertical speed limit going up"});
  v.field("descent_speed", p.descent_speed, Field{"m/s", pos, "vertical speed limit going down"});
  v.field("max_acceleration", p.max_acceleration, Field{"m/s^2", pos, "a_max of the trapezoidal profiles"});
  v.field("yaw", p.yaw, Field{"rad", schema::finite(), "heading held throughout"});
  v.field("takeoff", p.takeoff, Field{"", schema::finite(), "start with a vertical climb from home (else at waypoint 0)"});
  v.field("land", p.land, Field{"", schema::finite(), "end with a vertical descent to home's altitude"});
}

/// The Hilbert-curve waypoints (HilbertParams).
template <class V, class P, std::enable_if_t<detail::is_hilbert_params<std::remove_const_t<P>>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("order", p.order, Field{"", schema::interval(1.0, false, 6.0, false, "must be in 1..6"), "the curve's order: 4^order points on a 2^order x 2^order grid"});
  v.field("spacing", p.spacing, Field{"m", schema::positive(), "grid step"});
  v.field("altitude", p.altitude, Field{"m", schema::positive(), "height above the origin"});
  v.field("origin", p.origin, Field{"m", schema::finite(), "the grid's (0, 0) corner at ground level, world NED"});
}

}  // namespace rcac::vehicle
