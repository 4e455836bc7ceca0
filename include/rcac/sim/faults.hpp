// Faults the experiment can switch on (docs/quadcopter.md "Faults"):
//   * rotor fault: from start_time on, rotor `rotor` is capped at beta * max thrust (the
//     normalised command is limited, before the plant, to the command of that steady thrust:
//     beta where thrust is linear in the command; Simulation sets it from the plant's command
//     map with set_rotor_cap_command(); with the lag the thrust decays to the cap with the
//     motor's down time constant);
//   * sensor dropout: during [start_time, end_time) every numeric field of the estimate is NaN
//     (the `landed` flag, a bool, is passed through). The autopilot must ride this out;
//   * gyro burst: during [start_time, end_time) extra white noise of sigma (rad/s, per axis) on
//     the three gyro axes, drawn from the faults' own generator (seed), so the sensor noise of a
//     flight with a burst is the flight without it, sample for sample;
//   * gyro spike: `samples` consecutive gyro samples of `axis` (0 roll, 1 pitch, 2 yaw) replaced
//     by `value` (rad/s), from the first sample at or after `time` (an outlier: a bit flip, a
//     bus glitch);
//   * stuck channel: during [start_time, end_time) one channel (SensorChannel) repeats the value
//     it had at the first sample of the window;
//   * NaN channel: during [start_time, end_time) one channel is NaN (the others are valid);
//   * gyro bias step: from `time` on, `bias` (rad/s, body FRD) is added to the gyro;
//   * gyro scale-factor error: from `time` on, axis i reads (1 + error_i) times its value;
//   * gyro lag: during [start_time, end_time) one axis (or all three) reads the value it had
//     `samples` autopilot periods earlier (a stalled FIFO, a filter misconfigured in flight);
//   * attitude-estimate bias: from `time` on, the attitude estimate is rotated by the body-frame
//     rotation vector `angle` (rad): an estimator that has converged to a wrong tilt.
// Each is off by default; every parameter is validated with its name (validate()). Fixed size,
// no heap: one fault of each kind per flight. Order in apply(): scale factor, bias step, burst,
// lag, spike, stuck, NaN, dropout, attitude bias (so a stuck channel holds the value with bias and
// noise, a lagging one lags the faulty reading, and the NaN wins).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/sim/random.hpp"
#include "rcac/autopilot/types.hpp"

namespace rcac::vehicle {

struct RotorFault {
  int rotor = -1;           ///< 0..3 (plant numbering), -1 = no fault
  double beta = 1.0;        ///< cap as a fraction of max thrust, in [0, 1]
  double start_time = 0.0;  ///< s
};

struct SensorDropout {
  double start_time = 0.0;  ///< s, inclusive
  double end_time = 0.0;    ///< s, exclusive; start_time == end_time: no dropout
};

struct GyroBurst {
  double sigma = 0.0;       ///< rad/s per axis, >= 0 (0: no burst)
  double start_time = 0.0;  ///< s, inclusive
  double end_time = 0.0;    ///< s, exclusive
};

struct GyroSpike {
  int axis = -1;            ///< 0 roll, 1 pitch, 2 yaw; -1 = no spike
  double value = 0.0;       ///< rad/s, finite (the sample's value, not an offset)
  double time = 0.0;        ///< s: the first sample at or after it is replaced
  int samples = 1;          ///< consecutive samples replaced, >= 1
};

/// One scalar channel of the estimate (Estimate<> field and component).
enum class SensorChannel : std::int8_t {
  none = -1,
  gyro_x, gyro_y, gyro_z,                      ///< body rates p, q, r
  position_x, position_y, position_z,          ///< world NED
  velocity_x, velocity_y, velocity_z,          ///< world NED
  acceleration_x, acceleration_y, acceleration_z,
  attitude,                                    ///< the quaternion as a whole (4 components)
};
inline constexpr int kSensorChannels = 13;

/// Names of SensorChannel 0..12 (the program's flag values).
inline constexpr const char* kSensorChannelNames[kSensorChannels] = {
    "gyro-p", "gyro-q", "gyro-r", "pos-x", "pos-y", "pos-z", "vel-x",
    "vel-y",  "vel-z",  "acc-x",  "acc-y", "acc-z", "attitude"};

/// The name table of SensorChannel (rcac::to_string, rcac::from_string): "none" and the names
/// above.
inline constexpr EnumName<SensorChannel> kSensorChannelTable[] = {
    {SensorChannel::none, "none", nullptr},
    {SensorChannel::gyro_x, kSensorChannelNames[0], nullptr},
    {SensorChannel::gyro_y, kSensorChannelNames[1], nullptr},
    {SensorChannel::gyro_z, kSensorChannelNames[2], nullptr},
    {SensorChannel::position_x, kSensorChannelNames[3], nullptr},
    {SensorChannel::position_y, kSensorChannelNames[4], nullptr},
    {SensorChannel::position_z, kSensorChannelNames[5], nullptr},
    {SensorChannel::velocity_x, kSensorChannelNames[6], nullptr},
    {SensorChannel::velocity_y, kSensorChannelNames[7], nullptr},
    {SensorChannel::velocity_z, kSensorChannelNames[8], nullptr},
    {SensorChannel::acceleration_x, kSensorChannelNames[9], nullptr},
    {SensorChannel::acceleration_y, kSensorChannelNames[10], nullptr},
    {SensorChannel::acceleration_z, kSensorChannelNames[11], nullptr},
    {SensorChannel::attitude, kSensorChannelNames[12], nullptr},
};
/// The name table of SensorChannel (found by argument-dependent lookup).
constexpr const auto& enum_names(SensorChannel) noexcept { return kSensorChannelTable; }

struct ChannelWindow {
  SensorChannel channel = SensorChannel::none;  ///< none: no fault
  double start_time = 0.0;  ///< s, inclusive
  double end_time = 0.0;    ///< s, exclusive
};

struct GyroBiasStep {
  Vec3<double> bias = Vec3<double>::Zero();  ///< rad/s, body FRD, finite (zero: no step)
  double time = 0.0;                         ///< s, from then on
};

struct GyroScaleError {
  Vec3<double> error = Vec3<double>::Zero();  ///< per axis, the reading is (1 + error_i) omega_i; > -1
  double time = 0.0;                          ///< s, from then on
};

/// Longest gyro lag a Faults object can replay, in autopilot periods.
inline constexpr int kMaxGyroLag = 64;

struct GyroLag {
  int axis = -1;            ///< 0 roll, 1 pitch, 2 yaw, 3 all three; -1 = no lag
  int samples = 0;          ///< periods of delay, 1..kMaxGyroLag
  double start_time = 0.0;  ///< s, inclusive
  double end_time = 0.0;    ///< s, exclusive
};

struct AttitudeBias {
  Vec3<double> angle = Vec3<double>::Zero();  ///< rotation vector, body FRD, rad (zero: none)
  double time = 0.0;                          ///< s, from then on
};

struct FaultParams {
  RotorFault rotor_fault;
  SensorDropout dropout;
  GyroBurst gyro_burst;
  GyroSpike gyro_spike;
  ChannelWindow stuck;      ///< the channel repeats its value from the window's first sample
  ChannelWindow nan;        ///< the channel is NaN
  GyroBiasStep bias_step;
  GyroScaleError gyro_scale;
  GyroLag gyro_lag;
  AttitudeBias attitude_bias;
  std::uint64_t seed = 0x5EEDFA17ull;  ///< generator of the burst noise
};

namespace detail {
inline ConfigError check_window(double t0, double t1, const char* start, const char* end) noexcept {
  if (!all_finite(t0)) return config_error(ErrorCode::non_finite, start, "must be finite");
  if (!all_finite(t1)) return config_error(ErrorCode::non_finite, end, "must be finite");
  if (t1 < t0) return config_error(ErrorCode::inconsistent, end, "must be >= start_time");
  return config_ok();
}
inline ConfigError check_channel(SensorChannel c, const char* name) noexcept {
  const int i = static_cast<int>(c);
  if (i < -1 || i >= kSensorChannels)
    return config_error(ErrorCode::out_of_range, name, "must be none or a SensorChannel");
  return config_ok();
}
}  // namespace detail

inline ConfigError validate(const FaultParams& p) noexcept {
  const RotorFault& r = p.rotor_fault;
  if (r.rotor < -1 || r.rotor > 3)
    return config_error(ErrorCode::out_of_range, "rotor_fault.rotor", "must be -1 (none) or 0..3");
  if (!all_finite(r.beta))
    return config_error(ErrorCode::non_finite, "rotor_fault.beta", "must be finite");
  if (!(r.beta >= 0.0 && r.beta <= 1.0))
    return config_error(ErrorCode::out_of_range, "rotor_fault.beta", "must be in [0, 1]");
  if (!all_finite(r.start_time))
    return config_error(ErrorCode::non_finite, "rotor_fault.start_time", "must be finite");
  if (!all_finite(p.dropout.start_time))
    return config_error(ErrorCode::non_finite, "dropout.start_time", "must be finite");
  if (!all_finite(p.dropout.end_time))
    return config_error(ErrorCode::non_finite, "dropout.end_time", "must be finite");
  if (p.dropout.end_time < p.dropout.start_time)
    return config_error(ErrorCode::inconsistent, "dropout.end_time", "must be >= start_time");
  const GyroBurst& b = p.gyro_burst;
  if (!all_finite(b.sigma))
    return config_error(ErrorCode::non_finite, "gyro_burst.sigma", "must be finite");
  if (!(b.sigma >= 0.0))
    return config_error(ErrorCode::negative, "gyro_burst.sigma", "must be >= 0");
  if (auto e = detail::check_window(b.start_time, b.end_time, "gyro_burst.start_time",
                                    "gyro_burst.end_time"))
    return e;
  const GyroSpike& k = p.gyro_spike;
  if (k.axis < -1 || k.axis > 2)
    return config_error(ErrorCode::out_of_range, "gyro_spike.axis", "must be -1 (none) or 0..2");
  if (!all_finite(k.value))
    return config_error(ErrorCode::non_finite, "gyro_spike.value", "must be finite");
  if (!all_finite(k.time))
    return config_error(ErrorCode::non_finite, "gyro_spike.time", "must be finite");
  if (k.samples < 1)
    return config_error(ErrorCode::out_of_range, "gyro_spike.samples", "must be >= 1");
  if (auto e = detail::check_channel(p.stuck.channel, "stuck.channel")) return e;
  if (auto e = detail::check_window(p.stuck.start_time, p.stuck.end_time, "stuck.start_time",
                                    "stuck.end_time"))
    return e;
  if (auto e = detail::check_channel(p.nan.channel, "nan.channel")) return e;
  if (auto e = detail::check_window(p.nan.start_time, p.nan.end_time, "nan.start_time",
                                    "nan.end_time"))
    return e;
  if (!all_finite(p.bias_step.bias))
    return config_error(ErrorCode::non_finite, "bias_step.bias", "must be finite");
  if (!all_finite(p.bias_step.time))
    return config_error(ErrorCode::non_finite, "bias_step.time", "must be finite");
  if (!all_finite(p.gyro_scale.error))
    return config_error(ErrorCode::non_finite, "gyro_scale.error", "must be finite");
  if (!(p.gyro_scale.error.minCoeff() > -1.0))
    return config_error(ErrorCode::out_of_range, "gyro_scale.error", "must be > -1");
  if (!all_finite(p.gyro_scale.time))
    return config_error(ErrorCode::non_finite, "gyro_scale.time", "must be finite");
  const GyroLag& l = p.gyro_lag;
  if (l.axis < -1 || l.axis > 3)
    return config_error(ErrorCode::out_of_range, "gyro_lag.axis",
                        "must be -1 (none), 0..2 or 3 (all)");
  if (l.axis >= 0 && (l.samples < 1 || l.samples > kMaxGyroLag))
    return config_error(ErrorCode::out_of_range, "gyro_lag.samples", "must be in 1..64");
  if (auto e = detail::check_window(l.start_time, l.end_time, "gyro_lag.start_time",
                                    "gyro_lag.end_time"))
    return e;
  if (!all_finite(p.attitude_bias.angle))
    return config_error(ErrorCode::non_finite, "attitude_bias.angle", "must be finite");
  if (!(p.attitude_bias.angle.norm() < 3.14159))
    return config_error(ErrorCode::out_of_range, "attitude_bias.angle", "must be below pi rad");
  if (!all_finite(p.attitude_bias.time))
    return config_error(ErrorCode::non_finite, "attitude_bias.time", "must be finite");
  return config_ok();
}

class Faults {
 public:
  /// Validates and adopts `params` (default: no faults).
  ConfigError configure(const FaultParams& params) noexcept {
    if (auto e = validate(params)) return e;
    p_ = params;
    rotor_cap_command_ = p_.rotor_fault.beta;
    reset();
    return config_ok();
  }
  const FaultParams& params() const noexcept { return p_; }

  /// A new flight: the burst generator restarts from its seed, the spike and the stuck value are
  /// re-armed.
  void reset() noexcept {
    rng_.seed(p_.seed);
    bias_step_ = !p_.bias_step.bias.isZero(0.0);  // a zero bias leaves -0 as it is
    spike_left_ = p_.gyro_spike.samples;
    stuck_armed_ = false;
    scale_ = !p_.gyro_scale.error.isZero(0.0);
    attitude_bias_ = !p_.attitude_bias.angle.isZero(0.0);
    if (attitude_bias_) bias_rotation_ = rotation_exp(p_.attitude_bias.angle);
    lag_count_ = 0;
    lag_head_ = 0;
  }

  /// The command the rotor fault caps at: the command whose steady thrust is beta * max thrust on
  /// the flown plant (plant_params.hpp command_for_thrust_fraction()). configure() sets it to
  /// beta, right where thrust is linear in the command.
  void set_rotor_cap_command(double u) noexcept { rotor_cap_command_ = u; }

  bool rotor_fault_active(double t) const noexcept {
    return p_.rotor_fault.rotor >= 0 && t >= p_.rotor_fault.start_time;
  }
  bool dropout_active(double t) const noexcept {
    return t >= p_.dropout.start_time && t < p_.dropout.end_time;
  }

  /// The command the faulty vehicle executes at time t. A NaN entry stays NaN (the plant cuts
  /// that motor), so the fault never hides an invalid command.
  RotorCommand<double> apply(const RotorCommand<double>& u, double t) const noexcept {
    RotorCommand<double> out = u;
    if (rotor_fault_active(t)) {
      double& c = out[p_.rotor_fault.rotor];
      if (c > rotor_cap_command_) c = rotor_cap_command_;
    }
    return out;
  }

  bool burst_active(double t) const noexcept {
    return p_.gyro_burst.sigma > 0.0 && t >= p_.gyro_burst.start_time &&
           t < p_.gyro_burst.end_time;
  }
  static bool in_window(const ChannelWindow& w, double t) noexcept {
    return w.channel != SensorChannel::none && t >= w.start_time && t < w.end_time;
  }

  /// The estimate the autopilot receives at time t (called once per autopilot period, in time
  /// order: the spike and the stuck value count samples).
  void apply(Estimate<double>& e, double t) noexcept {
    if (scale_ && t >= p_.gyro_scale.time)
      e.rates = e.rates.cwiseProduct(Vec3<double>::Ones() + p_.gyro_scale.error);
    if (bias_step_ && t >= p_.bias_step.time) e.rates += p_.bias_step.bias;
    if (burst_active(t)) {
      // Separate statements: the evaluation order of constructor arguments is unspecified.
      const double a = rng_.normal();
      const double b = rng_.normal();
      const double c = rng_.normal();
      e.rates += p_.gyro_burst.sigma * Vec3<double>(a, b, c);
    }
    if (p_.gyro_lag.axis >= 0) lag(e.rates, t);
    if (p_.gyro_spike.axis >= 0 && spike_left_ > 0 && t >= p_.gyro_spike.time) {
      e.rates[p_.gyro_spike.axis] = p_.gyro_spike.value;
      --spike_left_;
    }
    if (in_window(p_.stuck, t)) {
      if (!stuck_armed_) {
        stuck_ = e;
        stuck_armed_ = true;
      }
      copy_channel(stuck_, e, p_.stuck.channel);
    }
    if (in_window(p_.nan, t)) set_nan(e, p_.nan.channel);
    if (dropout_active(t)) all_nan(e);
    if (attitude_bias_ && t >= p_.attitude_bias.time)
      e.attitude = (e.attitude * bias_rotation_).normalized();
  }

 private:
  // Keeps the last kMaxGyroLag readings (every period, so the lag has its history when its window
  // opens) and, inside the window, replaces the lagging axes by the reading `samples` periods old
  // (the oldest one there is, early in the flight).
  void lag(Vec3<double>& rates, double t) noexcept {
    history_[lag_head_] = rates;
    lag_head_ = (lag_head_ + 1) % kMaxGyroLag;
    if (lag_count_ < kMaxGyroLag) ++lag_count_;
    if (!(t >= p_.gyro_lag.start_time && t < p_.gyro_lag.end_time)) return;
    const int back = p_.gyro_lag.samples < lag_count_ - 1 ? p_.gyro_lag.samples : lag_count_ - 1;
    const Vec3<double>& old = history_[(lag_head_ - 1 - back + 2 * kMaxGyroLag) % kMaxGyroLag];
    if (p_.gyro_lag.axis == 3) rates = old;
    else rates[p_.gyro_lag.axis] = old[p_.gyro_lag.axis];
  }

  // The channel's value(s) of `from` into `to`.
  static void copy_channel(const Estimate<double>& from, Estimate<double>& to,
                           SensorChannel c) noexcept {
    const int i = static_cast<int>(c);
    if (c == SensorChannel::attitude) to.attitude = from.attitude;
    else if (i >= 0 && i < 3) to.rates[i] = from.rates[i];
    else if (i >= 3 && i < 6) to.position[i - 3] = from.position[i - 3];
    else if (i >= 6 && i < 9) to.velocity[i - 6] = from.velocity[i - 6];
    else if (i >= 9 && i < 12) to.acceleration[i - 9] = from.acceleration[i - 9];
  }
  // Every numeric field NaN (`landed` is kept).
  static void all_nan(Estimate<double>& e) noexcept {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    e.position.setConstant(nan);
    e.velocity.setConstant(nan);
    e.acceleration.setConstant(nan);
    e.attitude.coeffs().setConstant(nan);
    e.rates.setConstant(nan);
  }
  static void set_nan(Estimate<double>& e, SensorChannel c) noexcept {
    Estimate<double> n;
    all_nan(n);
    copy_channel(n, e, c);
  }

  FaultParams p_;
  double rotor_cap_command_ = 1.0;  // the command of beta * max thrust (set_rotor_cap_command)
  Rng rng_{};
  bool bias_step_ = false;
  int spike_left_ = 1;
  bool stuck_armed_ = false;
  Estimate<double> stuck_{};
  bool scale_ = false;
  bool attitude_bias_ = false;
  Quat<double> bias_rotation_ = Quat<double>::Identity();
  int lag_count_ = 0;
  int lag_head_ = 0;
  Vec3<double> history_[kMaxGyroLag] = {};
};

}  // namespace rcac::vehicle
