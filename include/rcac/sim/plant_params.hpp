// Parameters of the reference quadcopter plant, their validation, the presets of
// docs/quadcopter.md "Plant / Presets", and the rotor geometry handed to the mixer.
//
// Conventions (docs/quadcopter.md "Plant / Conventions"):
//   * world frame NED, body frame FRD, SI units;
//   * the rotors lie in the body x-y plane through the centre of mass (PX4's Gazebo X500 has them
//     0.058 m above it; only rotor drag would feel that, see x500_gz());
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
#include <string_view>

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

/// How a rotor turns its normalised command u in [0, 1] into a commanded rotor speed omega_cmd
/// (ThrustModel::quadratic only; the motor lag then pulls the rotor speed towards omega_cmd).
enum class RotorCommandMap {
  /// omega_cmd = omega_max sqrt(u): the steady thrust k_f omega_cmd^2 = u T_max is linear in u,
  /// which is what the mixer and the autopilot assume (thrust fraction = command).
  sqrt,
  /// omega_cmd = omega_min + (omega_max - omega_min) u: PX4's Gazebo ESC output, which scales the
  /// actuator output linearly between SIM_GZ_EC_MIN and SIM_GZ_EC_MAX. The steady thrust
  /// k_f omega_cmd^2 is then quadratic in u, and u = 0 idles at omega_min instead of stopping.
  linear_speed,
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

/// The names of RotorCommandMap: "sqrt", "linear_speed".
inline constexpr EnumName<RotorCommandMap> kRotorCommandMapNames[] = {
    {RotorCommandMap::sqrt, "sqrt", nullptr},
    {RotorCommandMap::linear_speed, "linear_speed", nullptr},
};
constexpr const auto& enum_names(RotorCommandMap) noexcept { return kRotorCommandMapNames; }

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
  RotorCommandMap rotor_command_map = RotorCommandMap::sqrt;  ///< command -> speed (quadratic model)
  double min_rotor_speed = 0.0;  ///< omega_min, rad/s, speed at u = 0 (linear_speed map only)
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

/// Commanded rotor speed for a command u already clamped to [0, 1] (quadratic thrust model),
/// rad/s: omega_max sqrt(u) (sqrt map) or omega_min + (omega_max - omega_min) u (linear_speed).
inline double commanded_rotor_speed(const PlantParams& p, double u) noexcept {
  return p.rotor_command_map == RotorCommandMap::linear_speed
             ? p.min_rotor_speed + (p.max_rotor_speed - p.min_rotor_speed) * u
             : p.max_rotor_speed * std::sqrt(u);
}

/// The normalised command whose steady thrust is the fraction f in [0, 1] of T_max: f where thrust
/// is linear in the command (linear model, or quadratic with the sqrt map); with the linear_speed
/// map the command of speed omega_max sqrt(f), (omega_max sqrt(f) - omega_min) / (omega_max -
/// omega_min), and 0 when even idle gives more than f.
inline double command_for_thrust_fraction(const PlantParams& p, double f) noexcept {
  if (p.thrust_model == ThrustModel::quadratic && p.rotor_command_map == RotorCommandMap::linear_speed) {
    const double u = (p.max_rotor_speed * std::sqrt(f) - p.min_rotor_speed) /
                     (p.max_rotor_speed - p.min_rotor_speed);
    return u > 0.0 ? u : 0.0;
  }
  return f;
}

/// Normalised per-rotor command whose steady thrust carries a quarter of the weight, m g / 4.
/// sqrt map and linear thrust model: m g / (4 T_max). linear_speed map: the command whose speed
/// omega_h = sqrt(m g / (4 k_f)) gives that thrust, (omega_h - omega_min) / (omega_max - omega_min).
/// Outside [0, 1] when the vehicle cannot hover (too heavy, or too light to come down at idle).
inline double hover_command(const PlantParams& p) noexcept {
  if (p.thrust_model == ThrustModel::quadratic &&
      p.rotor_command_map == RotorCommandMap::linear_speed) {
    const double w = std::sqrt(p.mass * p.gravity / (4.0 * p.thrust_coefficient));
    return (w - p.min_rotor_speed) / (p.max_rotor_speed - p.min_rotor_speed);
  }
  return p.mass * p.gravity / (4.0 * max_rotor_thrust(p));
}

/// Local thrust gain at hover, dT_i/du at u = hover_command(p), as a multiple of T_max (the gain
/// the mixer assumes for every u): 1 where thrust is linear in u (sqrt map, linear model);
/// 2 k_f omega_h (omega_max - omega_min) / T_max with the linear_speed map (x500_gz(): 1.308).
inline double hover_thrust_gain(const PlantParams& p) noexcept {
  if (p.thrust_model == ThrustModel::quadratic &&
      p.rotor_command_map == RotorCommandMap::linear_speed) {
    const double w = std::sqrt(p.mass * p.gravity / (4.0 * p.thrust_coefficient));
    return 2.0 * p.thrust_coefficient * w * (p.max_rotor_speed - p.min_rotor_speed) /
           max_rotor_thrust(p);
  }
  return 1.0;
}

/// Holybro X500 as PX4's Gazebo "x500" model, **base link only** (the default preset). It takes
/// the base link's mass and inertia (PX4/PX4-gazebo-models models/x500_base/model.sdf: 2.0 kg,
/// 0.02167/0.02167/0.04 kg m^2, rounded) and leaves out the four rotor links, which Gazebo
/// simulates as bodies of their own (together 0.0643 kg more, inertia about 10 % more; see
/// x500_gz()). Rotors at (+-0.174, +-0.174) m (arm 0.246 m); from models/x500/model.sdf:
/// k_f = 8.54858e-6 N/(rad/s)^2 with omega_max = 1000 rad/s (8.55 N), moment constant 0.016 m,
/// time constants 12.5 ms up, 25 ms down, rotor drag coefficient 8.06e-5 (rounded from
/// 8.06428e-5). Command map: omega = omega_max sqrt(u) (thrust linear in u), where PX4's gz
/// airframe maps the command linearly to speed from 150 rad/s (x500_gz() does).
/// Kept as it is so that flights on the default preset stay comparable.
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

/// Mass of one rotor link of PX4's Gazebo X500 (models/x500_base/model.sdf rotor_0..3), kg.
inline constexpr double kX500RotorLinkMass = 0.016076923076923075;
/// Height of the rotor links above the base link's origin (models/x500_base/model.sdf, z up), m.
inline constexpr double kX500RotorLinkHeight = 0.06;

/// Holybro X500 as PX4's Gazebo simulates it (PX4/PX4-gazebo-models models/x500/model.sdf, which
/// merges models/x500_base/model.sdf, flown with PX4's airframe 4001_gz_x500): the base link plus
/// the four rotor links as one rigid body, mass 2.0643 kg and inertia about the combined centre
/// of mass 0.02384/0.02394/0.04400 kg m^2 (parallel-axis sums in docs/quadcopter.md "Presets"),
/// the model's exact coefficients, and PX4's gz command map omega = 150 + 850 u rad/s
/// (SIM_GZ_EC_MIN 150, SIM_GZ_EC_MAX 1000). Not modelled: the rotors sit 0.058 m above the
/// combined centre of mass, but rotor drag acts at the centre of mass here (no drag moment);
/// Gazebo's rolling moment (rollingMomentCoefficient 1e-6) and the rotors' gyroscopic moments
/// are left out (docs/quadcopter.md "Presets").
inline PlantParams x500_gz() noexcept {
  PlantParams p = x500();
  // models/x500_base/model.sdf: base_link 2.0 kg, ixx = iyy = 0.02166666666666667,
  // izz = 0.04000000000000001 about its origin; four rotor links of kX500RotorLinkMass at
  // (+-0.174, +-0.174, 0.06) m, each ixx 3.8464910483993325e-07, iyy 2.6115851691700804e-05,
  // izz 2.649858234714004e-05 about its own centre (link frame = body frame at rest).
  const double m_base = 2.0, m_rotor = kX500RotorLinkMass;
  const Vec3<double> i_base(0.02166666666666667, 0.02166666666666667, 0.04000000000000001);
  const Vec3<double> i_rotor(3.8464910483993325e-07, 2.6115851691700804e-05,
                             2.649858234714004e-05);
  const double a = 0.174, h = kX500RotorLinkHeight;
  p.mass = m_base + 4.0 * m_rotor;
  // The combined centre of mass lies h_c = 4 m_r h / m above the base origin; parallel axes
  // about it: the base link is h_c below, the rotors h - h_c above and a off in x and y.
  const double h_c = 4.0 * m_rotor * h / p.mass, dz = h - h_c;
  p.inertia = i_base + 4.0 * i_rotor +
              Vec3<double>(m_base * h_c * h_c + 4.0 * m_rotor * (a * a + dz * dz),
                           m_base * h_c * h_c + 4.0 * m_rotor * (a * a + dz * dz),
                           4.0 * m_rotor * (a * a + a * a));
  set_quad_x_positions(p, a, a);                // rotor joints; x, y unchanged by the CoM shift
  p.rotor_spin = Vec4<double>(1.0, 1.0, -1.0, -1.0);  // turningDirection ccw, ccw, cw, cw
  p.thrust_model = ThrustModel::quadratic;
  p.thrust_coefficient = 8.54858e-6;            // x500/model.sdf: motorConstant
  p.max_rotor_speed = 1000.0;                   // maxRotVelocity; 4001_gz_x500: SIM_GZ_EC_MAX
  p.rotor_command_map = RotorCommandMap::linear_speed;
  p.min_rotor_speed = 150.0;                    // 4001_gz_x500: SIM_GZ_EC_MIN
  p.yaw_torque_model = YawTorqueModel::thrust;
  p.yaw_moment_per_thrust = 0.016;              // momentConstant
  p.motor_time_constant_up = 0.0125;            // timeConstantUp
  p.motor_time_constant_down = 0.025;           // timeConstantDown
  p.linear_drag = 0.0;
  p.quadratic_drag = 0.0;
  p.rotor_drag = 8.06428e-5;                    // rotorDragCoefficient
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
    if (p.rotor_command_map != RotorCommandMap::sqrt &&
        p.rotor_command_map != RotorCommandMap::linear_speed)
      return config_error(ErrorCode::out_of_range, "rotor_command_map", "unknown command map");
  } else if (p.thrust_model == ThrustModel::linear) {
    if (auto e = positive(p.max_thrust, "max_thrust")) return e;
    if (p.rotor_command_map != RotorCommandMap::sqrt)
      return config_error(ErrorCode::inconsistent, "rotor_command_map",
                          "a command map to rotor speed needs the quadratic thrust model");
  } else {
    return config_error(ErrorCode::out_of_range, "thrust_model", "unknown thrust model");
  }
  if (auto e = non_negative(p.min_rotor_speed, "min_rotor_speed")) return e;
  // omega_min is only read by the linear_speed map; set elsewhere it would be silently ignored.
  if (p.min_rotor_speed > 0.0 && p.rotor_command_map != RotorCommandMap::linear_speed)
    return config_error(ErrorCode::inconsistent, "min_rotor_speed",
                        "only the linear_speed command map has a minimum rotor speed");
  if (p.rotor_command_map == RotorCommandMap::linear_speed &&
      !(p.min_rotor_speed < p.max_rotor_speed))
    return config_error(ErrorCode::out_of_range, "min_rotor_speed", "must be < max_rotor_speed");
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

/// The preset named as the programs' --preset names it (x500, x500-gz, sih, jmavsim) into `out`;
/// false, and `out` unchanged, for another name.
inline bool plant_preset(std::string_view name, PlantParams& out) {
  if (name == "x500") out = x500();
  else if (name == "x500-gz") out = x500_gz();
  else if (name == "sih") out = px4_sih();
  else if (name == "jmavsim") out = jmavsim();
  else return false;
  return true;
}

}  // namespace rcac::vehicle
