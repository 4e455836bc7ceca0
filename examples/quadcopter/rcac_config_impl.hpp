// quadcopter program: the parsed RCAC hyperparameter file (rcac_config.hpp) and its conversion
// to the library's AdaptiveParams for an autopilot of either precision.
#pragma once

#include <array>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "rcac_config.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/autopilot/params_schema.hpp"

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
/// One augmentation's parameters in another precision: every field of the library's description
/// (rcac/control/params_schema.hpp), in its order, each entry converted as To's scalar
/// (bit-identical to S(x) field by field), switches, kinds and counts copied. The plausibility
/// gate is not in the file format (a file's flight has it off); copied with the rest so that the
/// in-memory defaults keep it.
template <class To, class From>
void cast_augmentation(To& out, const From& in) {
  std::vector<double> values;  // every entry of `in`, in the description's order
  rcac::schema::for_each_field(in, [&](const auto&, const char*, const auto& v, const rcac::schema::Field&) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(v)>>;
    if constexpr (rcac::schema::is_eigen<T>::value) {
      for (Eigen::Index i = 0; i < v.size(); ++i) values.push_back(double(v.data()[i]));
    } else {
      values.push_back(double(v));  // bool, int and enumerators are exact in a double
    }
  });
  std::size_t k = 0;
  rcac::schema::for_each_field(out, [&](const auto&, const char*, auto& v, const rcac::schema::Field&) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(v)>>;
    if constexpr (rcac::schema::is_eigen<T>::value) {
      for (Eigen::Index i = 0; i < v.size(); ++i) v.data()[i] = typename T::Scalar(values.at(k++));
    } else if constexpr (std::is_same<T, bool>::value) {
      v = values.at(k++) > 0.5;
    } else {
      v = static_cast<T>(values.at(k++));
    }
  });
  if (k != values.size()) throw std::logic_error("cast_augmentation: descriptions of different lengths");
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
