// Outer loop: G_r (position P, speed-limited, velocity feedforward) -> velocity setpoint;
// G_v (velocity PID, D on the measured acceleration) -> acceleration setpoint -> normalised thrust
// vector with tilt limit and thrust limits, vertical first (docs/quadcopter.md
// "Autopilot / Position"). The equations are those of PX4's PositionControl; the code is ours.
//
// Acceleration -> thrust, hover-thrust scaled: the hover thrust h (normalised collective that
// balances gravity) is the only plant figure the outer loop needs, so its gains stay in SI units
// (1/s and m/s^2 per m/s) on any vehicle:
//   body z (unit, down in hover) = normalise(-a_x, -a_y, g), tilted at most tilt_max;
//   vertical thrust (NED)        = a_z h / g - h;  collective = that / body_z.z, >= thrust_min;
//   thrust vector                = collective body_z  (points where the vehicle is pushed).
#pragma once

#include <cmath>

#include "rcac/control/axis_loop.hpp"
#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

template <class Scalar>
struct PositionControlParams {
  // G_r, PX4 MPC_XY_P / MPC_Z_P, 1/s.
  Vec3<Scalar> position_p{Scalar(0.95), Scalar(0.95), Scalar(1.0)};
  // G_v, PX4 MPC_XY_VEL_P/I/D_ACC and MPC_Z_VEL_P/I/D_ACC, m/s^2 per m/s (per m, per m/s^2).
  Vec3<Scalar> velocity_p{Scalar(1.8), Scalar(1.8), Scalar(4.0)};
  Vec3<Scalar> velocity_i{Scalar(0.4), Scalar(0.4), Scalar(2.0)};
  Vec3<Scalar> velocity_d{Scalar(0.2), Scalar(0.2), Scalar(0.0)};
  /// |K_i integral(e_v)| per axis, m/s^2. PX4 bounds the vertical one by g; we do all three.
  Scalar velocity_integrator_limit = Scalar(9.80665);
  Scalar max_speed_xy = Scalar(12);    ///< PX4 MPC_XY_VEL_MAX, m/s (norm of the horizontal part)
  Scalar max_speed_up = Scalar(3);     ///< PX4 MPC_Z_VEL_MAX_UP, m/s
  Scalar max_speed_down = Scalar(1.5); ///< PX4 MPC_Z_VEL_MAX_DN, m/s
  Scalar hover_thrust = Scalar(0.5);   ///< PX4 MPC_THR_HOVER; set it from the plant (hover_thrust())
  Scalar thrust_min = Scalar(0.12);    ///< PX4 MPC_THR_MIN, normalised collective
  Scalar thrust_max = Scalar(1.0);     ///< PX4 MPC_THR_MAX
  Scalar thrust_xy_margin = Scalar(0.3);  ///< PX4 MPC_THR_XY_MARG: horizontal thrust kept when z saturates
  Scalar tilt_max = Scalar(0.78539816339744831);  ///< PX4 MPC_TILTMAX_AIR 45 deg, rad, in (0, pi/2)
  Scalar gravity = Scalar(9.80665);    ///< m/s^2
  Scalar alpha_position = Scalar(1);   ///< alpha of G_r
  Scalar alpha_velocity = Scalar(1);   ///< alpha of G_v
  Scalar position_dt = Scalar(0.01);   ///< s (the autopilot sets it from its loop rates)
  Scalar velocity_dt = Scalar(0.01);   ///< s (idem)
};

/// Normalised collective that hovers a vehicle of `mass` kg: m g / (4 T_max).
template <class Scalar>
Scalar hover_thrust(Scalar mass, Scalar gravity, const RotorGeometry<Scalar>& g) noexcept {
  return mass * gravity / (Scalar(4) * g.max_thrust);
}

/// cos and sin of the tilt limit, computed once at configure() rather than every tick.
template <class Scalar>
struct TiltLimit {
  Scalar cos_max = Scalar(1);
  Scalar sin_max = Scalar(0);
  static TiltLimit of(Scalar max_angle) noexcept { return {std::cos(max_angle), std::sin(max_angle)}; }
};

/// Turns `unit` (a unit vector) towards `up` so that the angle between them is at most the limit's,
/// keeping the azimuth. Returns true when it had to.
template <class Scalar>
bool limit_tilt(Vec3<Scalar>& unit_dir, const Vec3<Scalar>& up, const TiltLimit<Scalar>& limit) noexcept {
  const Scalar c = unit_dir.dot(up);
  // angle > max_angle <=> cos(angle) < cos(max_angle), both angles in [0, pi].
  if (!(c < limit.cos_max)) return false;
  Vec3<Scalar> side = unit_dir - c * up;
  // Straight down the azimuth is undefined; any horizontal direction serves.
  if (side.squaredNorm() < Scalar(1e-12)) side = Vec3<Scalar>::UnitX();
  unit_dir = limit.cos_max * up + limit.sin_max * unit(side);
  return true;
}

/// The same for a limit angle in (0, pi), rad.
template <class Scalar>
bool limit_tilt(Vec3<Scalar>& unit_dir, const Vec3<Scalar>& up, Scalar max_angle) noexcept {
  return limit_tilt(unit_dir, up, TiltLimit<Scalar>::of(max_angle));
}

template <class Scalar>
struct ThrustResult {
  Vec3<Scalar> thrust = Vec3<Scalar>::Zero();            ///< world NED, normalised
  Vec3<Scalar> acceleration = Vec3<Scalar>::Zero();      ///< what `thrust` produces, m/s^2
  bool limited_xy = false;  ///< the horizontal acceleration was cut (tilt or thrust limit)
  bool limited_z = false;   ///< the vertical acceleration was cut (thrust limits)
};

/// What acceleration_to_thrust derives from its parameters, computed once (PositionControl does
/// so at configure()): no trigonometry and fewer divisions per tick.
template <class Scalar>
struct ThrustMap {
  TiltLimit<Scalar> tilt{};
  Scalar hover_per_g = Scalar(0);  ///< h / g
  Scalar g_per_hover = Scalar(0);  ///< g / h
  static ThrustMap of(const PositionControlParams<Scalar>& p) noexcept {
    return {TiltLimit<Scalar>::of(p.tilt_max), p.hover_thrust / p.gravity, p.gravity / p.hover_thrust};
  }
};

/// Acceleration setpoint -> thrust vector with PX4's limits and vertical priority.
template <class Scalar>
ThrustResult<Scalar> acceleration_to_thrust(const Vec3<Scalar>& a, const PositionControlParams<Scalar>& p,
                                            const ThrustMap<Scalar>& m) noexcept {
  ThrustResult<Scalar> r;
  const Scalar g = p.gravity;
  const Scalar h = p.hover_thrust;
  Vec3<Scalar> body_z = unit(Vec3<Scalar>(-a.x(), -a.y(), g));
  const Vec3<Scalar> down = Vec3<Scalar>::UnitZ();
  r.limited_xy = limit_tilt(body_z, down, m.tilt);
  const Scalar vertical = a.z() * m.hover_per_g - h;  // NED: negative is up
  Scalar collective = vertical / body_z.z();          // tilt < 90 deg keeps body_z.z > 0
  if (collective > -p.thrust_min) {
    collective = -p.thrust_min;
    r.limited_z = true;
  }
  r.thrust = collective * body_z;
  // Vertical first, but keep thrust_xy_margin of horizontal authority when there is a demand.
  const Scalar max_sq = p.thrust_max * p.thrust_max;
  Scalar xy = r.thrust.template head<2>().norm();
  const Scalar kept_xy = xy < p.thrust_xy_margin ? xy : p.thrust_xy_margin;
  const Scalar z_max = std::sqrt(max_sq - kept_xy * kept_xy);
  if (r.thrust.z() < -z_max) {
    r.thrust.z() = -z_max;
    r.limited_z = true;
  }
  const Scalar xy_room_sq = max_sq - r.thrust.z() * r.thrust.z();
  const Scalar xy_max = xy_room_sq > Scalar(0) ? std::sqrt(xy_room_sq) : Scalar(0);
  if (xy > xy_max) {
    r.thrust.template head<2>() *= xy_max / xy;
    xy = xy_max;
    r.limited_xy = true;
  }
  // Invert the unsaturated map above (thrust_xy = -a_xy thrust_z / g, thrust_z = a_z h/g - h), so
  // the result equals `a` whenever nothing was limited.
  const Scalar tz = r.thrust.z();
  r.acceleration.z() = (tz + h) * m.g_per_hover;
  if (r.limited_xy) {
    const Scalar k = -g / tz;
    r.acceleration.x() = r.thrust.x() * k;
    r.acceleration.y() = r.thrust.y() * k;
  } else {
    r.acceleration.x() = a.x();
    r.acceleration.y() = a.y();
  }
  if (!r.limited_z) r.acceleration.z() = a.z();
  return r;
}

/// The same, deriving the map from `p` on every call.
template <class Scalar>
ThrustResult<Scalar> acceleration_to_thrust(const Vec3<Scalar>& a,
                                            const PositionControlParams<Scalar>& p) noexcept {
  return acceleration_to_thrust(a, p, ThrustMap<Scalar>::of(p));
}

/// G_r and G_v, each a three-axis use of the layer-2 loop block.
template <class Scalar, class PositionAugmentation = control::NoAugmentation<Scalar>,
          class VelocityAugmentation = control::NoAugmentation<Scalar>>
class PositionControl {
 public:
  using Params = PositionControlParams<Scalar>;
  using PositionLoop = control::AxisLoop3<Scalar, PositionAugmentation>;
  using VelocityLoop = control::AxisLoop3<Scalar, VelocityAugmentation>;

  /// Checks every rule of Params; names the field that fails. configure() calls it first, so a
  /// rejected set leaves the controller as it was.
  static ConfigError validate(const Params& p) noexcept {
    if (auto e = check_nonnegative(p.position_p, "position_p")) return e;
    if (auto e = check_nonnegative(p.velocity_p, "velocity_p")) return e;
    if (auto e = check_nonnegative(p.velocity_i, "velocity_i")) return e;
    if (auto e = check_nonnegative(p.velocity_d, "velocity_d")) return e;
    if (auto e = check_positive(p.velocity_integrator_limit, "velocity_integrator_limit")) return e;
    if (auto e = check_positive(p.max_speed_xy, "max_speed_xy")) return e;
    if (auto e = check_positive(p.max_speed_up, "max_speed_up")) return e;
    if (auto e = check_positive(p.max_speed_down, "max_speed_down")) return e;
    if (auto e = check_positive(p.hover_thrust, "hover_thrust")) return e;
    if (auto e = check_positive(p.thrust_min, "thrust_min")) return e;
    if (auto e = check_positive(p.thrust_max, "thrust_max")) return e;
    if (auto e = check_positive(p.gravity, "gravity")) return e;
    if (auto e = check_positive(p.position_dt, "position_dt")) return e;
    if (auto e = check_positive(p.velocity_dt, "velocity_dt")) return e;
    if (auto e = check_nonnegative(p.thrust_xy_margin, "thrust_xy_margin")) return e;
    if (auto e = check_nonnegative(p.alpha_position, "alpha_position")) return e;
    if (auto e = check_nonnegative(p.alpha_velocity, "alpha_velocity")) return e;
    if (p.thrust_max > Scalar(1))
      return config_error(ErrorCode::out_of_range, "thrust_max", "must be <= 1");
    // Hover must be reachable with room both ways, or the vertical loop cannot work.
    if (!(p.thrust_min < p.hover_thrust && p.hover_thrust < p.thrust_max))
      return config_error(ErrorCode::inconsistent, "hover_thrust",
                          "must lie strictly between thrust_min and thrust_max");
    if (!(p.thrust_xy_margin < p.thrust_max))
      return config_error(ErrorCode::inconsistent, "thrust_xy_margin", "must be < thrust_max");
    if (!all_finite(p.tilt_max) || !(p.tilt_max > Scalar(0)) ||
        !(p.tilt_max < Scalar(0.5) * Scalar(EIGEN_PI)))
      return config_error(ErrorCode::out_of_range, "tilt_max", "must be in (0, pi/2) rad");
    return config_ok();
  }

  ConfigError configure(const Params& p) noexcept {
    if (auto e = validate(p)) return e;

    std::array<control::AxisLoopParams<Scalar>, 3> r{}, v{};
    const Scalar g = p.gravity;
    const Scalar a_xy = g * std::tan(p.tilt_max);
    for (int i = 0; i < 3; ++i) {
      auto& a = r[static_cast<std::size_t>(i)];
      a.kp = p.position_p[i];
      a.alpha = p.alpha_position;
      a.dt = p.position_dt;
      a.output_min = i == 2 ? -p.max_speed_up : -p.max_speed_xy;
      a.output_max = i == 2 ? p.max_speed_down : p.max_speed_xy;
      auto& b = v[static_cast<std::size_t>(i)];
      b.kp = p.velocity_p[i];
      b.ki = p.velocity_i[i];
      b.kd = p.velocity_d[i];
      b.integrator_limit = p.velocity_integrator_limit;
      b.alpha = p.alpha_velocity;
      b.dt = p.velocity_dt;
      // Per-axis bounds of what the thrust limits can deliver: g tan(tilt_max) horizontally at
      // hover thrust, and the vertical range of [thrust_min, thrust_max] (NED: up is negative).
      b.output_min = i == 2 ? g * (Scalar(1) - p.thrust_max / p.hover_thrust) : -a_xy;
      b.output_max = i == 2 ? g * (Scalar(1) - p.thrust_min / p.hover_thrust) : a_xy;
    }
    static_cast<void>(position_loop_.configure(r));
    static_cast<void>(velocity_loop_.configure(v));
    params_ = p;
    thrust_map_ = ThrustMap<Scalar>::of(p);
    reset();
    return config_ok();
  }

  void reset() noexcept {
    position_loop_.reset();
    velocity_loop_.reset();
    velocity_setpoint_.setZero();
    result_ = ThrustResult<Scalar>{};
    result_.thrust = Vec3<Scalar>(Scalar(0), Scalar(0), -params_.hover_thrust);
  }

  /// G_r: velocity setpoint (world NED, m/s) = K_p (p_sp - p) + v_ff, limited per axis and in
  /// horizontal norm to max_speed_xy.
  Vec3<Scalar> update_position(const Estimate<Scalar>& est, const TrajectorySetpoint<Scalar>& sp,
                               bool landed) noexcept {
    Vec3<Scalar> v = position_loop_.step(sp.position, est.position, Vec3<Scalar>::Zero(),
                                         sp.velocity, landed);
    const Scalar xy = v.template head<2>().norm();
    if (xy > params_.max_speed_xy) {
      v.template head<2>() *= params_.max_speed_xy / xy;
      position_loop_.report_applied(v);
    }
    velocity_setpoint_ = v;
    return v;
  }

  /// G_v then the thrust limits: normalised thrust vector (world NED). a_ff: acceleration
  /// feedforward, m/s^2.
  Vec3<Scalar> update_velocity(const Estimate<Scalar>& est, const Vec3<Scalar>& velocity_sp,
                               const Vec3<Scalar>& a_ff, bool landed) noexcept {
    const Vec3<Scalar> a =
        velocity_loop_.step(velocity_sp, est.velocity, est.acceleration, a_ff, landed);
    if (!velocity_loop_.axis(0).state().valid || !velocity_loop_.axis(1).state().valid ||
        !velocity_loop_.axis(2).state().valid) {
      return result_.thrust;  // dropout: hold the last thrust vector
    }
    result_ = acceleration_to_thrust(a, params_, thrust_map_);
    // Only report when a limit acted, so that rounding in the inverse map never counts as
    // saturation.
    if (result_.limited_xy || result_.limited_z) {
      Vec3<Scalar> applied = a;
      if (result_.limited_xy) applied.template head<2>() = result_.acceleration.template head<2>();
      if (result_.limited_z) applied.z() = result_.acceleration.z();
      velocity_loop_.report_applied(applied);
    }
    return result_.thrust;
  }

  PositionLoop& position_loop() noexcept { return position_loop_; }
  VelocityLoop& velocity_loop() noexcept { return velocity_loop_; }
  const PositionLoop& position_loop() const noexcept { return position_loop_; }
  const VelocityLoop& velocity_loop() const noexcept { return velocity_loop_; }
  const Params& params() const noexcept { return params_; }
  const Vec3<Scalar>& velocity_setpoint() const noexcept { return velocity_setpoint_; }
  const ThrustResult<Scalar>& thrust() const noexcept { return result_; }

 private:
  Params params_{};
  PositionLoop position_loop_{};
  VelocityLoop velocity_loop_{};
  Vec3<Scalar> velocity_setpoint_ = Vec3<Scalar>::Zero();
  ThrustResult<Scalar> result_{};
  ThrustMap<Scalar> thrust_map_{};
};

}  // namespace rcac::vehicle
