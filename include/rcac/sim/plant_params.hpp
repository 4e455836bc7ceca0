// Parameters of the reference quadcopter plant, their validation, the presets of
// docs/quadcopter.md "Plant / Presets", and the rotor geometry handed to the mixer.
//
// Conventions (docs/quadcopter.md "Plant / Conventions"):
//   * world frame NED, body frame FRD, SI units;
//   * the rotors lie in the body x-y plane through the centre of mass;
//   * rotor numbering follows PX4's quad-X:  index 0 front-right, 1 rear-left, 2 front-left,
//     3 rear-right, i.e. body positions (+a, +b), (-a, -b), (+a, -b), (-a, +b);
//   * spin[i] is the sign of rotor i's reaction torque about +z_body (FRD, pointing down):
//       spin = +1: the rotor turns counter-clockwise seen from above (its angular velocity points
//                  up, along -z_body); the air drags it back, so the body is pushed the other way,
//                  clockwise seen from above, which is a positive yaw moment in FRD;
//       spin = -1: the rotor turns clockwise seen from above; negative yaw moment.
//     PX4's quad-X has rotors 0 and 1 counter-clockwise (spin +1), rotors 2 and 3 clockwise
//     (spin -1), so speeding up rotors 0 and 1 yaws the vehicle to the right (heading increases).
//     (The comment on RotorGeometry::spin in types.hpp says "+1: reaction torque +z"; that is this
//     convention. Its "spins clockwise seen from above" describes the body's yaw, not the rotor.)
//   * the moment of rotor i with thrust T_i (force -T_i z_body applied at (x_i, y_i, 0)) is
//       tau = r_i x F_i = (-y_i T_i, x_i T_i, 0),  plus the reaction torque (0, 0, spin_i Q_i).
#pragma once

#include <cmath>

#include "rcac/core/error.hpp"
#include "rcac/core/enum_names.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

/// How a rotor turns its normalised command u in [0, 1] into thrust.
enum class ThrustModel {
  /// T = k_f omega^2, omega lagged towards omega_cmd = omega_max sqrt(u) (so T_ss = u T_max,
  /// T_max = k_f omega_max^2). Motor lag acts on rotor speed, as in PX4's Gazebo motor model.
  quadratic,
  /// T lagged towards u T_max (PX4 SIH, jMAVSim). Motor lag acts on thrust.
  linear,
};

/// Which signal drives the rotor reaction (yaw) torque Q_i.
enum class YawTorqueModel {
  thrust,   ///< Q_i = k_q T_i with the lagged thrust (Gazebo, SIH)
  command,  ///< Q_i = k_q T_max u_i with the clamped, unlagged command (jMAVSim)
};

/// The names of ThrustModel: "quadratic", "linear" (rcac::to_string, rcac::from_string).
inline constexpr EnumName<ThrustModel> kThrustModelNames[] = {
    {ThrustModel::quadratic, "quadratic", nullptr},
    {ThrustModel::linear, "linear", nullptr},
};
/// The name table of ThrustModel (found by argument-dependent lookup).
constexpr const auto& enum_names(ThrustModel) noexcept { return kThrustModelNames; }

/// The names of YawTorqueModel: "thrust", "command".
inline constexpr EnumName<YawTorqueModel> kYawTorqueModelNames[] = {
    {YawTorqueModel::thrust, "thrust", nullptr},
    {YawTorqueModel::command, "command", nullptr},
};
/// The name table of YawTorqueModel (found by argument-dependent lookup).
constexpr const auto& enum_names(YawTorqueModel) noexcept { return kYawTorqueModelNames; }

struct PlantParams {
  double mass = 2.0;                                  ///< kg
  Vec3<double> inertia{0.02167, 0.02167, 0.04};       ///< principal moments, body FRD, kg m^2
  Vec4<double> rotor_x{0.174, -0.174, 0.174, -0.174}; ///< body FRD, m (see numbering above)
  Vec4<double> rotor_y{0.174, -0.174, -0.174, 0.174}; ///< body FRD, m
  Vec4<double> rotor_spin{1.0, 1.0, -1.0, -1.0};      ///< +1 / -1, see spin convention above

  ThrustModel thrust_model = ThrustModel::quadratic;
  double thrust_coefficient = 8.54858e-6;  ///< k_f, N/(rad/s)^2 (quadratic model)
  double max_rotor_speed = 1000.0;         ///< omega_max, rad/s (quadratic model)
  double max_thrust = 5.0;                 ///< T_max, N (linear model only)

  YawTorqueModel yaw_torque_model = YawTorqueModel::thrust;
  double yaw_moment_per_thrust = 0.016;    ///< k_q, N m per N of thrust (= m)

  double motor_time_constant_up = 0.0125;    ///< s, lag while the actuator state rises (0: none)
  double motor_time_constant_down = 0.025;   ///< s, lag while it falls (0: none)

  // Drag, all on the air-relative velocity v_air = v - v_wind (world NED):
  double linear_drag = 0.0;     ///< F = -c v_air, N/(m/s)
  double quadratic_drag = 0.0;  ///< F = -c |v_air| v_air, N/(m/s)^2
  /// Rotor (blade-flapping / induced) drag of Gazebo's motor model: each rotor opposes the
  /// air velocity in the rotor plane in proportion to its speed,
  /// F_body,xy = -c (sum_i omega_i) v_air,body,xy;  N/((m/s)(rad/s)). Quadratic model only.
  double rotor_drag = 8.06e-5;
  double angular_drag = 0.0;    ///< M = -c omega, N m/(rad/s)

  double dt = 1e-3;             ///< integration step, s; 0 < dt <= max_dt
  double gravity = 9.80665;     ///< m/s^2, along +z world (NED)

  /// Largest accepted step. Rigid-body modes of a 250-500 mm quad are well below 100 Hz and the
  /// motor lag is integrated exactly (docs/quadcopter.md "Rotors"), so 1 ms keeps the RK4 error
  /// far below sensor noise while staying under the 400 Hz rate-loop period.
  static constexpr double max_dt = 1e-3;
};

/// Rotor positions of a quad-X whose rotors sit at (+-dx, +-dy), in the numbering above.
inline void set_quad_x_positions(PlantParams& p, double dx, double dy) noexcept {
  p.rotor_x = Vec4<double>(dx, -dx, dx, -dx);
  p.rotor_y = Vec4<double>(dy, -dy, -dy, dy);
}

/// Largest thrust one rotor produces, N.
inline double max_rotor_thrust(const PlantParams& p) noexcept {
  return p.thrust_model == ThrustModel::quadratic
             ? p.thrust_coefficient * p.max_rotor_speed * p.max_rotor_speed
             : p.max_thrust;
}

/// Holybro X500-class quad, PX4 Gazebo "x500" model (the default). Figures from the X500 model
/// as listed in docs/quadcopter.md "Presets": mass 2.0 kg; inertia 0.02167/0.02167/0.04 kg m^2;
/// rotors at (+-0.174, +-0.174) m (arm 0.246 m); k_f = 8.54858e-6 N/(rad/s)^2 with
/// omega_max = 1000 rad/s (8.55 N); moment constant 0.016 m; time constants 12.5 ms up, 25 ms
/// down; rotor drag coefficient 8.06e-5.
inline PlantParams x500() noexcept {
  PlantParams p;  // the defaults above are the X500 figures
  p.mass = 2.0;                                 // X500 model: base_link mass
  p.inertia = Vec3<double>(0.02167, 0.02167, 0.04);  // X500 model: ixx, iyy, izz
  set_quad_x_positions(p, 0.174, 0.174);        // X500 model: rotor joints, arm 0.246 m
  p.rotor_spin = Vec4<double>(1.0, 1.0, -1.0, -1.0);  // PX4 quad-X: 0,1 CCW; 2,3 CW
  p.thrust_model = ThrustModel::quadratic;
  p.thrust_coefficient = 8.54858e-6;            // X500 model: motorConstant
  p.max_rotor_speed = 1000.0;                   // X500 model: maxRotVelocity
  p.yaw_torque_model = YawTorqueModel::thrust;
  p.yaw_moment_per_thrust = 0.016;              // X500 model: momentConstant
  p.motor_time_constant_up = 0.0125;            // X500 model: timeConstantUp
  p.motor_time_constant_down = 0.025;           // X500 model: timeConstantDown
  p.linear_drag = 0.0;
  p.quadratic_drag = 0.0;
  p.rotor_drag = 8.06e-5;                       // X500 model: rotorDragCoefficient
  p.angular_drag = 0.0;
  return p;
}

/// PX4 SIH (simulation-in-hardware) default quadcopter, figures as in docs/quadcopter.md.
inline PlantParams px4_sih() noexcept {
  PlantParams p;
  p.mass = 1.0;                                 // SIH: SIH_MASS
  p.inertia = Vec3<double>(0.025, 0.025, 0.03); // SIH: SIH_IXX, SIH_IYY, SIH_IZZ
  set_quad_x_positions(p, 0.2, 0.2);            // SIH: SIH_L_PITCH, SIH_L_ROLL
  p.rotor_spin = Vec4<double>(1.0, 1.0, -1.0, -1.0);
  p.thrust_model = ThrustModel::linear;
  p.max_thrust = 5.0;                           // SIH: SIH_T_MAX (per rotor)
  p.yaw_torque_model = YawTorqueModel::thrust;  // SIH applies Q_MAX to the lagged command
  p.yaw_moment_per_thrust = 0.1 / 5.0;          // SIH: SIH_Q_MAX / SIH_T_MAX
  p.motor_time_constant_up = 0.05;              // SIH: SIH_T_TAU
  p.motor_time_constant_down = 0.05;            // SIH: SIH_T_TAU
  p.linear_drag = 1.0;                          // SIH: SIH_KDV
  p.quadratic_drag = 0.0;
  p.rotor_drag = 0.0;
  p.angular_drag = 0.025;                       // SIH: SIH_KDW
  return p;
}

/// jMAVSim default quadcopter, figures as in docs/quadcopter.md.
inline PlantParams jmavsim() noexcept {
  PlantParams p;
  p.mass = 0.8;                                  // jMAVSim: mass
  p.inertia = Vec3<double>(0.005, 0.005, 0.009); // jMAVSim: I diagonal
  const double d = 0.165 / std::sqrt(2.0);       // jMAVSim: armLength 0.165, "x" orientation
  set_quad_x_positions(p, d, d);
  p.rotor_spin = Vec4<double>(1.0, 1.0, -1.0, -1.0);
  p.thrust_model = ThrustModel::linear;
  p.max_thrust = 4.0;                            // jMAVSim: rotorThrust
  p.yaw_torque_model = YawTorqueModel::command;  // jMAVSim: torque from the unlagged control
  p.yaw_moment_per_thrust = 0.05 / 4.0;          // jMAVSim: rotorTorque / rotorThrust
  p.motor_time_constant_up = 0.005;              // jMAVSim: rotorTimeConst
  p.motor_time_constant_down = 0.005;
  p.linear_drag = 0.0;
  p.quadratic_drag = 0.01;                       // jMAVSim: dragMove
  p.rotor_drag = 0.0;
  p.angular_drag = 0.0;
  return p;
}

namespace detail {
inline ConfigError positive(double x, const char* name) noexcept {
  if (!all_finite(x)) return config_error(ErrorCode::non_finite, name, "must be finite");
  if (!(x > 0.0)) return config_error(ErrorCode::not_positive, name, "must be > 0");
  return config_ok();
}
inline ConfigError non_negative(double x, const char* name) noexcept {
  if (!all_finite(x)) return config_error(ErrorCode::non_finite, name, "must be finite");
  if (!(x >= 0.0)) return config_error(ErrorCode::negative, name, "must be >= 0");
  return config_ok();
}
}  // namespace detail

/// Checks every rule of docs/quadcopter.md "Plant / Parameters"; the first violated rule is
/// returned with the field name as `parameter`.
inline ConfigError validate(const PlantParams& p) noexcept {
  using detail::non_negative;
  using detail::positive;
  if (auto e = positive(p.mass, "mass")) return e;
  for (int i = 0; i < 3; ++i)
    if (auto e = positive(p.inertia[i], "inertia")) return e;
  // A rigid body's principal moments obey the triangle inequality; violating it means a typo.
  if (p.inertia[0] + p.inertia[1] < p.inertia[2] || p.inertia[1] + p.inertia[2] < p.inertia[0] ||
      p.inertia[2] + p.inertia[0] < p.inertia[1])
    return config_error(ErrorCode::inconsistent, "inertia",
                        "principal moments violate the triangle inequality");
  if (!all_finite(p.rotor_x))
    return config_error(ErrorCode::non_finite, "rotor_x", "must be finite");
  if (!all_finite(p.rotor_y))
    return config_error(ErrorCode::non_finite, "rotor_y", "must be finite");
  double spin_sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double s = p.rotor_spin[i];
    if (!all_finite(s)) return config_error(ErrorCode::non_finite, "rotor_spin", "must be finite");
    if (!(std::abs(std::abs(s) - 1.0) < 1e-12))
      return config_error(ErrorCode::out_of_range, "rotor_spin", "each entry must be +1 or -1");
    spin_sum += s;
  }
  if (!(std::abs(spin_sum) < 1e-12))
    return config_error(ErrorCode::inconsistent, "rotor_spin",
                        "a quad needs two rotors of each spin direction");
  if (p.thrust_model == ThrustModel::quadratic) {
    if (auto e = positive(p.thrust_coefficient, "thrust_coefficient")) return e;
    if (auto e = positive(p.max_rotor_speed, "max_rotor_speed")) return e;
  } else if (p.thrust_model == ThrustModel::linear) {
    if (auto e = positive(p.max_thrust, "max_thrust")) return e;
  } else {
    return config_error(ErrorCode::out_of_range, "thrust_model", "unknown thrust model");
  }
  if (p.yaw_torque_model != YawTorqueModel::thrust && p.yaw_torque_model != YawTorqueModel::command)
    return config_error(ErrorCode::out_of_range, "yaw_torque_model", "unknown yaw torque model");
  if (auto e = positive(p.yaw_moment_per_thrust, "yaw_moment_per_thrust")) return e;
  if (auto e = non_negative(p.motor_time_constant_up, "motor_time_constant_up")) return e;
  if (auto e = non_negative(p.motor_time_constant_down, "motor_time_constant_down")) return e;
  if (auto e = non_negative(p.linear_drag, "linear_drag")) return e;
  if (auto e = non_negative(p.quadratic_drag, "quadratic_drag")) return e;
  if (auto e = non_negative(p.rotor_drag, "rotor_drag")) return e;
  if (p.rotor_drag > 0.0 && p.thrust_model != ThrustModel::quadratic)
    return config_error(ErrorCode::inconsistent, "rotor_drag",
                        "rotor drag needs rotor speeds (quadratic thrust model)");
  if (auto e = non_negative(p.angular_drag, "angular_drag")) return e;
  if (auto e = positive(p.dt, "dt")) return e;
  if (p.dt > PlantParams::max_dt)
    return config_error(ErrorCode::out_of_range, "dt", "must be <= 1e-3 s");
  if (auto e = non_negative(p.gravity, "gravity")) return e;
  // The mixer inverts the map (T_0..T_3) -> (sum T, tau_x, tau_y, tau_z); a singular map (e.g.
  // all rotors on one line) leaves an axis uncontrollable. Scale-free test: compare |det| with
  // the product of the column norms (Hadamard's bound).
  Eigen::Matrix4d B;
  for (int i = 0; i < 4; ++i)
    B.col(i) << 1.0, -p.rotor_y[i], p.rotor_x[i], p.rotor_spin[i] * p.yaw_moment_per_thrust;
  double bound = 1.0;
  for (int i = 0; i < 4; ++i) bound *= B.col(i).norm();
  if (!(std::abs(B.determinant()) > 1e-9 * bound))
    return config_error(ErrorCode::inconsistent, "rotor_x",
                        "rotor positions and spins give a singular control allocation");
  return config_ok();
}

/// The geometry the mixer needs, in types.hpp's vocabulary (same numbering and spin convention).
/// yaw_per_thrust is k_q for both yaw torque models (with YawTorqueModel::command the torque
/// follows the command instead of the lagged thrust, but the steady-state ratio is the same).
inline RotorGeometry<double> geometry(const PlantParams& p) noexcept {
  RotorGeometry<double> g;
  g.x = p.rotor_x;
  g.y = p.rotor_y;
  g.spin = p.rotor_spin;
  g.max_thrust = max_rotor_thrust(p);
  g.yaw_per_thrust = p.yaw_moment_per_thrust;
  return g;
}

}  // namespace rcac::vehicle
