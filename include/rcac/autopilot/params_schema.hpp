// The descriptions of the autopilot layer's Params structs (the conventions of
// core/params_schema.hpp). AdaptiveParams, the twelve augmentations of the adaptive autopilot, is
// described as loops of axes: "position.x" ... "rate.yaw", each an augmentation
// (control/params_schema.hpp), so that a rejected field is named
// "rate.pitch.protection.sigma_mod.sigma".
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>

#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/control/params_schema.hpp"
#include "rcac/core/params_schema.hpp"

namespace rcac::vehicle {

/// The axis names of a loop: x, y, z for position and velocity, roll, pitch, yaw for attitude and
/// rate.
inline constexpr const char* kLinearAxisNames[3] = {"x", "y", "z"};
inline constexpr const char* kAngularAxisNames[3] = {"roll", "pitch", "yaw"};

/// The loops of AdaptiveParams in their order, with their axis names.
struct AdaptiveLoopName {
  const char* name;
  const char* const* axes;
};
inline constexpr AdaptiveLoopName kAdaptiveLoops[4] = {
    {"position", kLinearAxisNames}, {"velocity", kLinearAxisNames},
    {"attitude", kAngularAxisNames}, {"rate", kAngularAxisNames}};

namespace detail {
template <class P>
struct is_adaptive_params : std::false_type {};
template <class S>
struct is_adaptive_params<AdaptiveParams<S>> : std::true_type {};

template <class V, class Axes>
constexpr void describe_loop(V& v, const AdaptiveLoopName& loop, Axes& axes) {
  schema::group(v, loop.name, [&] {
    for (std::size_t i = 0; i < 3; ++i) schema::nested(v, loop.axes[i], axes[i]);
  });
}
}  // namespace detail

/// The augmentations of the adaptive autopilot (AdaptiveParams): position, velocity, attitude,
/// rate, each of three axes.
template <class V, class P, std::enable_if_t<detail::is_adaptive_params<std::remove_const_t<P>>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  detail::describe_loop(v, kAdaptiveLoops[0], p.position);
  detail::describe_loop(v, kAdaptiveLoops[1], p.velocity);
  detail::describe_loop(v, kAdaptiveLoops[2], p.attitude);
  detail::describe_loop(v, kAdaptiveLoops[3], p.rate);
}

}  // namespace rcac::vehicle
