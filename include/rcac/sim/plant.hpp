// The reference quadcopter plant: a 6-DOF rigid body with four lagged rotors, drag, wind and
// ground contact, integrated with fixed-step RK4. Model equations: docs/quadcopter.md "Plant".
//
// Per step (fixed-size Eigen only, no allocation, no exceptions):
//   1. the command is sanitised (NaN -> 0 and motor off; clamped to [0, 1]) and mapped to the
//      rotor's target (rotor speed through PlantParams::rotor_command_map, or thrust);
//   2. the rotor lag is solved exactly over the step (zero-order-hold command, first-order lag
//      with the up or down time constant) and sampled at t, t + dt/2, t + dt;
//   3. the rigid body is advanced by one RK4 step using those rotor loads, the quaternion is
//      renormalised;
//   4. ground contact is applied (z = 0 is the ground, NED, vehicle above it has z < 0).
#pragma once

#include <cmath>
#include <cstdint>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/sim/plant_params.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

struct PlantState {
  Vec3<double> position = Vec3<double>::Zero();      ///< world NED, m (z = 0 is the ground)
  Vec3<double> velocity = Vec3<double>::Zero();      ///< world NED, m/s
  Quat<double> attitude = Quat<double>::Identity();  ///< body FRD -> world NED, unit
  Vec3<double> rates = Vec3<double>::Zero();         ///< body FRD, rad/s
  /// Lagged actuator state of each rotor: rotor speed (rad/s) for ThrustModel::quadratic,
  /// thrust (N) for ThrustModel::linear. Plant::rotor_state_for() converts from normalised thrust.
  Vec4<double> rotors = Vec4<double>::Zero();
};

class Plant {
 public:
  Plant() noexcept { (void)configure(x500()); }

  /// Validates and adopts `params` (see validate()) and resets to rest on the ground at the
  /// origin with the rotors stopped. On error nothing changes.
  ConfigError configure(const PlantParams& params) noexcept {
    if (auto e = validate(params)) return e;
    p_ = params;
    t_max_ = max_rotor_thrust(p_);
    inv_inertia_ = p_.inertia.cwiseInverse();
    decay(p_.motor_time_constant_up, up_half_, up_full_);
    decay(p_.motor_time_constant_down, down_half_, down_full_);
    reset(PlantState{});
    return config_ok();
  }

  const PlantParams& params() const noexcept { return p_; }

  /// Sets the state and the clock (t = 0). A state at or below the ground (z >= 0) is put at rest
  /// on it: z = 0, zero velocity and rates, attitude levelled keeping the heading (the landing
  /// gear sits flat). The attitude is normalised; rotor states are clamped to their range.
  void reset(const PlantState& state) noexcept {
    s_ = state;
    s_.attitude.normalize();
    for (int i = 0; i < 4; ++i) {
      const double hi = p_.thrust_model == ThrustModel::quadratic ? p_.max_rotor_speed : t_max_;
      const double r = s_.rotors[i];
      s_.rotors[i] = !(r >= 0.0) ? 0.0 : (r > hi ? hi : r);
    }
    time_ = 0.0;
    nan_commands_ = 0;
    command_.setZero();
    touchdown_velocity_.setZero();
    landed_ = !(s_.position.z() < 0.0);
    if (landed_) rest_on_ground(s_);
    acceleration_.setZero();
    if (!landed_) acceleration_ = derivative(rigid(), load_at(s_.rotors)).v;
  }

  /// Sets each rotor's thrust (and reaction torque) per actuator state as a fraction of the
  /// model's, from the next step on: a loss of effectiveness or a sagging battery
  /// (vehicle_change.hpp). Entries are clamped to [0, 1]; a NaN entry leaves that rotor as it was.
  /// configure() and reset() keep it; 1 (the default) is the model bit for bit.
  void set_rotor_efficiency(const Vec4<double>& eta) noexcept {
    for (int i = 0; i < 4; ++i) {
      const double e = eta[i];
      if (std::isnan(e)) continue;
      efficiency_[i] = e < 0.0 ? 0.0 : (e > 1.0 ? 1.0 : e);
    }
  }
  const Vec4<double>& rotor_efficiency() const noexcept { return efficiency_; }

  /// Sets the wind (world NED, m/s) felt by the drag from the next step on; see wind.hpp.
  void set_wind(const Vec3<double>& wind_world) noexcept { wind_ = wind_world; }

  /// Advances the plant by dt with the rotor commands u (normalised, types.hpp). A NaN entry is
  /// treated as 0 and the motor is cut (target speed or thrust 0, as an ESC does on an invalid
  /// signal), counted in nan_commands(); every entry is clamped to [0, 1] (+inf -> 1).
  void step(const RotorCommand<double>& u) noexcept {
    bool cut[4];
    for (int i = 0; i < 4; ++i) {
      const double c = u[i];
      cut[i] = std::isnan(c);
      if (cut[i]) ++nan_commands_;
      command_[i] = !(c >= 0.0) ? 0.0 : (c > 1.0 ? 1.0 : c);
    }
    // Exact first-order lag under a held command: s(h) = s_c + (s0 - s_c) exp(-h / tau), with
    // tau_up when s_c > s0 else tau_down; the solution is monotonic, so tau never switches
    // within the step (docs/quadcopter.md "Rotors").
    Vec4<double> target, mid, end;
    for (int i = 0; i < 4; ++i) {
      // A NaN command stops the motor (target 0) under every map; with the linear_speed map a
      // command of 0 idles at min_rotor_speed instead (the ESC is armed and the signal valid).
      target[i] = p_.thrust_model == ThrustModel::quadratic
                      ? (cut[i] ? 0.0 : commanded_rotor_speed(p_, command_[i]))
                      : t_max_ * command_[i];
      const double s0 = s_.rotors[i];
      const bool up = target[i] > s0;
      const double dev = s0 - target[i];
      mid[i] = target[i] + dev * (up ? up_half_ : down_half_);
      end[i] = target[i] + dev * (up ? up_full_ : down_full_);
    }
    const Load l0 = load_at(s_.rotors), l1 = load_at(mid), l2 = load_at(end);

    const Rigid x0 = rigid();
    const double h = p_.dt;
    const Rigid k1 = derivative(x0, l0);
    const Rigid k2 = derivative(x0.plus(k1, 0.5 * h), l1);
    const Rigid k3 = derivative(x0.plus(k2, 0.5 * h), l1);
    const Rigid k4 = derivative(x0.plus(k3, h), l2);
    Rigid x1;
    x1.p = x0.p + (h / 6.0) * (k1.p + 2.0 * k2.p + 2.0 * k3.p + k4.p);
    x1.v = x0.v + (h / 6.0) * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v);
    x1.q = x0.q + (h / 6.0) * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
    x1.w = x0.w + (h / 6.0) * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w);
    x1.q.normalize();

    const Vec3<double> v0 = s_.velocity;
    s_.rotors = end;
    s_.position = x1.p;
    s_.velocity = x1.v;
    s_.attitude = Quat<double>(x1.q[0], x1.q[1], x1.q[2], x1.q[3]);
    s_.rates = x1.w;

    // Ground contact: a kinematic, perfectly inelastic, sticking constraint. Testing the
    // position after the step (not a contact force) means no penetration at any speed and no
    // stiff spring to bounce. While landed the unconstrained step is tried and kept only if it
    // leaves the ground (z < 0), i.e. when the net vertical force points up.
    if (landed_) {
      if (s_.position.z() < 0.0) {
        landed_ = false;
      } else {
        s_.position = x0.p;
        s_.attitude = Quat<double>(x0.q[0], x0.q[1], x0.q[2], x0.q[3]);
        s_.velocity.setZero();
        s_.rates.setZero();
      }
    } else if (s_.position.z() > 0.0) {
      landed_ = true;
      touchdown_velocity_ = s_.velocity;
      rest_on_ground(s_);
    }
    acceleration_ = (s_.velocity - v0) / h;
    time_ += h;
  }

  const PlantState& state() const noexcept { return s_; }
  double time() const noexcept { return time_; }
  /// True while the vehicle rests on the ground (z = 0, held by the contact constraint).
  bool landed() const noexcept { return landed_; }
  /// Velocity (world NED, m/s) at the end of the step of the last touchdown, before the ground
  /// stopped the vehicle (zero before any touchdown): its z is the impact speed.
  const Vec3<double>& touchdown_velocity() const noexcept { return touchdown_velocity_; }

  /// True acceleration over the last step, world NED, m/s^2: (v(t) - v(t - dt)) / dt, which is
  /// RK4's weighted mean of the stage accelerations and includes the ground reaction (0 at rest;
  /// one large sample at touchdown). After reset(): the instantaneous value.
  const Vec3<double>& acceleration() const noexcept { return acceleration_; }

  /// What an ideal accelerometer reads: specific force a - g, in body FRD, m/s^2 (at rest on the
  /// ground (0, 0, -g) for a level vehicle).
  Vec3<double> specific_force() const noexcept {
    return s_.attitude.conjugate() * (acceleration_ - Vec3<double>(0.0, 0.0, p_.gravity));
  }

  /// Thrust of each rotor now, N.
  Vec4<double> rotor_thrusts() const noexcept {
    Vec4<double> t;
    for (int i = 0; i < 4; ++i) t[i] = efficiency_[i] * thrust_of(s_.rotors[i]);
    return t;
  }
  /// Total rotor moment now (geometry + reaction torque; no drag), body FRD, N m.
  Vec3<double> rotor_moment() const noexcept { return load_at(s_.rotors).moment; }
  /// The sanitised command applied in the last step.
  const RotorCommand<double>& applied_command() const noexcept { return command_; }
  /// Number of NaN command entries seen since reset().
  std::uint64_t nan_commands() const noexcept { return nan_commands_; }

  double max_thrust() const noexcept { return t_max_; }
  /// Normalised per-rotor command whose steady thrust balances gravity (plant_params.hpp
  /// hover_command()): m g / (4 T_max) when thrust is linear in the command (sqrt map, linear
  /// model), the inverse of the speed map otherwise.
  double hover_command() const noexcept { return vehicle::hover_command(p_); }
  /// Actuator state (PlantState::rotors) a held command u[i] settles to: the commanded rotor
  /// speed (quadratic model, through the command map) or the thrust u[i] T_max (linear model).
  /// With the sqrt map and the linear model the steady thrust is u[i] T_max.
  Vec4<double> rotor_state_for(const RotorCommand<double>& u) const noexcept {
    Vec4<double> s;
    for (int i = 0; i < 4; ++i) {
      const double c = !(u[i] >= 0.0) ? 0.0 : (u[i] > 1.0 ? 1.0 : u[i]);
      s[i] = p_.thrust_model == ThrustModel::quadratic ? commanded_rotor_speed(p_, c)
                                                       : t_max_ * c;
    }
    return s;
  }
  RotorGeometry<double> geometry() const noexcept { return vehicle::geometry(p_); }

 private:
  // Rigid-body part of the state; the quaternion as (w, x, y, z) so RK4 can add derivatives.
  struct Rigid {
    Vec3<double> p, v, w;
    Vec4<double> q;
    Rigid plus(const Rigid& d, double h) const noexcept {
      return Rigid{p + h * d.p, v + h * d.v, w + h * d.w, q + h * d.q};
    }
  };
  // Rotor loads: depend only on the rotor states, so they are computed once per RK4 stage time.
  struct Load {
    double thrust;        // sum of rotor thrusts, N, along -z_body
    Vec3<double> moment;  // body FRD, N m
    double speed_sum;     // sum of rotor speeds, rad/s (rotor drag)
  };

  // exp(-h / tau) for h = dt/2 and dt; tau = 0 means no lag (the state jumps to the command).
  void decay(double tau, double& half, double& full) const noexcept {
    half = tau > 0.0 ? std::exp(-0.5 * p_.dt / tau) : 0.0;
    full = half * half;
  }

  double thrust_of(double s) const noexcept {
    return p_.thrust_model == ThrustModel::quadratic ? p_.thrust_coefficient * s * s : s;
  }

  Load load_at(const Vec4<double>& rotors) const noexcept {
    Load l{0.0, Vec3<double>::Zero(), 0.0};
    for (int i = 0; i < 4; ++i) {
      const double t = efficiency_[i] * thrust_of(rotors[i]);
      const double q = p_.yaw_torque_model == YawTorqueModel::thrust
                           ? p_.yaw_moment_per_thrust * t
                           : efficiency_[i] * p_.yaw_moment_per_thrust * t_max_ * command_[i];
      l.thrust += t;
      l.moment += Vec3<double>(-p_.rotor_y[i] * t, p_.rotor_x[i] * t, p_.rotor_spin[i] * q);
      l.speed_sum += rotors[i];
    }
    return l;
  }

  Rigid rigid() const noexcept {
    const auto& q = s_.attitude;
    return Rigid{s_.position, s_.velocity, s_.rates, Vec4<double>(q.w(), q.x(), q.y(), q.z())};
  }

  // Equations of motion, docs/quadcopter.md "Rigid body":
  //   p' = v
  //   m v' = R (0, 0, -T) + m g e_z - c_l v_a - c_q |v_a| v_a + R F_rotor_drag,  v_a = v - wind
  //   q' = 1/2 q (x) (0, omega)
  //   J omega' = tau - omega x J omega - c_w omega
  Rigid derivative(const Rigid& x, const Load& l) const noexcept {
    const Quat<double> q = Quat<double>(x.q[0], x.q[1], x.q[2], x.q[3]).normalized();
    const Eigen::Matrix3d R = q.toRotationMatrix();
    const Vec3<double> va = x.v - wind_;
    Vec3<double> f = -l.thrust * R.col(2) - p_.linear_drag * va - p_.quadratic_drag * va.norm() * va;
    if (p_.rotor_drag > 0.0) {
      const Vec3<double> vb = R.transpose() * va;
      const double c = -p_.rotor_drag * l.speed_sum;
      f += R.col(0) * (c * vb.x()) + R.col(1) * (c * vb.y());
    }
    Rigid d;
    d.p = x.v;
    d.v = f / p_.mass + Vec3<double>(0.0, 0.0, p_.gravity);
    const double qw = x.q[0], qx = x.q[1], qy = x.q[2], qz = x.q[3];
    const double a = x.w.x(), b = x.w.y(), c = x.w.z();
    d.q = 0.5 * Vec4<double>(-qx * a - qy * b - qz * c, qw * a + qy * c - qz * b,
                             qw * b + qz * a - qx * c, qw * c + qx * b - qy * a);
    const Vec3<double> Jw = p_.inertia.cwiseProduct(x.w);
    d.w = inv_inertia_.cwiseProduct(l.moment - x.w.cross(Jw) - p_.angular_drag * x.w);
    return d;
  }

  static void rest_on_ground(PlantState& s) noexcept {
    s.position.z() = 0.0;
    s.velocity.setZero();
    s.rates.setZero();
    // Keep the heading: yaw of the body x axis projected on the horizontal plane.
    const Vec3<double> fwd = s.attitude * Vec3<double>::UnitX();
    const double yaw = std::atan2(fwd.y(), fwd.x());
    s.attitude = Quat<double>(Eigen::AngleAxisd(yaw, Vec3<double>::UnitZ()));
  }

  PlantParams p_;
  PlantState s_;
  Vec3<double> wind_ = Vec3<double>::Zero();
  Vec4<double> efficiency_ = Vec4<double>::Ones();
  Vec3<double> inv_inertia_ = Vec3<double>::Ones();
  Vec3<double> acceleration_ = Vec3<double>::Zero();
  RotorCommand<double> command_ = RotorCommand<double>::Zero();
  double t_max_ = 1.0;
  double up_half_ = 0.0, up_full_ = 0.0, down_half_ = 0.0, down_full_ = 0.0;
  double time_ = 0.0;
  std::uint64_t nan_commands_ = 0;
  bool landed_ = true;
  Vec3<double> touchdown_velocity_ = Vec3<double>::Zero();
};

}  // namespace rcac::vehicle
