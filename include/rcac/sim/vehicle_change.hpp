// Vehicle changes: the vehicle flown differs from the one the autopilot's gains and its model
// (mixer geometry, hover thrust) were set up for (docs/robustness.md "Vehicle changes"). The
// autopilot is always configured from the nominal preset; the plant flies the changed one:
//   * payload: the mass is mass_scale times the preset's (the hover thrust the autopilot starts
//     from is the nominal one, so its velocity integrator has to find the difference);
//   * centre-of-mass offset (body x, y, m): the rotors sit at (x_i - dx, y_i - dy) around the new
//     centre of mass, so equal thrusts pitch or roll the vehicle and the mixer's allocation is off;
//   * inertia: each principal moment times inertia_scale_i;
//   * motors: both time constants times motor_time_constant_scale (slower ESCs, heavier props);
//   * loss of effectiveness: from `time` on, rotor `rotor` gives (1 - loss) of the thrust (and
//     reaction torque) its command asks for at every command (a chipped propeller), unlike
//     RotorFault's cap, which only limits the largest command;
//   * battery sag: the thrust of every rotor per command falls linearly from 1 at start_time to
//     (1 - loss) at end_time and stays there (a voltage falling over the flight; PX4 compensates
//     with THR_MDL_FAC and battery scaling, which this autopilot does not have).
// All off by default; validate() names the field it rejects.
#pragma once

#include <Eigen/Core>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/sim/plant_params.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

struct RotorLoss {
  int rotor = -1;     ///< 0..3 (plant numbering), -1 = none
  double loss = 0.0;  ///< fraction of thrust lost, in [0, 1)
  double time = 0.0;  ///< s, from then on
};

struct BatterySag {
  double loss = 0.0;        ///< fraction of thrust per command lost at end_time, in [0, 1); 0: none
  double start_time = 0.0;  ///< s
  double end_time = 0.0;    ///< s, > start_time when loss > 0
};

struct VehicleChange {
  double mass_scale = 1.0;                           ///< > 0
  Vec3<double> inertia_scale = Vec3<double>::Ones();  ///< > 0 each
  Eigen::Vector2d com_offset = Eigen::Vector2d::Zero();  ///< body FRD x, y, m
  double motor_time_constant_scale = 1.0;            ///< > 0
  RotorLoss rotor_loss{};
  BatterySag battery_sag{};
};

inline ConfigError validate(const VehicleChange& c) noexcept {
  if (auto e = check_positive(c.mass_scale, "change.mass_scale")) return e;
  for (int i = 0; i < 3; ++i)
    if (auto e = check_positive(c.inertia_scale[i], "change.inertia_scale")) return e;
  if (!all_finite(c.com_offset))
    return config_error(ErrorCode::non_finite, "change.com_offset", "must be finite");
  if (auto e = check_positive(c.motor_time_constant_scale, "change.motor_time_constant_scale"))
    return e;
  const RotorLoss& l = c.rotor_loss;
  if (l.rotor < -1 || l.rotor > 3)
    return config_error(ErrorCode::out_of_range, "change.rotor_loss.rotor",
                        "must be -1 (none) or 0..3");
  if (!all_finite(l.loss))
    return config_error(ErrorCode::non_finite, "change.rotor_loss.loss", "must be finite");
  if (!(l.loss >= 0.0 && l.loss < 1.0))
    return config_error(ErrorCode::out_of_range, "change.rotor_loss.loss", "must be in [0, 1)");
  if (!all_finite(l.time))
    return config_error(ErrorCode::non_finite, "change.rotor_loss.time", "must be finite");
  const BatterySag& b = c.battery_sag;
  if (!all_finite(b.loss))
    return config_error(ErrorCode::non_finite, "change.battery_sag.loss", "must be finite");
  if (!(b.loss >= 0.0 && b.loss < 1.0))
    return config_error(ErrorCode::out_of_range, "change.battery_sag.loss", "must be in [0, 1)");
  if (!all_finite(b.start_time))
    return config_error(ErrorCode::non_finite, "change.battery_sag.start_time", "must be finite");
  if (!all_finite(b.end_time))
    return config_error(ErrorCode::non_finite, "change.battery_sag.end_time", "must be finite");
  if (b.loss > 0.0 && !(b.end_time > b.start_time))
    return config_error(ErrorCode::inconsistent, "change.battery_sag.end_time",
                        "must be > start_time");
  return config_ok();
}

/// The plant actually flown: `nominal` with the time-invariant changes applied.
inline PlantParams changed_plant(const PlantParams& nominal, const VehicleChange& c) noexcept {
  PlantParams p = nominal;
  p.mass *= c.mass_scale;
  p.inertia = p.inertia.cwiseProduct(c.inertia_scale);
  for (int i = 0; i < 4; ++i) {
    p.rotor_x[i] -= c.com_offset.x();
    p.rotor_y[i] -= c.com_offset.y();
  }
  p.motor_time_constant_up *= c.motor_time_constant_scale;
  p.motor_time_constant_down *= c.motor_time_constant_scale;
  return p;
}

/// True when the change varies in time (rotor loss or battery sag), i.e. when the simulation
/// must update the plant's rotor efficiency every period.
inline bool time_varying(const VehicleChange& c) noexcept {
  return c.rotor_loss.rotor >= 0 || c.battery_sag.loss > 0.0;
}

/// Thrust per command of each rotor at time t, as a fraction of the nominal (1: unchanged).
inline Vec4<double> rotor_efficiency(const VehicleChange& c, double t) noexcept {
  double battery = 1.0;
  const BatterySag& b = c.battery_sag;
  if (b.loss > 0.0 && t > b.start_time) {
    const double f = t >= b.end_time ? 1.0 : (t - b.start_time) / (b.end_time - b.start_time);
    battery = 1.0 - b.loss * f;
  }
  Vec4<double> eta = Vec4<double>::Constant(battery);
  if (c.rotor_loss.rotor >= 0 && t >= c.rotor_loss.time)
    eta[c.rotor_loss.rotor] *= 1.0 - c.rotor_loss.loss;
  return eta;
}

}  // namespace rcac::vehicle
