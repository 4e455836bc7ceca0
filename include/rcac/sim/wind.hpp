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
#include <type_traits>

#include "rcac/core/error.hpp"
#include "rcac/core/params_schema.hpp"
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

/// The wind's description (core/params_schema.hpp; sim/params_schema.hpp gathers the simulator's).
template <class V, class P, std::enable_if_t<std::is_same<std::remove_const_t<P>, WindParams>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("mean", p.mean, Field{"m/s", schema::finite(), "mean velocity of the air, world NED"});
  v.field("gust_std", p.gust_std, Field{"m/s", schema::nonnegative(), "stationary standard deviation of the gust per world axis"});
  v.field("gust_time_constant", p.gust_time_constant, Field{"s", schema::positive(), "correlation time T_c of the gust"});
  v.field("seed", p.seed, Field{"", schema::finite(), "seed of the gust's generator (any value)"});
}

/// Every field against its description's bounds; the error names the field ("gust_std").
inline ConfigError validate(const WindParams& p) noexcept { return schema::validate(p).error; }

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
