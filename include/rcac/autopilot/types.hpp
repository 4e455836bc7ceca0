// Shared vocabulary of the reference vehicle (layer 3): what the plant exposes, what the autopilot
// reads and commands. Conventions as in PX4: world frame NED, body frame FRD, Hamilton quaternion
// q = (w, x, y, z) rotating body vectors into the world frame, SI units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace rcac::vehicle {

template <class Scalar>
using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
template <class Scalar>
using Vec4 = Eigen::Matrix<Scalar, 4, 1>;
template <class Scalar>
using Quat = Eigen::Quaternion<Scalar>;

/// v / |v| with one division and one square root (Eigen's normalized() divides each entry: on a
/// Cortex-M every division is ~14 non-pipelined cycles). A zero v is returned unchanged.
template <class Scalar, int N>
Eigen::Matrix<Scalar, N, 1> unit(const Eigen::Matrix<Scalar, N, 1>& v) noexcept {
  const Scalar n2 = v.squaredNorm();
  return n2 > Scalar(0) ? Eigen::Matrix<Scalar, N, 1>(v * (Scalar(1) / std::sqrt(n2))) : v;
}

/// q / |q|, as unit() for vectors.
template <class Scalar>
Quat<Scalar> unit(const Quat<Scalar>& q) noexcept {
  Quat<Scalar> r = q;
  r.coeffs() = unit<Scalar, 4>(q.coeffs());
  return r;
}

/// exp of a rotation vector (rad, the rotation's axis times its angle) as a unit quaternion.
template <class Scalar>
Quat<Scalar> rotation_exp(const Vec3<Scalar>& delta) noexcept {
  const Scalar angle = delta.norm();
  // sin(a/2)/a -> 1/2 as a -> 0; below 1e-8 the Taylor term a^2/48 is under 1 ulp of double.
  const Scalar k = angle > Scalar(1e-8) ? std::sin(Scalar(0.5) * angle) / angle : Scalar(0.5);
  return Quat<Scalar>(std::cos(Scalar(0.5) * angle), k * delta.x(), k * delta.y(), k * delta.z());
}

/// What the autopilot sees of the vehicle (truth + sensor noise; no estimator in the loop).
template <class Scalar>
struct Estimate {
  Vec3<Scalar> position = Vec3<Scalar>::Zero();      ///< world NED, m
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();      ///< world NED, m/s
  Vec3<Scalar> acceleration = Vec3<Scalar>::Zero();  ///< world NED, m/s^2 (for D on measurement)
  Quat<Scalar> attitude = Quat<Scalar>::Identity();  ///< body FRD -> world NED
  Vec3<Scalar> rates = Vec3<Scalar>::Zero();         ///< body FRD, rad/s (gyro)
  bool landed = true;                                ///< on the ground (no integration there)
};

/// What the mission planner asks of the position controller.
template <class Scalar>
struct TrajectorySetpoint {
  Vec3<Scalar> position = Vec3<Scalar>::Zero();      ///< world NED, m
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();      ///< feedforward, world NED, m/s
  Vec3<Scalar> acceleration = Vec3<Scalar>::Zero();  ///< feedforward, world NED, m/s^2
  Scalar yaw = Scalar(0);                            ///< rad
  Scalar yaw_rate = Scalar(0);                       ///< feedforward, rad/s
};

/// Quad-X geometry the mixer needs; the plant derives it from its parameters.
/// Rotor i sits at (x[i], y[i]) in the body frame (FRD). spin[i] is the sign of its reaction torque
/// about +z_body (+1: the rotor turns counter-clockwise seen from above and pushes the body to a
/// positive yaw). It produces at most max_thrust newtons and a reaction torque of
/// yaw_per_thrust * thrust (N m per N). Rotor numbering and positions: plant_params.hpp.
template <class Scalar>
struct RotorGeometry {
  Vec4<Scalar> x = Vec4<Scalar>::Zero();
  Vec4<Scalar> y = Vec4<Scalar>::Zero();
  Vec4<Scalar> spin = Vec4<Scalar>::Zero();
  Scalar max_thrust = Scalar(0);       ///< per rotor, N
  Scalar yaw_per_thrust = Scalar(0);   ///< reaction torque per newton of thrust, m
};

/// Rotor commands: normalised thrust of each rotor in [0, 1] (1 = max_thrust). The plant maps a
/// normalised thrust to its own actuator (rotor speed for quadratic rotors) and applies the lag.
template <class Scalar>
using RotorCommand = Vec4<Scalar>;

}  // namespace rcac::vehicle
