// Simulated sensors: what the autopilot sees is the plant's truth plus white Gaussian noise
// (no estimator in the loop). Models and defaults: docs/quadcopter.md "Sensors".
//
//   gyro         = omega + b + n_g,        n_g ~ N(0, gyro_noise^2 I)      (body FRD, rad/s)
//   attitude     = q (x) exp(delta / 2),   delta ~ N(0, attitude_noise^2 I) (body-frame rotation)
//   position     = p + n_p,  velocity = v + n_v,  acceleration = a + n_a     (world NED)
//
// Every measure() draws the same 15 normals in the same order whatever the noise levels, so a
// seed fixes the whole flight bit for bit (see random.hpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "rcac/core/error.hpp"
#include "rcac/core/params_schema.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/sim/plant.hpp"
#include "rcac/sim/random.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

struct SensorParams {
  double gyro_noise = 0.01;          ///< sigma per axis, rad/s (jMAVSim's gyro noise)
  Vec3<double> gyro_bias = Vec3<double>::Zero();  ///< constant, body FRD, rad/s
  double attitude_noise = 0.002;     ///< sigma per axis of the body-frame error angle, rad (chosen)
  double position_noise = 0.01;      ///< sigma per axis, m (chosen: an EKF-smoothed estimate)
  double velocity_noise = 0.02;      ///< sigma per axis, m/s (chosen)
  double acceleration_noise = 0.05;  ///< sigma per axis, m/s^2 (jMAVSim's accelerometer noise)
  std::uint64_t seed = 1;
};

/// The sensors' description (core/params_schema.hpp; sim/params_schema.hpp gathers the
/// simulator's).
template <class V, class P, std::enable_if_t<std::is_same<std::remove_const_t<P>, SensorParams>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds sigma = schema::nonnegative();
  v.field("gyro_noise", p.gyro_noise, Field{"rad/s", sigma, "standard deviation of the gyro noise per axis"});
  v.field("gyro_bias", p.gyro_bias, Field{"rad/s", schema::finite(), "constant gyro bias, body FRD"});
  v.field("attitude_noise", p.attitude_noise, Field{"rad", sigma, "standard deviation per axis of the attitude estimate's body-frame error angle"});
  v.field("position_noise", p.position_noise, Field{"m", sigma, "standard deviation of the position estimate per axis"});
  v.field("velocity_noise", p.velocity_noise, Field{"m/s", sigma, "standard deviation of the velocity estimate per axis"});
  v.field("acceleration_noise", p.acceleration_noise, Field{"m/s^2", sigma, "standard deviation of the accelerometer per axis"});
  v.field("seed", p.seed, Field{"", schema::finite(), "seed of the sensors' generator (any value)"});
}

/// Every field against its description's bounds; the error names the field ("gyro_noise").
inline ConfigError validate(const SensorParams& p) noexcept { return schema::validate(p).error; }

class Sensors {
 public:
  Sensors() noexcept { (void)configure(SensorParams{}); }

  /// Validates and adopts `params`, reseeding the generator with params.seed.
  ConfigError configure(const SensorParams& params) noexcept {
    if (auto e = validate(params)) return e;
    p_ = params;
    rng_.seed(p_.seed);
    return config_ok();
  }
  const SensorParams& params() const noexcept { return p_; }

  /// Restarts the noise sequence (a new flight with the same or another seed).
  void reseed(std::uint64_t seed) noexcept {
    p_.seed = seed;
    rng_.seed(seed);
  }

  Estimate<double> measure(const Plant& plant) noexcept {
    return measure(plant.state(), plant.acceleration(), plant.landed());
  }

  /// From a truth state and the true world acceleration (m/s^2).
  Estimate<double> measure(const PlantState& truth, const Vec3<double>& acceleration,
                           bool landed) noexcept {
    Estimate<double> e;
    e.rates = truth.rates + p_.gyro_bias + p_.gyro_noise * normal3();
    e.attitude = (truth.attitude * small_rotation(p_.attitude_noise * normal3())).normalized();
    e.position = truth.position + p_.position_noise * normal3();
    e.velocity = truth.velocity + p_.velocity_noise * normal3();
    e.acceleration = acceleration + p_.acceleration_noise * normal3();
    e.landed = landed;
    return e;
  }

  /// exp of a rotation vector (rad) as a unit quaternion.
  static Quat<double> small_rotation(const Vec3<double>& delta) noexcept {
    return rotation_exp(delta);
  }

 private:
  Vec3<double> normal3() noexcept {
    // Separate statements: the evaluation order of constructor arguments is unspecified.
    const double a = rng_.normal();
    const double b = rng_.normal();
    const double c = rng_.normal();
    return Vec3<double>(a, b, c);
  }

  SensorParams p_;
  Rng rng_;
};

}  // namespace rcac::vehicle
