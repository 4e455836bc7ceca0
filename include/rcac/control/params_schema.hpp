// The descriptions of the control layer's Params structs (the conventions of
// core/params_schema.hpp): AxisLoopParams, SupervisorParams and RcacAugmentation's Params,
// GateParams and ProtectionParams.
//
// RcacAugmentation::Params is described in the grouping its documented names use, which is also
// the quadcopter program's hyperparameter file: "deadzone" holds the kind, the two placement
// switches and the three maps; "protection" holds one group per protection with its switch "on"
// and its parameters ("protection.sigma_mod.sigma", as configure() names them).
#pragma once

#include <type_traits>
#include <utility>

#include "rcac/control/axis_loop.hpp"
#include "rcac/control/rcac_augmentation.hpp"
#include "rcac/control/supervisor.hpp"
#include "rcac/core/params_schema.hpp"

namespace rcac::control {

namespace detail {
template <class P>
struct is_axis_loop_params : std::false_type {};
template <class S>
struct is_axis_loop_params<AxisLoopParams<S>> : std::true_type {};
template <class P>
struct is_supervisor_params : std::false_type {};
template <class S>
struct is_supervisor_params<SupervisorParams<S>> : std::true_type {};

/// P is Nested<RcacAugmentation<S, K, NF, FF>> for some regressor kind K and feedforward flag FF
/// (the scalar S and the filter length NF are read off the struct at hand).
template <class P, template <class> class Nested, class S, int NF>
inline constexpr bool is_nested_of_augmentation =
    std::is_same<P, Nested<RcacAugmentation<S, RegressorKind::P, NF, false>>>::value ||
    std::is_same<P, Nested<RcacAugmentation<S, RegressorKind::PI, NF, false>>>::value ||
    std::is_same<P, Nested<RcacAugmentation<S, RegressorKind::PD, NF, false>>>::value ||
    std::is_same<P, Nested<RcacAugmentation<S, RegressorKind::PID, NF, false>>>::value ||
    std::is_same<P, Nested<RcacAugmentation<S, RegressorKind::P, NF, true>>>::value ||
    std::is_same<P, Nested<RcacAugmentation<S, RegressorKind::PI, NF, true>>>::value ||
    std::is_same<P, Nested<RcacAugmentation<S, RegressorKind::PD, NF, true>>>::value ||
    std::is_same<P, Nested<RcacAugmentation<S, RegressorKind::PID, NF, true>>>::value;

template <class A>
using params_of = typename A::Params;
template <class P, class Q = std::remove_const_t<P>,
          class S = schema::member_t<decltype(std::declval<Q&>().updater.rz)>,
          int NF = schema::member_t<decltype(std::declval<Q&>().updater.filter)>::RowsAtCompileTime>
inline constexpr bool is_augmentation_params = is_nested_of_augmentation<Q, params_of, S, NF>;
}  // namespace detail

/// One loop axis's fixed-gain part (AxisLoopParams). dt has no valid default (the autopilot sets
/// it from its loop rates).
template <class V, class P, std::enable_if_t<detail::is_axis_loop_params<std::remove_const_t<P>>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("kp", p.kp, Field{"output/error", schema::nonnegative(), "proportional gain"});
  v.field("ki", p.ki, Field{"output/(error s)", schema::nonnegative(), "integral gain"});
  v.field("kd", p.kd, Field{"output/derivative", schema::nonnegative(), "gain on the measured derivative"});
  v.field("integrator_limit", p.integrator_limit, Field{"output", schema::positive_or_infinite(), "|I| <= integrator_limit (+inf: no clamp)"});
  v.field("output_min", p.output_min, Field{"output", schema::interval(-schema::kInf, false, 0.0, true, "must be < 0"), "lower output limit (-inf: none)"});
  v.field("output_max", p.output_max, Field{"output", schema::positive_or_infinite(), "upper output limit (+inf: none)"});
  v.field("alpha", p.alpha, Field{"", schema::nonnegative(), "scale of the fixed-gain output"});
  v.field("dt", p.dt, Field{"s", schema::positive(), "the loop's period"});
  v.field("integrator_reduction_error", p.integrator_reduction_error, Field{"error", schema::positive_or_infinite(), "PX4's i_factor: the integration scaled by max(0, 1 - (e/e_r)^2) (+inf: none)"});
  v.field("antiwindup", p.antiwindup, Field{"", schema::finite(), "conditional (this step's clipping) or previous_saturation (PX4's rate controller)"});
}

/// The adaptation supervisor (SupervisorParams).
template <class V, class P, std::enable_if_t<detail::is_supervisor_params<std::remove_const_t<P>>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("enabled", p.enabled, Field{"", schema::finite(), "supervise the augmentations (checkpoints, fade-out on alarm)"});
  v.field("checkpoint_s", p.checkpoint_s, Field{"s", schema::positive(), "period of the saved states"});
  v.field("fade_out_s", p.fade_out_s, Field{"s", schema::nonnegative(), "the adaptive share from 1 to 0 after an alarm"});
  v.field("clear_s", p.clear_s, Field{"s", schema::nonnegative(), "alarm-free time before the share returns"});
  v.field("fade_in_s", p.fade_in_s, Field{"s", schema::nonnegative(), "the share from 0 to 1"});
  v.field("backoff_s", p.backoff_s, Field{"s", schema::nonnegative(), "an alarm within it after a resume doubles clear_s"});
}

/// The plausibility gate (`RcacAugmentation<…>::GateParams`; a named function, as the struct is only
/// reached through an augmentation's Params).
template <class V, class P>
constexpr void describe_gate(V& v, P& p) {
  using schema::Field;
  v.field("enabled", p.enabled, Field{"", schema::finite(), "gate implausible measurements"});
  v.field("max_measurement", p.max_measurement, Field{"units of y", schema::nonnegative(), "|y| above it is implausible (0: not tested)"});
  v.field("max_slew", p.max_slew, Field{"units of y/s", schema::nonnegative(), "|dy/dt| above it is implausible (0: not tested)"});
  v.field("hold", p.hold, Field{"samples", schema::nonnegative(), "samples kept frozen after the last implausible one"});
}

/// The drift protections (`RcacAugmentation<…>::ProtectionParams`): one group per protection, its
/// switch "on" and its parameters.
template <class V, class P>
constexpr void describe_protection(V& v, P& p) {
  using schema::Field;
  const schema::Bounds any = schema::finite();
  schema::group(v, "sigma_mod", [&] {
    v.field("on", p.sigma_mod, Field{"", any, "sigma-modification: leakage toward theta0", schema::Shape::plain, schema::px4_loop("SMO", 12)});
    describe(v, p.leakage);
  });
  schema::group(v, "e_mod", [&] {
    v.field("on", p.e_mod, Field{"", any, "e-modification: leakage ~ |z|", schema::Shape::plain, schema::px4_loop("EMO", 14)});
    describe(v, p.e_modification);
  });
  schema::group(v, "projection", [&] {
    v.field("on", p.projection, Field{"", any, "projection of theta onto the box [lower, upper]", schema::Shape::plain, schema::px4_loop("PJO", 16)});
    describe(v, p.box);
  });
  schema::group(v, "covariance_bound", [&] {
    v.field("on", p.covariance_bound, Field{"", any, "bounds on the covariance P", schema::Shape::plain, schema::px4_loop("CBO", 18)});
    describe(v, p.covariance);
  });
}

/// One augmentation (`RcacAugmentation<…>::Params`).
template <class V, class P, std::enable_if_t<detail::is_augmentation_params<P>, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  const schema::Bounds any = schema::finite();
  v.field("enabled", p.enabled, Field{"", any, "false: u = 0, the fixed-gain loop", schema::Shape::plain, schema::px4_loop("EN", 0)});
  schema::nested(v, "updater", p.updater);
  schema::nested(v, "regressor", p.regressor);
  schema::group(v, "deadzone", [&] {
    v.field("kind", p.deadzone.kind, Field{"", any, "the deadzone: none, n1 (hard), n2 (cubic) or n3 (smooth)", schema::Shape::plain, schema::px4_vehicle("DZ_K")});
    v.field("in_cost", p.deadzone_in_cost, Field{"", any, "z = g(N(e)): the deadzone in the cost", schema::Shape::plain, schema::Px4Name{"DZC", "DZ_C", 23, 0}});
    v.field("in_regressor", p.deadzone_in_regressor, Field{"", any, "phi from N(e): the deadzone in the regressor", schema::Shape::plain, schema::Px4Name{"DZR", "DZ_R", 24, 0}});
    schema::nested(v, "n1", p.deadzone.hard);
    schema::nested(v, "n2", p.deadzone.cubic);
    schema::nested(v, "n3", p.deadzone.smooth);
  });
  schema::nested(v, "normalization", p.normalization);
  schema::group(v, "gate", [&] { describe_gate(v, p.gate); });
  schema::group(v, "protection", [&] { describe_protection(v, p.protection); });
}

}  // namespace rcac::control
