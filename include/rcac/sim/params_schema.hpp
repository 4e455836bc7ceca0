// The description of the simulator's plant parameters (PlantParams), in the conventions of
// core/params_schema.hpp. Each field's own interval only: the rules between fields (the inertia's
// triangle inequality, two rotors of each spin direction, rotor drag only with the quadratic
// thrust model, a controllable rotor layout) stay in rcac::vehicle::validate(PlantParams).
#pragma once

#include <type_traits>

#include "rcac/core/params_schema.hpp"
#include "rcac/sim/plant_params.hpp"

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

}  // namespace rcac::vehicle
