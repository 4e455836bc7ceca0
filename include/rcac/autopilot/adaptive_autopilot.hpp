// The adaptive autopilot (paper Fig. 2-3; docs/results.md): the cascaded Autopilot with an RCAC
// augmentation (control/rcac_augmentation.hpp) on every axis of G_r, G_v, G_q and G_omega.
//
//   loop         regressor              N (flown, n_f = 2)   P0        R_u     R_z  normalisation
//   G_r  (P)     [e]                    (0, -1)              0.01      0.01    1    none
//   G_v  (PI)    [e, int e dt]          (0, -1)              0.1       0.01    1    erf(mu 1, nu 1.1)
//   G_q  (P)     [e_q]                  (0, -0.1)            1.0       0.001   1    none
//   G_w  (PI)    [e, int e dt, +-0.3]   (0, -10)             1.1e-3    0.1     1    erf(mu 1, nu 1.1)
//
// These are docs/algorithm.md §9 (P0 of the rate loop: the value flown in simulation), lambda = 1,
// theta0 = 0, deadzone in the cost and in the regressor. They are the defaults of
// default_adaptive_params(); docs/results.md says how they behave on the reference plant and
// which values the experiment used. Each loop has a switch (`enabled`), each loop keeps its own
// alpha (AutopilotParams::position.alpha_* / attitude.alpha_*; set_alpha() sets all four), and
// each axis of G_omega has its own deadzone (the paper: pitch only, deadzone_on_pitch()).
#pragma once

#include <array>
#include <limits>

#include "rcac/control/rcac_augmentation.hpp"
#include "rcac/core/error.hpp"
#include "rcac/autopilot/autopilot.hpp"

namespace rcac::vehicle {

template <class Scalar>
using PositionRcac = control::RcacAugmentation<Scalar, RegressorKind::P>;
template <class Scalar>
using VelocityRcac = control::RcacAugmentation<Scalar, RegressorKind::PI>;
template <class Scalar>
using AttitudeRcac = control::RcacAugmentation<Scalar, RegressorKind::P>;
template <class Scalar>
using RateRcac = control::RcacAugmentation<Scalar, RegressorKind::PI>;

template <class Scalar>
using AdaptiveAutopilot =
    Autopilot<Scalar, PositionRcac<Scalar>, VelocityRcac<Scalar>, AttitudeRcac<Scalar>,
              RateRcac<Scalar>>;

/// One loop's augmentation parameters, per axis (x, y, z or roll, pitch, yaw).
template <class Aug>
using LoopRcacParams = std::array<typename Aug::Params, 3>;

template <class Scalar>
struct AdaptiveParams {
  LoopRcacParams<PositionRcac<Scalar>> position{};
  LoopRcacParams<VelocityRcac<Scalar>> velocity{};
  LoopRcacParams<AttitudeRcac<Scalar>> attitude{};
  LoopRcacParams<RateRcac<Scalar>> rate{};

  /// The loop switches (all axes of a loop at once).
  void enable(bool pos, bool vel, bool att, bool rat) noexcept {
    for (auto& a : position) a.enabled = pos;
    for (auto& a : velocity) a.enabled = vel;
    for (auto& a : attitude) a.enabled = att;
    for (auto& a : rate) a.enabled = rat;
  }
};

namespace detail {
template <class P, class Scalar>
void rcac_defaults(P& a, Scalar n, Scalar p0, Scalar ru, Scalar dt, bool erf) noexcept {
  a.enabled = true;
  a.updater.set_p0(p0);
  a.updater.theta0.setZero();
  a.updater.rz = Scalar(1);
  a.updater.ru = ru;
  a.updater.lambda = Scalar(1);
  a.updater.filter.setZero();
  a.updater.filter(1) = n;  // flown convention: N1 = 0, N2 = N
  a.updater.warmup = 4;  // the flown library updates from its fifth step on (its counter must exceed 3)
  a.regressor.dt = dt;
  a.regressor.integrator_limit = Scalar(0.3);
  a.deadzone.kind = DeadzoneKind::none;
  a.deadzone_in_cost = true;
  a.deadzone_in_regressor = true;
  a.normalization.kind = erf ? NormalizationKind::erf : NormalizationKind::none;
  a.normalization.mu = Scalar(1);
  a.normalization.nu = Scalar(1.1);
}
}  // namespace detail

/// The rate loop's plausibility gate (RcacAugmentation::GateParams; docs/robustness.md): a gyro
/// sample is an outlier when it reads more than 10 rad/s (2.6 times PX4's 220 deg/s rate
/// limit) or moves by more than 400 rad/s^2 times dt from the previous one (the X500's largest
/// angular acceleration, full thrust on one side and none on the other, is 2 * 8.55 N * 0.174 m /
/// 0.02167 kg m^2 = 137 rad/s^2; jMAVSim's 187); adaptation then stays frozen for 0.1 s.
template <class Scalar>
typename RateRcac<Scalar>::GateParams rate_gate(Scalar dt) noexcept {
  typename RateRcac<Scalar>::GateParams g;
  g.enabled = true;
  g.max_measurement = Scalar(10);
  g.max_slew = Scalar(400);
  g.hold = static_cast<int>(Scalar(0.1) / dt + Scalar(0.5));
  return g;
}

/// Half-width (rad/s) of a deadzone on G_omega by the width rule of docs/results.md ("The
/// deadzone width"): N1 s >= 4 sigma_e and N3 s1 >= 3 sigma_e (N2: any width of the map), sigma_e
/// the noise floor of the rate loop's own error (set-point - filtered gyro) in a fixed-gain hover.
/// On the reference vehicle (X500, PX4 v1.15's rate loop at 800 Hz) sigma_e is 0.032-0.0375 rad/s
/// for gyro noise up to 0.05 rad/s, so 4 sigma_e <= 0.15; above that noise the rule asks for more
/// (0.18 at 0.08, 0.2 at 0.1 rad/s) or for the width set on line (NoiseFloor), and so do gusts
/// above 2 m/s, which the fixed-gain floor does not see.
inline constexpr double kRateDeadzoneWidth = 0.15;

/// The three deadzones' parameters at the rule's width: N1 s, N2 s1 and N3 s1 =
/// kRateDeadzoneWidth, N2 a = 1000, N3 s2 = 2 s1 (kind none: deadzone_on_pitch() chooses one).
template <class Scalar>
typename Deadzone<Scalar>::Params rate_deadzone_widths() noexcept {
  typename Deadzone<Scalar>::Params dz;
  dz.kind = DeadzoneKind::none;
  dz.hard.s = Scalar(kRateDeadzoneWidth);
  dz.cubic.s1 = Scalar(kRateDeadzoneWidth);
  dz.cubic.a = Scalar(1000);
  dz.smooth.s1 = Scalar(kRateDeadzoneWidth);
  dz.smooth.s2 = Scalar(2 * kRateDeadzoneWidth);
  return dz;
}

/// docs/algorithm.md §9 for every axis, with each regressor's dt the period of its loop under `ap`'s
/// loop rates; G_omega's deadzones (kind none) at the width rule's widths (rate_deadzone_widths()).
template <class Scalar>
AdaptiveParams<Scalar> default_adaptive_params(const AutopilotParams<Scalar>& ap) noexcept {
  AdaptiveParams<Scalar> p;
  const Scalar dr = Scalar(1) / ap.position_rate_hz, dv = Scalar(1) / ap.velocity_rate_hz;
  const Scalar dq = Scalar(1) / ap.attitude_rate_hz, dw = Scalar(1) / ap.rate_rate_hz;
  for (auto& a : p.position) detail::rcac_defaults(a, Scalar(-1), Scalar(0.01), Scalar(0.01), dr, false);
  for (auto& a : p.velocity) detail::rcac_defaults(a, Scalar(-1), Scalar(0.1), Scalar(0.01), dv, true);
  for (auto& a : p.attitude) detail::rcac_defaults(a, Scalar(-0.1), Scalar(1), Scalar(0.001), dq, false);
  for (auto& a : p.rate) {
    detail::rcac_defaults(a, Scalar(-10), Scalar(1.1e-3), Scalar(0.1), dw, true);
    a.deadzone = rate_deadzone_widths<Scalar>();
    a.gate = rate_gate(dw);
  }
  return p;
}

/// The paper's deadzone placement: on G_omega's pitch axis only.
template <class Scalar>
void deadzone_on_pitch(AdaptiveParams<Scalar>& p,
                       const typename Deadzone<Scalar>::Params& dz) noexcept {
  p.rate[1].deadzone = dz;
}

/// Half-width (rad) of the hard deadzone on G_q that bounds its noise-driven drift over long
/// flights (docs/robustness.md "Drift over an hour": in a one-hour hover with gyro sigma 0.05
/// rad/s, G_q pitch's theta grows linearly to 1.38 without it and to 0.0006 with it; the attitude
/// error's RMS there is 0.005 rad). Not in default_adaptive_params(), which stay the paper's
/// configuration for the experiment; the quadcopter program flies with it (attitude_deadzone()).
inline constexpr double kAttitudeDeadzone = 0.02;

/// A hard deadzone of half-width s (rad) on every axis of G_q's adaptive part (s = 0: none).
template <class Scalar>
void attitude_deadzone(AdaptiveParams<Scalar>& p, Scalar s) noexcept {
  for (auto& a : p.attitude) {
    a.deadzone = typename Deadzone<Scalar>::Params{};
    a.deadzone.kind = s > Scalar(0) ? DeadzoneKind::hard : DeadzoneKind::none;
    a.deadzone.hard.s = s > Scalar(0) ? s : a.deadzone.hard.s;
  }
}

/// Bound (|K_p|, |K_i|) of the box projection on G_omega's adaptive gains, every axis. It keeps
/// the pitch rate loop's total proportional gain 0.15 + theta_p at or below 0.35, half the limit
/// 0.69 of the default signal path (`quadcopter margin`, docs/signal_path.md §3): a gain margin
/// of 2 however long the gains drift. Over an hour of hover at gyro sigma 0.05 rad/s theta_p
/// drifts past that limit without it, and the vehicle falls (docs/robustness.md).
inline constexpr double kRateBox = 0.2;

/// Bound |theta| of the box projection on G_q's adaptive gain, every axis: the attitude loop's
/// proportional gain 6.5 may grow by 0.5 (8 %). Stability alone would allow far more (a frozen
/// theta oscillates at ~4 Hz from 20 on, docs/robustness.md), but G_q's adaptation buys little
/// position accuracy and costs rate-loop accuracy: each unit of theta makes the rate setpoint
/// (theta + 6.5) e_q stiffer, with the attitude noise in it, and the rate loop cannot follow it.
/// Over 1200 s of the order-6 mission (gyro sigma 0.05 rad/s) adapting G_q alone raises J_omega
/// from the fixed gains' 0.118 to 0.283 rad/s and lowers J_r only from 0.118 to 0.108 m; the
/// default configuration with a bound of 4 (and no G_v leakage) flew it at J_omega 0.193 rad/s
/// (docs/robustness.md "The long mission", scripts/soak.sh).
inline constexpr double kAttitudeBox = 0.5;

/// sigma of the sigma-modification (leakage toward theta0, Leakage in core/protection.hpp) on
/// G_v's adaptive gains, every axis, per step of the 100 Hz velocity loop: a time constant of
/// 1 / (100 sigma) = 333 s, slow against the adaptation, fast against the hour. Without it G_v's
/// K_p keeps growing over long missions, the velocity loop's attitude demands grow stiffer with
/// it, and the pitch-rate error rises with them (G_v adapting alone raises J_omega of the order-6
/// mission from 0.118 to 0.152 rad/s); with it the hour flies below the fixed gains' rate error,
/// at half their J_r (docs/robustness.md "The long mission").
inline constexpr double kVelocityLeakage = 3e-5;

namespace detail {
template <class P, class Scalar>
void box(P& a, Scalar b) noexcept {
  a.protection.projection = b > Scalar(0);
  a.protection.box.lower.setConstant(b > Scalar(0) ? -b : -std::numeric_limits<Scalar>::infinity());
  a.protection.box.upper.setConstant(b > Scalar(0) ? b : std::numeric_limits<Scalar>::infinity());
}
}  // namespace detail

/// A box projection |theta_i| <= b on every axis of G_omega (b = 0: none).
template <class Scalar>
void rate_projection(AdaptiveParams<Scalar>& p, Scalar b) noexcept {
  for (auto& a : p.rate) detail::box(a, b);
}

/// A box projection |theta| <= b on every axis of G_q (b = 0: none).
template <class Scalar>
void attitude_projection(AdaptiveParams<Scalar>& p, Scalar b) noexcept {
  for (auto& a : p.attitude) detail::box(a, b);
}

/// Sigma-modification with sigma on every axis of G_v (sigma = 0: none).
template <class Scalar>
void velocity_leakage(AdaptiveParams<Scalar>& p, Scalar sigma) noexcept {
  for (auto& a : p.velocity) {
    a.protection.sigma_mod = sigma > Scalar(0);
    if (sigma > Scalar(0)) a.protection.leakage.sigma = sigma;
  }
}

/// The protections the quadcopter program flies by default on top of default_adaptive_params()
/// (which keep the paper's configuration for the experiment): the hard deadzone on G_q, the box
/// projections on G_q and G_omega and the leakage on G_v (the rate loop's plausibility gate is
/// already in the defaults, and AutopilotParams::cascade_hold in the autopilot's).
template <class Scalar>
void long_flight_protections(AdaptiveParams<Scalar>& p) noexcept {
  attitude_deadzone(p, Scalar(kAttitudeDeadzone));
  attitude_projection(p, Scalar(kAttitudeBox));
  rate_projection(p, Scalar(kRateBox));
  velocity_leakage(p, Scalar(kVelocityLeakage));
}

/// The supervisor of the adaptation with the gyro consistency alarm, as the quadcopter program
/// flies it (AutopilotParams::supervisor and AutopilotParams::consistency; docs/robustness.md "The supervisor"):
/// checkpoints every 0.5 s, the fixed gains within 0.05 s of an alarm, the adapted gains back
/// over 1 s after 1 s without one; a gyro axis is suspect when it repeats its reading 20 times,
/// is not finite, or disagrees with the attitude estimate by more than 0.5 rad/s, and the rate
/// loop then flies that axis on the rate observed from the attitude estimate.
template <class Scalar>
void supervise_adaptation(AutopilotParams<Scalar>& ap) noexcept {
  ap.supervisor = control::SupervisorParams<Scalar>{};
  ap.supervisor.enabled = true;
  ap.consistency = RateConsistencyParams<Scalar>{};
  ap.consistency.enabled = true;
  ap.consistency.substitute = true;
}

/// alpha of all four loops' fixed-gain outputs.
template <class Scalar>
void set_alpha(AutopilotParams<Scalar>& ap, Scalar alpha) noexcept {
  ap.position.alpha_position = ap.position.alpha_velocity = alpha;
  ap.attitude.alpha_attitude = ap.attitude.alpha_rate = alpha;
}

/// Configures the twelve augmentations of `ap` (call before or after Autopilot::configure; the
/// autopilot keeps them). Validates all first: on error nothing changes and the error names the
/// parameter (its loop is not in the name: validate loop by loop if that matters).
template <class Scalar>
ConfigError configure_adaptive(AdaptiveAutopilot<Scalar>& ap, const AdaptiveParams<Scalar>& p) noexcept {
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (auto e = PositionRcac<Scalar>{}.configure(p.position[k])) return e;
    if (auto e = VelocityRcac<Scalar>{}.configure(p.velocity[k])) return e;
    if (auto e = AttitudeRcac<Scalar>{}.configure(p.attitude[k])) return e;
    if (auto e = RateRcac<Scalar>{}.configure(p.rate[k])) return e;
  }
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    static_cast<void>(ap.position_loop().axis(i).augmentation().configure(p.position[k]));
    static_cast<void>(ap.velocity_loop().axis(i).augmentation().configure(p.velocity[k]));
    static_cast<void>(ap.attitude_loop().axis(i).augmentation().configure(p.attitude[k]));
    static_cast<void>(ap.rate_loop().axis(i).augmentation().configure(p.rate[k]));
  }
  return config_ok();
}

/// theta of every axis of every loop, in the order position x y z (1 each), velocity x y z (2 each),
/// attitude r p y (1 each), rate r p y (2 each): 18 values.
template <class Scalar>
std::array<Scalar, 18> adapted_gains(AdaptiveAutopilot<Scalar>& ap) noexcept {
  std::array<Scalar, 18> g{};
  std::size_t n = 0;
  for (int i = 0; i < 3; ++i) g[n++] = ap.position_loop().axis(i).augmentation().theta()(0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) g[n++] = ap.velocity_loop().axis(i).augmentation().theta()(j);
  for (int i = 0; i < 3; ++i) g[n++] = ap.attitude_loop().axis(i).augmentation().theta()(0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) g[n++] = ap.rate_loop().axis(i).augmentation().theta()(j);
  return g;
}

}  // namespace rcac::vehicle
