// quadcopter program: the flight itself, a template over the autopilot type. Include this only
// in flight.cpp (and other translation units that instantiate fly<> for a new autopilot type).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "flight.hpp"
#include "metrics.hpp"
#include "pil/pil_protocol.hpp"
#include "pil_link.hpp"
#include "px4_log.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/core/noise_floor.hpp"
#include "rcac/sim/sim.hpp"

namespace quadcopter {

namespace detail {

using rcac::vehicle::Vec3;

inline void check(const rcac::ConfigError& e) {
  if (e) throw FlightError(e.parameter, e.message);
}

inline rcac::vehicle::PlantParams preset(const std::string& name) {
  rcac::vehicle::PlantParams p;
  if (!rcac::vehicle::plant_preset(name, p))
    throw FlightError("preset", "unknown preset '" + name + "' (x500, x500-gz, sih, jmavsim)");
  return p;
}

inline Vec3<double> vec(const std::array<double, 3>& a) { return Vec3<double>(a[0], a[1], a[2]); }

/// Roll, pitch, yaw (ZYX Euler angles, rad) of a body FRD -> world NED quaternion.
inline Vec3<double> euler(const rcac::vehicle::Quat<double>& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double s = std::clamp(2.0 * (w * y - z * x), -1.0, 1.0);
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return Vec3<double>(roll, std::asin(s), yaw);
}

/// The adapted gains theta (rcac::vehicle::adapted_gains order, kThetaColumns): zero for an
/// autopilot without augmentations (the fixed-gain one).
using Theta = std::array<double, kThetaColumns.size()>;
template <class AutopilotT>
Theta adapted_gains(AutopilotT&) {
  return Theta{};
}
template <class Scalar>
Theta adapted_gains(rcac::vehicle::AdaptiveAutopilot<Scalar>& ap) {
  const auto g = rcac::vehicle::adapted_gains(ap);
  Theta t{};
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = double(g[i]);
  return t;
}

/// The pitch-rate deadzone's width now and its noise floor sigma-hat (FlightOptions::dz_width_auto),
/// rad/s; -1 without augmentations.
template <class AutopilotT>
std::array<double, 2> pitch_deadzone_width(AutopilotT&) {
  return {-1.0, -1.0};
}
template <class Scalar>
std::array<double, 2> pitch_deadzone_width(rcac::vehicle::AdaptiveAutopilot<Scalar>& ap) {
  const auto& a = ap.rate_loop().axis(1).augmentation();
  return {double(a.noise_floor().width()), double(a.noise_floor().sigma())};
}

/// Health of the adaptation's covariance P along the pitch chain (zero without augmentations):
/// G_omega pitch's trace and smallest eigenvalue (2 x 2, closed form), G_q pitch's P (1 x 1).
using Health = std::array<double, 3>;
inline constexpr std::array<const char*, 3> kHealthColumns = {
    "P_rate_pitch_trace", "P_rate_pitch_min_eig", "P_att_pitch"};
template <class AutopilotT>
Health covariance_health(AutopilotT&) {
  return Health{};
}
template <class Scalar>
Health covariance_health(rcac::vehicle::AdaptiveAutopilot<Scalar>& ap) {
  const auto P = ap.rate_loop().axis(1).augmentation().updater().covariance();
  const double a = double(P(0, 0)), b = double(P(0, 1)), d = double(P(1, 1));
  const double half = 0.5 * (a + d), r = std::sqrt(0.25 * (a - d) * (a - d) + b * b);
  const double pq = double(ap.attitude_loop().axis(1).augmentation().updater().covariance()(0, 0));
  return Health{{a + d, half - r, pq}};
}

/// Every column of one step, in log order: f(name, value). The one place that defines the
/// table, so that the header and the rows cannot disagree. `theta`: the adapted gains after the
/// step.
template <class Scalar, class F>
void visit_row(const rcac::vehicle::SimulationRecord<Scalar>& r, const Theta& theta,
               const Health& health, double max_rotor_thrust, F&& f) {
  const auto v3 = [&](const char* a, const char* b, const char* c, const auto& v) {
    f(a, double(v[0]));
    f(b, double(v[1]));
    f(c, double(v[2]));
  };
  const auto quat = [&](const char* w, const char* x, const char* y, const char* z,
                        const auto& q) {
    f(w, double(q.w()));
    f(x, double(q.x()));
    f(y, double(q.y()));
    f(z, double(q.z()));
  };
  const auto& L = r.log;
  f("t", r.time);
  f("landed", L.landed ? 1.0 : 0.0);
  v3("x", "y", "z", r.truth.position);
  v3("x_sp", "y_sp", "z_sp", r.setpoint.position);
  v3("vx", "vy", "vz", r.truth.velocity);
  v3("vx_sp", "vy_sp", "vz_sp", L.velocity.setpoint);  // G_r's output
  quat("qw", "qx", "qy", "qz", r.truth.attitude);
  const rcac::vehicle::Quat<double> q_sp = L.attitude_setpoint.template cast<double>();
  quat("qw_sp", "qx_sp", "qy_sp", "qz_sp", q_sp);
  v3("roll", "pitch", "yaw", euler(r.truth.attitude));
  v3("roll_sp", "pitch_sp", "yaw_sp", euler(q_sp));
  v3("wx", "wy", "wz", r.truth.rates);
  v3("wx_sp", "wy_sp", "wz_sp", L.rate.setpoint);  // G_q's output
  // The pitch-rate error of J_omega and of the oscillation measure (the true rate, not the gyro).
  f("e_w_pitch_true", double(L.rate.setpoint[1]) - r.truth.rates[1]);
  const auto loop = [&](const char* const (&names)[5][3], const auto& l) {
    v3(names[0][0], names[0][1], names[0][2], l.error);
    v3(names[1][0], names[1][1], names[1][2], l.fixed);
    v3(names[2][0], names[2][1], names[2][2], l.adaptive);
    v3(names[3][0], names[3][1], names[3][2], l.output);
    v3(names[4][0], names[4][1], names[4][2], l.integrator);
  };
  // G_r: e = p_sp - p (m), out = v_sp (m/s); G_v: e = v_sp - v, out = a_sp (m/s^2);
  // G_q: e = e_q (rad), out = omega_sp (rad/s); G_omega: e = omega_sp - gyro, out = moment (norm.).
  static const char* const r_names[5][3] = {{"e_r_x", "e_r_y", "e_r_z"},
                                            {"fixed_r_x", "fixed_r_y", "fixed_r_z"},
                                            {"adapt_r_x", "adapt_r_y", "adapt_r_z"},
                                            {"out_r_x", "out_r_y", "out_r_z"},
                                            {"int_r_x", "int_r_y", "int_r_z"}};
  static const char* const v_names[5][3] = {{"e_v_x", "e_v_y", "e_v_z"},
                                            {"fixed_v_x", "fixed_v_y", "fixed_v_z"},
                                            {"adapt_v_x", "adapt_v_y", "adapt_v_z"},
                                            {"out_v_x", "out_v_y", "out_v_z"},
                                            {"int_v_x", "int_v_y", "int_v_z"}};
  static const char* const q_names[5][3] = {{"e_q_roll", "e_q_pitch", "e_q_yaw"},
                                            {"fixed_q_roll", "fixed_q_pitch", "fixed_q_yaw"},
                                            {"adapt_q_roll", "adapt_q_pitch", "adapt_q_yaw"},
                                            {"out_q_roll", "out_q_pitch", "out_q_yaw"},
                                            {"int_q_roll", "int_q_pitch", "int_q_yaw"}};
  static const char* const w_names[5][3] = {{"e_w_roll", "e_w_pitch", "e_w_yaw"},
                                            {"fixed_w_roll", "fixed_w_pitch", "fixed_w_yaw"},
                                            {"adapt_w_roll", "adapt_w_pitch", "adapt_w_yaw"},
                                            {"out_w_roll", "out_w_pitch", "out_w_yaw"},
                                            {"int_w_roll", "int_w_pitch", "int_w_yaw"}};
  loop(r_names, L.position);
  loop(v_names, L.velocity);
  loop(q_names, L.attitude);
  loop(w_names, L.rate);
  v3("m_roll", "m_pitch", "m_yaw", L.moment);  // demanded, normalised
  v3("m_roll_applied", "m_pitch_applied", "m_yaw_applied", L.moment_applied);
  v3("tau_x", "tau_y", "tau_z", L.moment_nm);  // applied, N m
  v3("thrust_sp_x", "thrust_sp_y", "thrust_sp_z", L.thrust_vector);  // world NED, normalised
  f("collective", double(L.collective));
  f("collective_applied", double(L.collective_applied));
  f("thrust_n", 4.0 * max_rotor_thrust * double(L.collective_applied));
  f("saturated", L.mixer_saturated ? 1.0 : 0.0);
  f("u0", r.command[0]);  // as the plant received them (after faults)
  f("u1", r.command[1]);
  f("u2", r.command[2]);
  f("u3", r.command[3]);
  f("sup_state", double(L.supervisor_state));
  f("sup_share", double(L.adaptive_share));
  v3("res_w_roll", "res_w_pitch", "res_w_yaw", L.rate_residual);
  f("rate_suspect", double(L.rate_suspect));
  for (std::size_t i = 0; i < theta.size(); ++i) f(kThetaColumns[i], theta[i]);
  for (std::size_t i = 0; i < health.size(); ++i) f(kHealthColumns[i], health[i]);
}

/// Setpoints of a step flight: hover at `hover`, then at step.time the setpoint steps.
inline rcac::vehicle::TrajectorySetpoint<double> step_setpoint(const StepOptions& s,
                                                               const Vec3<double>& hover,
                                                               double gravity, double t) {
  rcac::vehicle::TrajectorySetpoint<double> sp;
  sp.position = hover;
  if (t < s.time) return sp;
  if (s.axis == "x") sp.position.x() += s.size;
  if (s.axis == "y") sp.position.y() += s.size;
  if (s.axis == "z") sp.position.z() += s.size;
  if (s.axis == "yaw") sp.yaw = s.size;
  // FRD/NED: pitch up tilts the thrust backwards (a_x < 0); roll right tilts it east (a_y > 0).
  if (s.axis == "pitch") sp.acceleration.x() = -gravity * std::tan(s.size);
  if (s.axis == "roll") sp.acceleration.y() = gravity * std::tan(s.size);
  return sp;
}

/// The rate loop's tick as the PX4-style log holds it (px4_log.hpp): `theta` in kThetaColumns
/// order, the adaptive share applied from the loop's state after the mixer's report.
template <class AutopilotT, class Scalar>
Px4LogTick px4_tick(double t, const rcac::vehicle::SimulationRecord<Scalar>& r, AutopilotT& ap,
                    const Theta& theta) {
  Px4LogTick k;
  k.timestamp_us = std::llround(t * 1e6);
  const auto& L = r.log;
  for (int i = 0; i < 3; ++i) {
    const auto j = std::size_t(i);
    k.gyro[j] = double(L.rates_filtered[i]);
    k.rates_sp[j] = double(L.rate.setpoint[i]);
    k.torque_sp[j] = double(L.moment[i]);
    k.u[j] = double(L.rate.adaptive[i]);
    k.u_applied[j] = double(ap.rate_loop().axis(i).state().adaptive_applied);
  }
  k.thrust_z = -double(L.collective);
  k.landed = L.landed;
  for (std::size_t i = 0; i < k.theta.size(); ++i) k.theta[i] = theta[kThetaRatePitch - 2 + i];
  return k;
}

inline bool attitude_step(const StepOptions& s) { return s.axis == "roll" || s.axis == "pitch"; }

// ---- processor in the loop (FlightOptions::pil) ----

/// The adaptive autopilot's augmentation parameters as configured (false: no augmentations).
template <class AutopilotT>
bool configured_adaptive(AutopilotT&, rcac::vehicle::AdaptiveParams<float>&) {
  return false;
}
inline bool configured_adaptive(rcac::vehicle::AdaptiveAutopilot<float>& ap,
                                rcac::vehicle::AdaptiveParams<float>& p) {
  for (int i = 0; i < 3; ++i) {
    const auto k = std::size_t(i);
    p.position[k] = ap.position_loop().axis(i).augmentation().params();
    p.velocity[k] = ap.velocity_loop().axis(i).augmentation().params();
    p.attitude[k] = ap.attitude_loop().axis(i).augmentation().params();
    p.rate[k] = ap.rate_loop().axis(i).augmentation().params();
  }
  return true;
}

/// What the adaptation did on a tick: augmentations that updated theta (of the loops that ran,
/// `ran` as AutopilotLog::ran), rate axes whose plausibility gate holds adaptation frozen, and
/// augmentations held by the cascade hold or suspended by the supervisor (zero without
/// augmentations).
struct AdaptationState {
  int updates = 0, gate_frozen = 0, held = 0, suspended = 0;
};
template <class AutopilotT>
AdaptationState adaptation_state(AutopilotT&, unsigned) {
  return {};
}
inline AdaptationState adaptation_state(rcac::vehicle::AdaptiveAutopilot<float>& ap, unsigned ran) {
  AdaptationState s;
  const auto count = [&](const auto& a, bool ran_now) {
    if (ran_now && a.status() == rcac::StepStatus::updated) ++s.updates;
    if (a.held()) ++s.held;
    if (a.suspended()) ++s.suspended;
  };
  for (int i = 0; i < 3; ++i) {
    count(ap.position_loop().axis(i).augmentation(), (ran & 1u) != 0);
    count(ap.velocity_loop().axis(i).augmentation(), (ran & 2u) != 0);
    count(ap.attitude_loop().axis(i).augmentation(), (ran & 4u) != 0);
    count(ap.rate_loop().axis(i).augmentation(), (ran & 8u) != 0);
    if (ap.rate_loop().axis(i).augmentation().gate_frozen()) ++s.gate_frozen;
  }
  return s;
}

/// The per-tick table of a PIL flight (FlightOptions::pil.ticks).
inline const std::vector<std::string>& pil_columns() {
  static const std::vector<std::string> c = {
      "tick", "t", "instructions", "ran", "landed", "updates", "gate_frozen", "held", "suspended",
      "sup_state", "rate_suspect", "saturated", "equal", "u0", "u1", "u2", "u3",
      "host_u0", "host_u1", "host_u2", "host_u3"};
  return c;
}

/// The image's end of a PIL flight: the link, the tick being flown and the comparison with the
/// host's command. hook() is the Simulation's command hook; it cannot throw (Simulation::step is
/// noexcept), so a failure is kept in `error` and the flight stops after the step.
struct PilRun {
  explicit PilRun(const PilOptions& o) : link(o), replay_tick(o.replay_tick), replay_path(o.replay) {}
  PilLink link;
  long replay_tick;
  std::string replay_path;
  std::vector<std::uint32_t> config;  ///< the configuration message (header and words)
  std::uint32_t calibration = 0;
  long tick = 0;
  long instructions = 0;
  bool equal = true;
  rcac::vehicle::RotorCommand<float> host = rcac::vehicle::RotorCommand<float>::Zero();
  rcac::vehicle::RotorCommand<float> image = rcac::vehicle::RotorCommand<float>::Zero();
  long mismatches = 0;
  long first_mismatch = -1;
  long max_instructions = -1;
  long max_tick = -1;
  std::string error;

  static void hook(void* context, const rcac::vehicle::Estimate<float>& e,
                   const rcac::vehicle::TrajectorySetpoint<float>& sp,
                   rcac::vehicle::RotorCommand<float>& u) noexcept {
    auto& p = *static_cast<PilRun*>(context);
    if (!p.error.empty()) return;
    std::uint32_t w[rcac_pil::kSampleWords];
    std::uint32_t reply[rcac_pil::kReplyWords];
    rcac_pil::pack_sample(e, sp, w);
    try {
      if (p.tick == p.replay_tick) p.write_replay(w);
      p.link.exchange(w, reply);
    } catch (const std::exception& x) {
      p.error = x.what();
      return;
    }
    p.host = u;
    p.equal = true;
    for (int i = 0; i < 4; ++i) {
      p.image[i] = rcac_pil::from_bits(reply[i]);
      if (rcac_pil::bits(p.image[i]) != rcac_pil::bits(u[i])) p.equal = false;
    }
    // SysTick counts 25.6 per instruction under -icount shift=10 (harness.cpp).
    p.instructions = std::lround(double(std::int64_t(reply[4]) - std::int64_t(p.calibration)) / 25.6);
    if (!p.equal) {
      if (p.first_mismatch < 0) p.first_mismatch = p.tick;
      ++p.mismatches;
    }
    if (p.instructions > p.max_instructions) {
      p.max_instructions = p.instructions;
      p.max_tick = p.tick;
    }
    u = p.image;  // the plant flies the target's command
  }

  /// The stream that replays this tick alone: the configuration, kRestore with the image's state
  /// now, the sample, kEnd.
  void write_replay(const std::uint32_t* sample) {
    std::vector<std::uint32_t> s = config;
    const std::vector<std::uint32_t> state = link.dump();
    s.push_back(rcac_pil::kRestore);
    s.push_back(std::uint32_t(state.size()));
    s.insert(s.end(), state.begin(), state.end());
    s.insert(s.end(), sample, sample + rcac_pil::kSampleWords);
    s.push_back(rcac_pil::kEnd);
    std::FILE* f = std::fopen(replay_path.c_str(), "wb");
    if (f == nullptr) throw std::runtime_error(replay_path + ": cannot create");
    const bool ok = std::fwrite(s.data(), 4, s.size(), f) == s.size();
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error(replay_path + ": write error");
  }
};

}  // namespace detail

template <class AutopilotT>
FlightSummary fly(const FlightOptions& o, RowSink* sink,
                  void (*setup)(AutopilotT&, const FlightOptions&)) {
  using namespace rcac::vehicle;
  using Scalar = typename AutopilotT::scalar_type;
  using detail::check;

  SimulationParams sp;
  sp.plant = detail::preset(o.preset);
  sp.sensors.gyro_noise = o.gyro_noise;
  sp.sensors.gyro_bias = detail::vec(o.gyro_bias);
  sp.sensors.attitude_noise = o.attitude_noise;
  sp.sensors.position_noise = o.position_noise;
  sp.sensors.velocity_noise = o.velocity_noise;
  sp.sensors.acceleration_noise = o.acceleration_noise;
  sp.sensors.seed = o.seed;
  sp.wind.mean = detail::vec(o.wind);
  sp.wind.gust_std = detail::vec(o.gust);
  sp.wind.gust_time_constant = o.gust_time_constant;
  sp.wind.seed = o.seed ^ 0x9E3779B97F4A7C15ull;  // independent of the sensor stream
  sp.faults.rotor_fault.rotor = o.fault_rotor;
  sp.faults.rotor_fault.beta = o.fault_beta;
  sp.faults.rotor_fault.start_time = o.fault_time;
  sp.faults.dropout.start_time = o.dropout_start;
  sp.faults.dropout.end_time = o.dropout_end;
  sp.command_latency = o.latency;
  sp.faults.gyro_burst.sigma = o.burst_sigma;
  sp.faults.gyro_burst.start_time = o.burst_start;
  sp.faults.gyro_burst.end_time = o.burst_end;
  sp.faults.gyro_spike.axis = o.spike_axis;
  sp.faults.gyro_spike.value = o.spike_value;
  sp.faults.gyro_spike.time = o.spike_time;
  sp.faults.gyro_spike.samples = o.spike_samples;
  sp.faults.stuck.channel = static_cast<SensorChannel>(o.stuck_channel);
  sp.faults.stuck.start_time = o.stuck_start;
  sp.faults.stuck.end_time = o.stuck_end;
  sp.faults.nan.channel = static_cast<SensorChannel>(o.nan_channel);
  sp.faults.nan.start_time = o.nan_start;
  sp.faults.nan.end_time = o.nan_end;
  sp.faults.bias_step.bias = detail::vec(o.bias_step);
  sp.faults.bias_step.time = o.bias_step_time;
  sp.faults.gyro_scale.error = detail::vec(o.gyro_scale);
  sp.faults.gyro_scale.time = o.gyro_scale_time;
  sp.faults.gyro_lag.axis = o.lag_axis;
  sp.faults.gyro_lag.samples = o.lag_samples;
  sp.faults.gyro_lag.start_time = o.lag_start;
  sp.faults.gyro_lag.end_time = o.lag_end;
  sp.faults.attitude_bias.angle = detail::vec(o.attitude_bias);
  sp.faults.attitude_bias.time = o.attitude_bias_time;
  sp.change.mass_scale = o.mass_scale;
  sp.change.inertia_scale = detail::vec(o.inertia_scale);
  sp.change.com_offset = Eigen::Vector2d(o.com_offset[0], o.com_offset[1]);
  sp.change.motor_time_constant_scale = o.motor_tau_scale;
  sp.change.rotor_loss.rotor = o.loss_rotor;
  sp.change.rotor_loss.loss = o.loss_fraction;
  sp.change.rotor_loss.time = o.loss_time;
  sp.change.battery_sag.loss = o.sag_loss;
  sp.change.battery_sag.start_time = o.sag_start;
  sp.change.battery_sag.end_time = o.sag_end;

  const bool stepping = !o.step.axis.empty();
  AutopilotParams<Scalar> ap;
  ap.step_rate_hz = Scalar(o.rate_hz);
  ap.position_rate_hz = std::min(ap.position_rate_hz, ap.step_rate_hz);
  ap.velocity_rate_hz = std::min(ap.velocity_rate_hz, ap.step_rate_hz);
  ap.attitude_rate_hz = std::min(ap.attitude_rate_hz, ap.step_rate_hz);
  ap.rate_rate_hz = std::min(ap.rate_rate_hz, ap.step_rate_hz);
  if (o.rate_control == "px4") {
    rcac::vehicle::follow_px4_rate_control(ap.attitude);
    ap.rate_rate_hz = ap.step_rate_hz;
  }
  ap.position.alpha_position = Scalar(o.alpha_r);
  ap.position.alpha_velocity = Scalar(o.alpha_v);
  ap.attitude.alpha_attitude = Scalar(o.alpha_q);
  ap.attitude.alpha_rate = Scalar(o.alpha_w);
  ap.attitude.gyro_cutoff_hz = Scalar(o.gyro_cutoff_hz);
  ap.attitude.gyro_notch_hz = Scalar(o.gyro_notch_hz);
  ap.attitude.gyro_notch_bandwidth_hz = Scalar(o.gyro_notch_bw_hz);
  ap.attitude.rate_p = detail::vec(o.rate_p).template cast<Scalar>();
  ap.cascade_hold = o.cascade_hold;
  ap.attitude.gain_compression = o.gain_compression;
  // The supervisor and its gyro check fly with the adaptive autopilot only: the fixed-gain
  // autopilot stays PX4's (FlightOptions::consistency flies the check alone, for comparison).
  if (o.supervisor && o.controller == "adaptive") rcac::vehicle::supervise_adaptation(ap);
  if (o.consistency) {
    ap.consistency.enabled = true;
    ap.consistency.substitute = true;
  }
  if (detail::attitude_step(o.step)) {
    ap.position.alpha_position = Scalar(0);
    ap.position.alpha_velocity = Scalar(0);
  }

  auto sim = std::make_unique<Simulation<AutopilotT>>();
  check(sim->configure(sp, ap));
  if (setup != nullptr) setup(sim->autopilot(), o);

  // The mission (or the step flight's hover point).
  using MissionT = Mission<double, 4096>;  // order <= 6
  auto mission = std::make_unique<MissionT>();
  Vec3<double> hover(0.0, 0.0, -o.altitude);
  double planned = 0.0;
  bool lands = false;  // step flights hover
  if (stepping) {
    if (!(o.altitude > 0.0) || !std::isfinite(o.altitude))
      throw FlightError("altitude", "must be finite and > 0");
    if (!(std::isfinite(o.step.size))) throw FlightError("step", "size must be finite");
    if (detail::attitude_step(o.step) && !(std::abs(o.step.size) < 0.78))
      throw FlightError("step", "a roll or pitch step must be below the 45 deg tilt limit");
    if (!(std::isfinite(o.step.time) && o.step.time >= 0.0))
      throw FlightError("step_time", "must be finite and >= 0");
    planned = o.duration > 0.0 ? o.duration : o.step.time + 4.0;
    PlantState start;
    start.position = hover;
    sim->reset(start);  // airborne: rotors spun up to hover, in trim
  } else {
    HilbertParams<double> hp;
    hp.order = o.order;
    hp.spacing = o.spacing;
    hp.altitude = o.altitude;
    std::vector<Vec3<double>> wp(4096);
    int n = 0;
    check(hilbert_waypoints(hp, wp.data(), int(wp.size()), n));
    MissionParams<double> mp;
    mp.cruise_speed = o.speed;
    check(mission->configure(mp, Vec3<double>::Zero(), wp.data(), n));
    if (o.duration > mission->duration()) {
      // Longer than the mission: hover at the last waypoint instead of landing (a landed vehicle
      // would take off again whenever the ground noise lifts it, restarting RCAC each time).
      mp.land = false;
      check(mission->configure(mp, Vec3<double>::Zero(), wp.data(), n));
    }
    lands = mp.land;
    planned = mission->duration();
    sim->reset();  // at rest on the ground at home
  }

  // Processor in the loop: the image gets the autopilot's configuration as the host has it now
  // (after configure, the setup hook and reset), then every tick's sample.
  std::unique_ptr<detail::PilRun> pil;
  std::unique_ptr<CsvWriter> pil_ticks;
  if (!o.pil.elf.empty()) {
    if constexpr (std::is_same<Scalar, float>::value) {
      if (o.dz_width_auto) throw FlightError("pil", "--dz-width auto is not sent to the image");
      AutopilotParams<float> apf = sim->autopilot().params();
      AdaptiveParams<float> adf;
      const bool adaptive = detail::configured_adaptive(sim->autopilot(), adf);
      std::vector<std::uint32_t> words(rcac_pil::kMaxConfigWords);
      const int n = rcac_pil::config_words<true>(words.data(), int(words.size()), apf, adaptive ? &adf : nullptr);
      if (n < 0) throw FlightError("pil", "the configuration does not fit the image's buffer");
      words.resize(std::size_t(n));
      try {
        if (!o.pil.ticks.empty()) {
          pil_ticks = std::make_unique<CsvWriter>(o.pil.ticks);
          pil_ticks->begin(detail::pil_columns());
        }
        pil = std::make_unique<detail::PilRun>(o.pil);
        pil->config = {rcac_pil::kConfigMagic, adaptive ? rcac_pil::kAdaptive : rcac_pil::kFixed,
                       std::uint32_t(words.size())};
        pil->config.insert(pil->config.end(), words.begin(), words.end());
        pil->calibration = pil->link.configure(adaptive ? rcac_pil::kAdaptive : rcac_pil::kFixed, words);
      } catch (const std::exception& e) {
        throw FlightError("pil", e.what());
      }
      sim->set_command_hook(&detail::PilRun::hook, pil.get());
    } else {
      throw FlightError("pil", "the image runs the float autopilot: needs --float");
    }
  }

  if (o.log_every < 1) throw FlightError("log_every", "must be >= 1");
  const double duration = o.duration > 0.0 ? o.duration : planned;
  if (!(std::isfinite(duration) && duration > 0.0))
    throw FlightError("duration", "must be finite and > 0");
  const double period = sim->period();
  if (duration > kMaxDurationS) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "the flight would last %g s, more than the maximum of %g s",
                  duration, kMaxDurationS);
    throw FlightError("duration", msg);
  }
  const double steps_real = std::ceil(duration / period - 1e-9);
  const long planned_steps = long(steps_real);
  // A landing mission flown for its own length ends when its set-point reaches the ground; the
  // vehicle trails it by centimetres (x500-gz by about 5 cm), so the flight goes on until its
  // touchdown, for at most kTouchdownWaitS. A vehicle that has touched down by the mission's end
  // flies exactly the mission's steps.
  const bool wait_touchdown = lands && !(o.duration > 0.0);
  const long max_steps =
      wait_touchdown ? planned_steps + long(std::ceil(kTouchdownWaitS / period)) : planned_steps;
  long steps = planned_steps;
  const double max_thrust = sim->plant().geometry().max_thrust;
  const double gravity = sim->plant().params().gravity;

  std::unique_ptr<Px4LogWriter> px4;
  if (!o.px4_log.empty()) {
    try {
      px4 = std::make_unique<Px4LogWriter>(o.px4_log);
    } catch (const std::exception& e) {
      throw FlightError("px4_log", e.what());
    }
  }

  std::vector<double> values;
  std::vector<double> pil_row;
  if (sink != nullptr) {
    std::vector<std::string> names;
    detail::visit_row(SimulationRecord<Scalar>{}, detail::Theta{}, detail::Health{}, max_thrust,
                      [&](const char* name, double) { names.emplace_back(name); });
    values.reserve(names.size());
    sink->begin(names);
  }

  FlightSummary s;
  s.period_s = period;
  s.mission_duration_s = planned;
  double sum_r = 0.0, sum_w = 0.0;
  std::vector<double> moment;  // tau_y, N m, per step: hf_moment_ratio
  moment.reserve(std::size_t(max_steps));
  std::vector<double> rate_error;  // omega_sp,pitch - omega_pitch, per step: the oscillation measure
  rate_error.reserve(std::size_t(max_steps));
  PitchGainDrift drift(planned_steps);
  // The noise floor of the pitch-rate loop's own error (rate set-point - filtered gyro, the error
  // a pitch-rate deadzone sees) over the flight's quiet stretches: the library's estimator with
  // its defaults (docs/algorithm.md 6.7) over its last 255 blocks of 64 quiet steps (20 s at
  // 800 Hz): the measured quantity the deadzone width rule is stated in (docs/results.md).
  rcac::NoiseFloor<double, 255> error_floor;
  {
    rcac::NoiseFloorParams<double> fp;
    fp.blocks_needed = 5;
    detail::check(error_floor.configure(fp));
  }
  detail::Theta theta{};
  bool airborne = !sim->plant().landed(), took_off = airborne;
  std::uint8_t supervisor_state = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < max_steps; ++k) {
    // Down (it touched the ground, or is on it): the flight is over.
    if (k >= planned_steps && (s.touchdowns > 0 || sim->plant().landed())) break;
    steps = k + 1;
    const double t = sim->time();  // the simulation's clock at the start of the step
    const TrajectorySetpoint<double> setpoint =
        stepping ? detail::step_setpoint(o.step, hover, gravity, t) : mission->setpoint(t);
    const SimulationRecord<Scalar> r = sim->step(setpoint);
    if (pil) {
      if (!pil->error.empty()) throw FlightError("pil", pil->error);
      if (pil_ticks) {
        const detail::AdaptationState a = detail::adaptation_state(sim->autopilot(), r.log.ran);
        pil_row.clear();
        pil_row.insert(pil_row.end(), {double(pil->tick), t, double(pil->instructions), double(r.log.ran),
                                     r.log.landed ? 1.0 : 0.0, double(a.updates), double(a.gate_frozen),
                                     double(a.held), double(a.suspended), double(r.log.supervisor_state),
                                     double(r.log.rate_suspect), r.log.mixer_saturated ? 1.0 : 0.0,
                                     pil->equal ? 1.0 : 0.0});
        for (int i = 0; i < 4; ++i) pil_row.push_back(double(pil->image[i]));
        for (int i = 0; i < 4; ++i) pil_row.push_back(double(pil->host[i]));
        pil_ticks->row(pil_row);
      }
      ++pil->tick;
    }
    const double e_r = (r.truth.position - r.setpoint.position).squaredNorm();
    const double e_w = double(r.log.rate.setpoint[1]) - r.truth.rates[1];
    sum_r += e_r;
    sum_w += e_w * e_w;
    rate_error.push_back(e_w);
    if (!stepping && !lands && t >= planned)  // the hover after the mission (none if it lands)
      error_floor.update(double(r.log.rate.error[1]), double(r.log.rate.setpoint[1]));
    s.max_position_error_m = std::max(s.max_position_error_m, std::sqrt(e_r));
    if (!r.command.allFinite()) ++s.non_finite_commands;
    const bool landed_now = sim->plant().landed();
    if (airborne && landed_now && took_off) {  // a touchdown during this period
      ++s.touchdowns;
      s.max_impact_speed_mps =
          std::max(s.max_impact_speed_mps, sim->plant().touchdown_velocity().z());
      if (!(-r.setpoint.position.z() < kPlannedTouchdownM)) {
        if (s.unplanned_touchdowns == 0) s.first_unplanned_touchdown_s = t;
        ++s.unplanned_touchdowns;
      }
    }
    airborne = !landed_now;
    took_off = took_off || airborne;
    if (r.log.supervisor_state == 1 && supervisor_state != 1) ++s.supervisor_alarms;
    supervisor_state = r.log.supervisor_state;
    const double m = double(r.log.moment_nm[1]);
    moment.push_back(m);
    theta = detail::adapted_gains(sim->autopilot());
    const double th = drift.add(k, theta[kThetaRatePitch], theta[kThetaRatePitch + 1]);
    if (!std::isfinite(e_r) || !std::isfinite(e_w) || !std::isfinite(m) || !std::isfinite(th) ||
        !r.command.allFinite())
      s.finite = false;
    if (px4 && (r.log.ran & 8u) != 0) px4->tick(detail::px4_tick(t, r, sim->autopilot(), theta));
    if (sink != nullptr && k % o.log_every == 0) {
      values.clear();
      detail::visit_row(r, theta, detail::covariance_health(sim->autopilot()), max_thrust,
                        [&](const char*, double v) { values.push_back(v); });
      sink->row(values);
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  if (pil) {
    try {
      pil->link.finish();
      if (pil_ticks) pil_ticks->close();
    } catch (const std::exception& e) {
      throw FlightError("pil", e.what());
    }
    std::fprintf(stderr, "PIL: %ld ticks on %s; the worst %ld instructions (tick %ld); ", pil->tick,
                 o.pil.cpu.c_str(), pil->max_instructions, pil->max_tick);
    if (pil->mismatches == 0)
      std::fprintf(stderr, "every command bit-identical to the host's\n");
    else
      std::fprintf(stderr, "%ld commands differ from the host's, the first at tick %ld\n",
                   pil->mismatches, pil->first_mismatch);
  }
  if (px4) {
    try {
      px4->close();
    } catch (const std::exception& e) {
      throw FlightError("px4_log", e.what());
    }
  }
  s.steps = steps;
  s.duration_s = double(steps) * period;
  s.J_r = steps > 0 ? std::sqrt(sum_r / double(steps)) : 0.0;
  s.J_omega = steps > 0 ? std::sqrt(sum_w / double(steps)) : 0.0;
  s.hf_moment_ratio = hf_ratio(moment, 1.0 / period, o.hf_cutoff_hz, o.spectrum ? &s.spectrum_f : nullptr,
                               o.spectrum ? &s.spectrum_mag : nullptr);
  s.pitch_theta_final = {{theta[kThetaRatePitch], theta[kThetaRatePitch + 1]}};
  if (!std::isfinite(s.J_r) || !std::isfinite(s.J_omega) || !std::isfinite(s.hf_moment_ratio))
    s.finite = false;
  if (error_floor.ready()) s.pitch_error_sigma = error_floor.sigma();
  if (o.dz_width_auto) {
    const auto w = detail::pitch_deadzone_width(sim->autopilot());
    s.pitch_deadzone_width = w[0];
    s.pitch_noise_sigma = w[1];
  }
  s.pitch_gain_drift = drift.drift();
  s.pitch_gain_growth = drift.growth();
  s.oscillation = detect_oscillation(rate_error, 1.0 / period, o.oscillation);
  // Step flights end at the stepped setpoint (attitude steps drift away from it by design).
  const Vec3<double> end =
      stepping ? detail::step_setpoint(o.step, hover, gravity, 1e300).position : mission->end();
  s.final_position_error_m = (sim->plant().state().position - end).norm();
  s.lands = lands;
  s.completed = !(s.duration_s < planned - 0.5 * period) && s.non_finite_commands == 0 &&
                s.unplanned_touchdowns == 0 &&
                (detail::attitude_step(o.step) || s.final_position_error_m < 0.2);
  s.wall_time_s = std::chrono::duration<double>(t1 - t0).count();
  s.realtime_factor = s.wall_time_s > 0.0 ? s.duration_s / s.wall_time_s : 0.0;
  return s;
}

}  // namespace quadcopter
