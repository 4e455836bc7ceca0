// quadcopter program: the parsed RCAC hyperparameter file (rcac_config.hpp) and its conversion
// to the library's AdaptiveParams for an autopilot of either precision.
#pragma once

#include <array>

#include "rcac_config.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"

namespace quadcopter {

struct RcacHyperparameters {
  /// Every value, in double (the file's precision). Each regressor's dt is only used where
  /// dt_from_loop is false.
  rcac::vehicle::AdaptiveParams<double> params{};
  /// [loop][axis], loops in the order position, velocity, attitude, rate: the regressor's dt is
  /// the period of its loop under the flown loop rates ("dt": "loop").
  std::array<std::array<bool, 3>, 4> dt_from_loop{};
};

namespace detail {
/// One augmentation's parameters in another precision.
template <class To, class From>
void cast_augmentation(To& out, const From& in) {
  using S = decltype(out.updater.rz);
  out.enabled = in.enabled;
  out.updater.p0 = in.updater.p0.template cast<S>();
  out.updater.theta0 = in.updater.theta0.template cast<S>();
  out.updater.rz = S(in.updater.rz);
  out.updater.ru = S(in.updater.ru);
  out.updater.lambda = S(in.updater.lambda);
  out.updater.filter = in.updater.filter.template cast<S>();
  out.updater.warmup = in.updater.warmup;
  out.regressor.dt = S(in.regressor.dt);
  out.regressor.integrator_limit = S(in.regressor.integrator_limit);
  out.deadzone.kind = in.deadzone.kind;
  out.deadzone.hard.s = S(in.deadzone.hard.s);
  out.deadzone.cubic.s1 = S(in.deadzone.cubic.s1);
  out.deadzone.cubic.a = S(in.deadzone.cubic.a);
  out.deadzone.smooth.s1 = S(in.deadzone.smooth.s1);
  out.deadzone.smooth.s2 = S(in.deadzone.smooth.s2);
  out.deadzone_in_cost = in.deadzone_in_cost;
  out.deadzone_in_regressor = in.deadzone_in_regressor;
  out.normalization.kind = in.normalization.kind;
  out.normalization.mu = S(in.normalization.mu);
  out.normalization.nu = S(in.normalization.nu);
  const auto& pi = in.protection;
  auto& po = out.protection;
  po.sigma_mod = pi.sigma_mod;
  po.leakage.sigma = S(pi.leakage.sigma);
  po.e_mod = pi.e_mod;
  po.e_modification.sigma = S(pi.e_modification.sigma);
  po.projection = pi.projection;
  po.box.lower = pi.box.lower.template cast<S>();
  po.box.upper = pi.box.upper.template cast<S>();
  po.covariance_bound = pi.covariance_bound;
  po.covariance.max = S(pi.covariance.max);
  po.covariance.min = S(pi.covariance.min);
  po.covariance.measure = pi.covariance.measure;
  po.covariance.action = pi.covariance.action;
  // The plausibility gate is not in the file format (a file's flight has it off); copied so
  // that the in-memory defaults keep it.
  out.gate.enabled = in.gate.enabled;
  out.gate.max_measurement = S(in.gate.max_measurement);
  out.gate.max_slew = S(in.gate.max_slew);
  out.gate.hold = in.gate.hold;
}
}  // namespace detail

/// The augmentation parameters the file describes, in the autopilot's precision, with every
/// "loop" dt set from `ap`'s loop rates.
template <class Scalar>
rcac::vehicle::AdaptiveParams<Scalar> resolve(const RcacHyperparameters& h,
                                              const rcac::vehicle::AutopilotParams<Scalar>& ap) {
  rcac::vehicle::AdaptiveParams<Scalar> p;
  const Scalar dt[4] = {Scalar(1) / ap.position_rate_hz, Scalar(1) / ap.velocity_rate_hz,
                        Scalar(1) / ap.attitude_rate_hz, Scalar(1) / ap.rate_rate_hz};
  for (std::size_t i = 0; i < 3; ++i) {
    detail::cast_augmentation(p.position[i], h.params.position[i]);
    detail::cast_augmentation(p.velocity[i], h.params.velocity[i]);
    detail::cast_augmentation(p.attitude[i], h.params.attitude[i]);
    detail::cast_augmentation(p.rate[i], h.params.rate[i]);
    if (h.dt_from_loop[0][i]) p.position[i].regressor.dt = dt[0];
    if (h.dt_from_loop[1][i]) p.velocity[i].regressor.dt = dt[1];
    if (h.dt_from_loop[2][i]) p.attitude[i].regressor.dt = dt[2];
    if (h.dt_from_loop[3][i]) p.rate[i].regressor.dt = dt[3];
  }
  return p;
}

}  // namespace quadcopter
