// Inner loop: thrust vector + yaw -> attitude setpoint; G_q (quaternion attitude P) -> body-rate
// setpoint; G_omega (rate PID) -> normalised moment (docs/quadcopter.md "Autopilot / Attitude").
//
// G_q follows Brescianini, Hehn & D'Andrea (2013), as PX4's AttitudeControl does: the tilt
// (reduced attitude, which only moves the thrust axis) is tracked fully and the yaw part of the
// remaining rotation only with weight yaw_weight, so that a large yaw error never delays the
// tilt that keeps the vehicle where it should be.
#pragma once

#include <cmath>
#include <limits>
#include <string_view>

#include "rcac/control/axis_loop.hpp"
#include "rcac/core/biquad.hpp"
#include "rcac/core/enum_names.hpp"
#include "rcac/core/error.hpp"
#include "rcac/core/gain_compression.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

template <class Scalar>
struct AttitudeSetpoint {
  Quat<Scalar> attitude = Quat<Scalar>::Identity();  ///< body FRD -> world NED
  Scalar collective = Scalar(0);                     ///< normalised thrust magnitude
};

/// cos and sin of a yaw angle, computed once per new yaw setpoint rather than every tick.
template <class Scalar>
struct Heading {
  Scalar cos_yaw = Scalar(1);
  Scalar sin_yaw = Scalar(0);
  static Heading of(Scalar yaw) noexcept { return {std::cos(yaw), std::sin(yaw)}; }
};

/// Attitude whose body z axis is along -thrust and whose x axis points along the heading
/// as closely as that tilt allows. thrust: world NED, normalised (hover: (0, 0, -hover_thrust)).
template <class Scalar>
AttitudeSetpoint<Scalar> attitude_from_thrust(const Vec3<Scalar>& thrust,
                                              const Heading<Scalar>& heading) noexcept {
  AttitudeSetpoint<Scalar> sp;
  const Scalar n = thrust.norm();
  sp.collective = n;
  Vec3<Scalar> z(Scalar(0), Scalar(0), Scalar(1));
  // Without thrust there is no direction to follow; level is the safe attitude to ask for.
  if (n > Scalar(1e-6)) z = thrust * (Scalar(-1) / n);
  const Vec3<Scalar> y_heading(-heading.sin_yaw, heading.cos_yaw, Scalar(0));
  Vec3<Scalar> x = y_heading.cross(z);
  // Upside down the cross product points backwards; keep the nose along the heading.
  if (z.z() < Scalar(0)) x = -x;
  // Thrust in the horizontal plane: the heading is undefined; any x orthogonal to z will do.
  if (std::abs(z.z()) < Scalar(1e-6)) x = Vec3<Scalar>(Scalar(0), Scalar(0), Scalar(1));
  x = unit(x);
  const Vec3<Scalar> y = z.cross(x);
  Eigen::Matrix<Scalar, 3, 3> R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  sp.attitude = unit(Quat<Scalar>(R));
  return sp;
}

/// The same for a yaw angle, rad.
template <class Scalar>
AttitudeSetpoint<Scalar> attitude_from_thrust(const Vec3<Scalar>& thrust, Scalar yaw) noexcept {
  return attitude_from_thrust(thrust, Heading<Scalar>::of(yaw));
}

/// Shortest rotation taking direction `from` to direction `to` (both non-zero).
template <class Scalar>
Quat<Scalar> rotation_between(const Vec3<Scalar>& from, const Vec3<Scalar>& to) noexcept {
  Vec3<Scalar> axis = from.cross(to);
  const Scalar d = from.dot(to);
  Scalar w;
  if (axis.squaredNorm() < Scalar(1e-10) && d < Scalar(0)) {
    // Opposite vectors: any axis orthogonal to `from` is a shortest path; pick the best conditioned.
    const Vec3<Scalar> a = from.cwiseAbs();
    Vec3<Scalar> e = Vec3<Scalar>::UnitZ();
    if (a.x() <= a.y() && a.x() <= a.z()) e = Vec3<Scalar>::UnitX();
    else if (a.y() <= a.z()) e = Vec3<Scalar>::UnitY();
    axis = from.cross(e);
    w = Scalar(0);
  } else {
    // Half-way quaternion: (|a||b| + a.b, a x b) normalised is the rotation by the angle between.
    w = d + std::sqrt(from.squaredNorm() * to.squaredNorm());
  }
  return unit(Quat<Scalar>(w, axis.x(), axis.y(), axis.z()));
}

/// e_q = 2 sign(q_e,w) vec(q_e), q_e = q^-1 (x) q_sp: the rotation (body frame) that takes the
/// current attitude to the setpoint, for small errors the rotation vector. No yaw weighting.
template <class Scalar>
Vec3<Scalar> quaternion_error(const Quat<Scalar>& q, const Quat<Scalar>& q_sp) noexcept {
  const Quat<Scalar> qe = q.conjugate() * q_sp;
  const Scalar s = qe.w() < Scalar(0) ? Scalar(-1) : Scalar(1);
  return Scalar(2) * s * qe.vec();
}

/// The attitude setpoint actually tracked: full tilt, yaw_weight of the remaining yaw rotation
/// (Brescianini et al. 2013, sec. on reduced attitude; PX4 AttitudeControl).
template <class Scalar>
Quat<Scalar> weighted_attitude_setpoint(const Quat<Scalar>& q, const Quat<Scalar>& q_sp,
                                        Scalar yaw_weight) noexcept {
  const Vec3<Scalar> e_z = q * Vec3<Scalar>::UnitZ();
  const Vec3<Scalar> e_z_sp = q_sp * Vec3<Scalar>::UnitZ();
  Quat<Scalar> q_red = rotation_between(e_z, e_z_sp);
  const Scalar near_half_turn = Scalar(1) - Scalar(1e-5);
  if (std::abs(q_red.x()) > near_half_turn || std::abs(q_red.y()) > near_half_turn) {
    // Thrust axis must turn by 180 deg: the reduced attitude is ill-defined, use the full one.
    q_red = q_sp;
  } else {
    q_red = q_red * q;
  }
  Quat<Scalar> q_mix = q_red.conjugate() * q_sp;  // pure yaw about the setpoint's body z
  if (q_mix.w() < Scalar(0)) q_mix.coeffs() = -q_mix.coeffs();
  // q_mix = (cos(a/2), 0, 0, sin(a/2)) with w >= 0: a/2 = atan2(z, w) in [-pi/2, pi/2] (PX4 takes
  // acos(w) for its cosine and asin(z) for its sine, the same angle for a unit q_mix). Keep the
  // fraction yaw_weight of it.
  const Scalar half = yaw_weight * std::atan2(q_mix.z(), q_mix.w());
  const Quat<Scalar> yaw_part(std::cos(half), Scalar(0), Scalar(0), std::sin(half));
  return unit(Quat<Scalar>(q_red * yaw_part));
}

/// What the rate loop's D term differentiates.
enum class AngularAccelerationInput {
  notched_gyro,   ///< the notched gyro, before the low-pass (rcac's path before PX4 conformance)
  filtered_gyro,  ///< the notched and low-passed gyro G_omega flies on (PX4 since v1.11)
};

/// How the differentiated gyro is low-passed at angular_acceleration_cutoff_hz (f, period T).
enum class AngularAccelerationFilter {
  /// y += g (x - y), g = 1 - exp(-2 pi f T): exact for an input held over each period.
  exponential,
  /// PX4's AlphaFilter: y += a (x - y), a = T / (T + tau), tau = 1 / (2 pi f) (PX4's
  /// IMU_DGYRO_CUTOFF path since 2021; -3 dB at 24.9 Hz for 30 Hz at 400 Hz).
  alpha,
};

/// The names of AngularAccelerationInput and AngularAccelerationFilter.
inline constexpr EnumName<AngularAccelerationInput> kAngularAccelerationInputNames[] = {
    {AngularAccelerationInput::notched_gyro, "notched_gyro", nullptr},
    {AngularAccelerationInput::filtered_gyro, "filtered_gyro", nullptr},
};
constexpr const auto& enum_names(AngularAccelerationInput) noexcept {
  return kAngularAccelerationInputNames;
}
inline constexpr EnumName<AngularAccelerationFilter> kAngularAccelerationFilterNames[] = {
    {AngularAccelerationFilter::exponential, "exponential", nullptr},
    {AngularAccelerationFilter::alpha, "alpha", nullptr},
};
constexpr const auto& enum_names(AngularAccelerationFilter) noexcept {
  return kAngularAccelerationFilterNames;
}

template <class Scalar>
struct AttitudeControlParams {
  // G_q, PX4 MC_ROLL_P / MC_PITCH_P (older default 6.5) and MC_YAW_P, rad/s per rad.
  Vec3<Scalar> attitude_p{Scalar(6.5), Scalar(6.5), Scalar(2.8)};
  Scalar yaw_weight = Scalar(0.4);  ///< PX4 MC_YAW_WEIGHT, in (0, 1]
  /// PX4 MC_ROLLRATE_MAX / MC_PITCHRATE_MAX 220 deg/s, MC_YAWRATE_MAX 200 deg/s; rad/s.
  Vec3<Scalar> rate_limit{Scalar(3.8397243543875251), Scalar(3.8397243543875251),
                          Scalar(3.4906585039886591)};
  // G_omega, PX4 MC_*RATE_P/I/D, normalised moment per rad/s (per rad, per rad/s^2).
  Vec3<Scalar> rate_p{Scalar(0.15), Scalar(0.15), Scalar(0.2)};
  Vec3<Scalar> rate_i{Scalar(0.2), Scalar(0.2), Scalar(0.1)};
  Vec3<Scalar> rate_d{Scalar(0.003), Scalar(0.003), Scalar(0)};
  Vec3<Scalar> rate_integrator_limit{Scalar(0.3), Scalar(0.3), Scalar(0.3)};  ///< PX4 MC_*R_INT_LIM
  /// PX4 MC_*RATE_K: multiplies P, I and D (the ideal form K (1 + 1/(s T_i) + s T_d)); >= 0.
  Vec3<Scalar> rate_k{Scalar(1), Scalar(1), Scalar(1)};
  /// PX4 MC_*RATE_FF: moment per rad/s of rate set-point, added unscaled by alpha; >= 0.
  Vec3<Scalar> rate_ff{Scalar(0), Scalar(0), Scalar(0)};
  /// PX4's integrator reduction (AxisLoopParams::integrator_reduction_error), rad/s of rate
  /// error; PX4 400 deg/s. +inf: none.
  Scalar rate_integrator_reduction = std::numeric_limits<Scalar>::infinity();
  /// The rate loop's anti-windup (control::AntiWindup); PX4: previous_saturation.
  control::AntiWindup rate_antiwindup = control::AntiWindup::conditional;
  /// Clamp each axis of the rate loop's moment to +-moment_limit inside the controller. PX4's
  /// rate controller does not (its allocator limits), so with false the mixer alone limits.
  bool limit_moment = true;
  Scalar moment_limit = Scalar(1);  ///< |normalised moment| per axis, in (0, 1]
  /// Low-pass on the differentiated gyro that feeds the D term (PX4 IMU_DGYRO_CUTOFF), Hz.
  Scalar angular_acceleration_cutoff_hz = Scalar(30);
  AngularAccelerationInput angular_acceleration_input = AngularAccelerationInput::notched_gyro;
  AngularAccelerationFilter angular_acceleration_filter = AngularAccelerationFilter::exponential;
  /// First-order low-pass (PX4 AlphaFilter) on the yaw moment after the rate loop (PX4
  /// MC_YAW_TQ_CUTOFF, main since 2025-01: 2 Hz), Hz; 0: off.
  Scalar yaw_torque_cutoff_hz = Scalar(0);
  /// The gyro path G_omega sees (docs/signal_path.md): a second-order Butterworth low-pass on
  /// the rate the loop, its RCAC error and its regressor use (PX4 IMU_GYRO_CUTOFF, Hz; 0: off),
  /// after an optional notch (PX4 IMU_GYRO_NF0_FRQ / IMU_GYRO_NF0_BW, Hz; centre 0: off). The
  /// D term differentiates the gyro named by angular_acceleration_input. All at the rate
  /// loop's rate.
  Scalar gyro_cutoff_hz = Scalar(30);
  Scalar gyro_notch_hz = Scalar(0);
  Scalar gyro_notch_bandwidth_hz = Scalar(20);
  /// Gain compression on G_omega's output (core/gain_compression.hpp; off by default): each
  /// axis' moment, fixed and adaptive share together, is multiplied by its gain k in
  /// [k_min, 1], which falls while the moment oscillates above the compression's high-pass
  /// cut-off and recovers slowly otherwise (PX4's fixed-wing rate controller, 2025). The
  /// compression is fed the compressed moment, as PX4 does. Applied before the yaw torque
  /// low-pass; compression.dt is overwritten with rate_dt.
  bool gain_compression = false;
  GainCompressionParams<Scalar> compression{};
  Scalar alpha_attitude = Scalar(1);  ///< alpha of G_q
  Scalar alpha_rate = Scalar(1);      ///< alpha of G_omega
  Scalar attitude_dt = Scalar(0.0025);  ///< s (the autopilot sets it from its loop rates)
  Scalar rate_dt = Scalar(0.0025);      ///< s (idem)
};

/// The rate controller and gyro path of PX4 v1.15 (PX4-Autopilot release v1.15, the
/// RateControl class and VehicleAngularVelocity) on top of p, which keeps its gains:
///   * D differentiates the notched and low-passed gyro, through PX4's AlphaFilter at
///     IMU_DGYRO_CUTOFF (angular_acceleration_cutoff_hz is kept; PX4's default is 30 Hz);
///   * IMU_GYRO_CUTOFF 40 Hz (PX4 since v1.12);
///   * the integration scaled by i_factor with PX4's 400 deg/s, PX4's anti-windup from the
///     previous step's saturation, no clamp inside the rate controller (the mixer limits).
/// The yaw torque low-pass (MC_YAW_TQ_CUTOFF, 2 Hz) is not in v1.15 (PX4 main since 2025-01)
/// and stays as p has it. The rate loop's rate is the autopilot's (AutopilotParams; PX4 v1.15
/// runs its multicopter rate loop at IMU_GYRO_RATEMAX 800 Hz).
template <class Scalar>
void follow_px4_rate_control(AttitudeControlParams<Scalar>& p) noexcept {
  p.gyro_cutoff_hz = Scalar(40);
  p.angular_acceleration_input = AngularAccelerationInput::filtered_gyro;
  p.angular_acceleration_filter = AngularAccelerationFilter::alpha;
  p.rate_integrator_reduction = Scalar(6.9813170079773181);  // 400 deg/s in rad/s
  p.rate_antiwindup = control::AntiWindup::previous_saturation;
  p.limit_moment = false;
}

/// G_q and G_omega, each a three-axis use of the layer-2 loop block.
template <class Scalar, class AttitudeAugmentation = control::NoAugmentation<Scalar>,
          class RateAugmentation = control::NoAugmentation<Scalar>>
class AttitudeControl {
 public:
  using Params = AttitudeControlParams<Scalar>;
  using AttitudeLoop = control::AxisLoop3<Scalar, AttitudeAugmentation>;
  using RateLoop = control::AxisLoop3<Scalar, RateAugmentation>;

  /// Checks every rule of Params; names the field that fails. configure() calls it first, so a
  /// rejected set leaves the controller as it was.
  static ConfigError validate(const Params& p) noexcept {
    for (int i = 0; i < 3; ++i)
      if (auto e = check_positive(p.rate_limit[i], "rate_limit")) return e;
    if (!all_finite(p.yaw_weight) || !(p.yaw_weight > Scalar(0)) || p.yaw_weight > Scalar(1))
      return config_error(ErrorCode::out_of_range, "yaw_weight", "must be in (0, 1]");
    if (!all_finite(p.moment_limit) || !(p.moment_limit > Scalar(0)) || p.moment_limit > Scalar(1))
      return config_error(ErrorCode::out_of_range, "moment_limit", "must be in (0, 1]");
    if (auto e = check_positive(p.angular_acceleration_cutoff_hz, "angular_acceleration_cutoff_hz"))
      return e;
    if (auto e = check_nonnegative(p.attitude_p, "attitude_p")) return e;
    if (auto e = check_nonnegative(p.rate_p, "rate_p")) return e;
    if (auto e = check_nonnegative(p.rate_i, "rate_i")) return e;
    if (auto e = check_nonnegative(p.rate_d, "rate_d")) return e;
    if (auto e = check_nonnegative(p.rate_k, "rate_k")) return e;
    if (auto e = check_nonnegative(p.rate_ff, "rate_ff")) return e;
    if (std::isnan(p.rate_integrator_reduction) || !(p.rate_integrator_reduction > Scalar(0)))
      return config_error(ErrorCode::not_positive, "rate_integrator_reduction",
                          "must be > 0 (+inf: none)");
    if (p.rate_antiwindup != control::AntiWindup::conditional &&
        p.rate_antiwindup != control::AntiWindup::previous_saturation)
      return config_error(ErrorCode::out_of_range, "rate_antiwindup", "is not an AntiWindup value");
    if (p.angular_acceleration_input != AngularAccelerationInput::notched_gyro &&
        p.angular_acceleration_input != AngularAccelerationInput::filtered_gyro)
      return config_error(ErrorCode::out_of_range, "angular_acceleration_input",
                          "is not an AngularAccelerationInput value");
    if (p.angular_acceleration_filter != AngularAccelerationFilter::exponential &&
        p.angular_acceleration_filter != AngularAccelerationFilter::alpha)
      return config_error(ErrorCode::out_of_range, "angular_acceleration_filter",
                          "is not an AngularAccelerationFilter value");
    for (int i = 0; i < 3; ++i) {
      if (std::isnan(p.rate_integrator_limit[i]) || !(p.rate_integrator_limit[i] > Scalar(0)))
        return config_error(ErrorCode::not_positive, "rate_integrator_limit", "must be > 0");
    }
    if (auto e = check_nonnegative(p.alpha_attitude, "alpha_attitude")) return e;
    if (auto e = check_nonnegative(p.alpha_rate, "alpha_rate")) return e;
    if (auto e = check_positive(p.attitude_dt, "attitude_dt")) return e;
    if (auto e = check_positive(p.rate_dt, "rate_dt")) return e;
    if (!all_finite(p.yaw_torque_cutoff_hz) || p.yaw_torque_cutoff_hz < Scalar(0) ||
        !(p.yaw_torque_cutoff_hz * p.rate_dt < Scalar(0.5)))
      return config_error(ErrorCode::out_of_range, "yaw_torque_cutoff_hz",
                          "must be finite, >= 0 and below half the rate loop's rate");
    if (auto e = validate_compression(p)) return e;
    return validate_gyro_filters(p);
  }

  /// The gain compression at the rate loop's rate, a rejected field named "compression.<field>".
  static ConfigError validate_compression(const Params& p) noexcept {
    auto e = Compression::validate(compression_params(p));
    if (!e) return e;
    static constexpr const char* kNames[][2] = {
        {"gain_min", "compression.gain_min"},       {"highpass_hz", "compression.highpass_hz"},
        {"lowpass_hz", "compression.lowpass_hz"},   {"damping_gain", "compression.damping_gain"},
        {"leakage", "compression.leakage"},         {"dt", "rate_dt"}};
    for (const auto& n : kNames)
      if (std::string_view(e.parameter) == n[0]) e.parameter = n[1];
    return e;
  }

  /// The gyro path's two filters at the rate loop's rate, each checked with the name of its
  /// AttitudeControlParams field.
  static ConfigError validate_gyro_filters(const Params& p) noexcept {
    const Scalar fs = Scalar(1) / p.rate_dt;
    if (Gyro::validate(Gyro::lowpass(fs, p.gyro_cutoff_hz)))
      return config_error(ErrorCode::out_of_range, "gyro_cutoff_hz",
                          "must be finite, >= 0 and below half the rate loop's rate");
    const auto n = Gyro::validate(Gyro::notch(fs, p.gyro_notch_hz, p.gyro_notch_bandwidth_hz));
    if (n && std::string_view(n.parameter) == "bandwidth_hz")
      return config_error(ErrorCode::out_of_range, "gyro_notch_bandwidth_hz",
                          "must be finite, > 0 and below half the rate loop's rate");
    if (n)
      return config_error(ErrorCode::out_of_range, "gyro_notch_hz",
                          "must be finite, >= 0 and below half the rate loop's rate");
    return config_ok();
  }

  ConfigError configure(const Params& p) noexcept {
    if (auto e = validate(p)) return e;
    std::array<control::AxisLoopParams<Scalar>, 3> q{}, w{};
    for (int i = 0; i < 3; ++i) {
      auto& a = q[static_cast<std::size_t>(i)];
      // The yaw error reaching G_q has been scaled by yaw_weight; undo that in the gain so
      // MC_YAW_P keeps its meaning (rad/s per rad of yaw error).
      a.kp = i == 2 ? p.attitude_p[i] / p.yaw_weight : p.attitude_p[i];
      a.output_min = -p.rate_limit[i];
      a.output_max = p.rate_limit[i];
      a.alpha = p.alpha_attitude;
      a.dt = p.attitude_dt;
      auto& b = w[static_cast<std::size_t>(i)];
      b.kp = p.rate_k[i] * p.rate_p[i];
      b.ki = p.rate_k[i] * p.rate_i[i];
      b.kd = p.rate_k[i] * p.rate_d[i];
      b.integrator_limit = p.rate_integrator_limit[i];
      b.integrator_reduction_error = p.rate_integrator_reduction;
      b.antiwindup = p.rate_antiwindup;
      const Scalar limit = p.limit_moment ? p.moment_limit : std::numeric_limits<Scalar>::infinity();
      b.output_min = -limit;
      b.output_max = limit;
      b.alpha = p.alpha_rate;
      b.dt = p.rate_dt;
    }
    // validate() covered every rule of the axis loops' parameters.
    static_cast<void>(attitude_loop_.configure(q));
    static_cast<void>(rate_loop_.configure(w));
    params_ = p;
    inverse_rate_dt_ = Scalar(1) / p.rate_dt;
    static_cast<void>(gyro_lowpass_.configure(Gyro::lowpass(Scalar(1) / p.rate_dt, p.gyro_cutoff_hz)));
    static_cast<void>(gyro_notch_.configure(
        Gyro::notch(Scalar(1) / p.rate_dt, p.gyro_notch_hz, p.gyro_notch_bandwidth_hz)));
    derivative_gain_ = first_order_gain(p.angular_acceleration_filter,
                                        p.angular_acceleration_cutoff_hz, p.rate_dt);
    feedforward_ = p.rate_ff.cwiseAbs().maxCoeff() > Scalar(0);
    yaw_filter_ = p.yaw_torque_cutoff_hz > Scalar(0);
    yaw_gain_ = yaw_filter_ ? first_order_gain(AngularAccelerationFilter::alpha,
                                               p.yaw_torque_cutoff_hz, p.rate_dt)
                            : Scalar(1);
    static_cast<void>(compression_.configure(compression_params(p)));
    reset();
    return config_ok();
  }

  void reset() noexcept {
    attitude_loop_.reset();
    rate_loop_.reset();
    previous_rates_.setZero();
    angular_acceleration_.setZero();
    have_previous_rates_ = false;
    gyro_lowpass_.reset();
    gyro_notch_.reset();
    filtered_rates_.setZero();
    rates_setpoint_.setZero();
    attitude_error_.setZero();
    tracked_setpoint_ = Quat<Scalar>::Identity();
    yaw_moment_ = yaw_offset_ = Scalar(0);
    compression_.reset();
    compression_gain_.setOnes();
  }

  /// G_q: body-rate setpoint, rad/s. yaw_rate: feedforward of the yaw setpoint's rate, rad/s
  /// (world-frame yaw rate, mapped to the body axes).
  Vec3<Scalar> update_attitude(const Quat<Scalar>& q, const Quat<Scalar>& q_sp, Scalar yaw_rate,
                               bool landed) noexcept {
    tracked_setpoint_ = weighted_attitude_setpoint(q, q_sp, params_.yaw_weight);
    attitude_error_ = quaternion_error(q, tracked_setpoint_);
    Vec3<Scalar> ff = Vec3<Scalar>::Zero();
    if (all_finite(yaw_rate)) ff = (q.conjugate() * Vec3<Scalar>::UnitZ()) * yaw_rate;
    rates_setpoint_ = attitude_loop_.step_error(attitude_error_, Vec3<Scalar>::Zero(),
                                                Vec3<Scalar>::Zero(), ff, landed);
    return rates_setpoint_;
  }

  /// G_omega: normalised moment (within +-moment_limit per axis when limit_moment), from the
  /// measured gyro `rates`. The loop (and its augmentation) sees the notched, low-passed gyro;
  /// D acts on the low-passed derivative of the gyro named by angular_acceleration_input, so a
  /// setpoint step does not kick the moment. With yaw_torque_cutoff_hz the yaw moment leaves
  /// through PX4's first-order low-pass. A non-finite gyro sample leaves the filters as they were
  /// and the loop outputs its trim. With gain_compression each axis' moment is first multiplied
  /// by its compression gain (compression_gain()), which then steps with that product.
  Vec3<Scalar> update_rate(const Vec3<Scalar>& rate_sp, const Vec3<Scalar>& rates,
                           bool landed) noexcept {
    const Vec3<Scalar> notched = gyro_notch_.apply(rates);
    filtered_rates_ = gyro_lowpass_.apply(notched);
    const Vec3<Scalar>& differentiated =
        params_.angular_acceleration_input == AngularAccelerationInput::filtered_gyro
            ? filtered_rates_
            : notched;
    if (all_finite(differentiated)) {
      if (have_previous_rates_) {
        const Vec3<Scalar> raw = (differentiated - previous_rates_) * inverse_rate_dt_;
        angular_acceleration_ += derivative_gain_ * (raw - angular_acceleration_);
      }
      previous_rates_ = differentiated;
      have_previous_rates_ = true;
    }
    const Vec3<Scalar> ff =
        feedforward_ ? Vec3<Scalar>(params_.rate_ff.cwiseProduct(rate_sp)) : Vec3<Scalar>::Zero();
    Vec3<Scalar> moment = rate_loop_.step(rate_sp, filtered_rates_, angular_acceleration_, ff, landed);
    if (params_.gain_compression) {
      compression_gain_ = compression_.gains();
      moment = moment.cwiseProduct(compression_gain_);
      compression_.update(moment);
    }
    if (yaw_filter_) {
      yaw_moment_ += yaw_gain_ * (moment[2] - yaw_moment_);
      yaw_offset_ = yaw_moment_ - moment[2];
      moment[2] = yaw_moment_;
    }
    return moment;
  }

  /// The moment the mixer achieved (anti-windup and the rate augmentation's applied control).
  /// With the yaw torque filter the mixer saw the filtered yaw moment; the loop is told what was
  /// cut from that, so an unclipped yaw moment reads as the loop's own output. With
  /// gain_compression the applied moment is divided by the gain that compressed it (k >= k_min
  /// > 0): to the loop, k is part of the actuator, and an unclipped moment again reads as the
  /// loop's own output.
  void report_applied_moment(const Vec3<Scalar>& moment) noexcept {
    if (!yaw_filter_ && !params_.gain_compression) {
      rate_loop_.report_applied(moment);
      return;
    }
    Vec3<Scalar> m = moment;
    if (yaw_filter_) m[2] -= yaw_offset_;
    if (params_.gain_compression) m = m.cwiseQuotient(compression_gain_);
    rate_loop_.report_applied(m);
  }

  AttitudeLoop& attitude_loop() noexcept { return attitude_loop_; }
  RateLoop& rate_loop() noexcept { return rate_loop_; }
  const AttitudeLoop& attitude_loop() const noexcept { return attitude_loop_; }
  const RateLoop& rate_loop() const noexcept { return rate_loop_; }
  const Params& params() const noexcept { return params_; }
  const Vec3<Scalar>& attitude_error() const noexcept { return attitude_error_; }
  const Vec3<Scalar>& angular_acceleration() const noexcept { return angular_acceleration_; }
  /// The gyro as G_omega saw it at its last step (notched and low-passed), rad/s.
  const Vec3<Scalar>& filtered_rates() const noexcept { return filtered_rates_; }
  const Quat<Scalar>& tracked_setpoint() const noexcept { return tracked_setpoint_; }
  /// The gain compression's k that multiplied the last moment, per axis (1 without it).
  const Vec3<Scalar>& compression_gain() const noexcept { return compression_gain_; }
  /// The gain compression itself (its filters' state).
  const GainCompression<Scalar, 3>& compression() const noexcept { return compression_; }

 private:
  using Gyro = Biquad<Scalar, 3>;
  using Compression = GainCompression<Scalar, 3>;

  // The compression's parameters at the rate loop's period.
  static GainCompressionParams<Scalar> compression_params(const Params& p) noexcept {
    GainCompressionParams<Scalar> c = p.compression;
    c.dt = p.rate_dt;
    return c;
  }

  // The gain g of y += g (x - y) at cut-off f and period T (AngularAccelerationFilter).
  static Scalar first_order_gain(AngularAccelerationFilter kind, Scalar f, Scalar T) noexcept {
    const Scalar w = Scalar(2) * Scalar(EIGEN_PI) * f;
    if (kind == AngularAccelerationFilter::alpha) {
      // PX4's AlphaFilter::setCutoffFreq: tau = 1 / (2 pi f), alpha = T / (tau + T).
      const Scalar tau = Scalar(1) / w;
      return T / (tau + T);
    }
    return Scalar(1) - std::exp(-w * T);  // exact for a constant input over one period
  }

  Params params_{};
  Gyro gyro_lowpass_{};
  Gyro gyro_notch_{};
  Vec3<Scalar> filtered_rates_ = Vec3<Scalar>::Zero();
  AttitudeLoop attitude_loop_{};
  RateLoop rate_loop_{};
  Vec3<Scalar> previous_rates_ = Vec3<Scalar>::Zero();
  Vec3<Scalar> angular_acceleration_ = Vec3<Scalar>::Zero();
  Vec3<Scalar> rates_setpoint_ = Vec3<Scalar>::Zero();
  Vec3<Scalar> attitude_error_ = Vec3<Scalar>::Zero();
  Quat<Scalar> tracked_setpoint_ = Quat<Scalar>::Identity();
  Scalar derivative_gain_ = Scalar(1);
  Scalar inverse_rate_dt_ = Scalar(1);  // 1 / rate_dt
  Scalar yaw_gain_ = Scalar(1);         // the yaw torque filter's alpha
  Scalar yaw_moment_ = Scalar(0);       // its state: the yaw moment sent to the mixer
  Scalar yaw_offset_ = Scalar(0);       // filtered minus the loop's own yaw output, last step
  Compression compression_{};
  Vec3<Scalar> compression_gain_ = Vec3<Scalar>::Ones();  // the k applied at the last step
  bool have_previous_rates_ = false;
  bool feedforward_ = false;            // any rate_ff > 0
  bool yaw_filter_ = false;             // yaw_torque_cutoff_hz > 0
};

}  // namespace rcac::vehicle
