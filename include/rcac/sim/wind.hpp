// Wind: constant mean plus a mean-reverting (Ornstein-Uhlenbeck) gust per world axis, seeded.
// The plant's drag acts on the air-relative velocity v - wind (Plant::set_wind).
//
//   dg = -g / T_c dt + sigma sqrt(2 / T_c) dW     (stationary std sigma, correlation time T_c)
//
// integrated exactly for any step h: g <- a g + sigma sqrt(1 - a^2) n, a = exp(-h / T_c),
// n ~ N(0, 1). The gust starts at 0. docs/quadcopter.md "Wind".
#pragma once

#include <cmath>
#include <cstdint>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/sim/random.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

struct WindParams {
  Vec3<double> mean = Vec3<double>::Zero();      ///< world NED, m/s (velocity of the air)
  Vec3<double> gust_std = Vec3<double>::Zero();  ///< stationary sigma per axis, m/s
  double gust_time_constant = 2.0;               ///< correlation time T_c, s
  std::uint64_t seed = 2;
};

inline ConfigError validate(const WindParams& p) noexcept {
  if (!all_finite(p.mean)) return config_error(ErrorCode::non_finite, "mean", "must be finite");
  if (!all_finite(p.gust_std))
    return config_error(ErrorCode::non_finite, "gust_std", "must be finite");
  if (!(p.gust_std.minCoeff() >= 0.0))
    return config_error(ErrorCode::negative, "gust_std", "must be >= 0");
  if (!all_finite(p.gust_time_constant))
    return config_error(ErrorCode::non_finite, "gust_time_constant", "must be finite");
  if (!(p.gust_time_constant > 0.0))
    return config_error(ErrorCode::not_positive, "gust_time_constant", "must be > 0");
  return config_ok();
}

class Wind {
 public:
  Wind() noexcept { (void)configure(WindParams{}); }

  /// Validates and adopts `params`; the gust restarts at 0 with params.seed.
  ConfigError configure(const WindParams& params) noexcept {
    if (auto e = validate(params)) return e;
    p_ = params;
    reset(p_.seed);
    return config_ok();
  }
  const WindParams& params() const noexcept { return p_; }

  void reset(std::uint64_t seed) noexcept {
    rng_.seed(seed);
    gust_.setZero();
  }

  /// Advances the gust by h seconds and returns the wind velocity (world NED, m/s). A step that
  /// is not > 0 (or NaN) leaves the gust unchanged.
  const Vec3<double>& step(double h) noexcept {
    if (h > 0.0 && all_finite(h)) {
      const double a = std::exp(-h / p_.gust_time_constant);
      const double k = std::sqrt(1.0 - a * a);
      for (int i = 0; i < 3; ++i) {
        const double n = rng_.normal();  // drawn even for sigma = 0: the sequence is fixed
        gust_[i] = a * gust_[i] + p_.gust_std[i] * k * n;
      }
    }
    velocity_ = p_.mean + gust_;
    return velocity_;
  }

  const Vec3<double>& velocity() const noexcept { return velocity_; }
  const Vec3<double>& gust() const noexcept { return gust_; }

 private:
  WindParams p_;
  Rng rng_;
  Vec3<double> gust_ = Vec3<double>::Zero();
  Vec3<double> velocity_ = Vec3<double>::Zero();
};

}  // namespace rcac::vehicle
