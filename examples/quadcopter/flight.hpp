// quadcopter program: one flight, configured from a FlightOptions struct.
//
// This header is deliberately light (no Eigen, no rcac headers) so that main.cpp and summary.cpp
// compile fast; the flight itself (a template over the autopilot type) is in flight_impl.hpp and
// is instantiated in flight.cpp only.
//
// Extending:
//   * another controller: add a value to FlightOptions::controller, instantiate
//     fly<YourAutopilot>() in flight.cpp (the `setup` hook configures its augmentations after the
//     autopilot is configured) and dispatch to it in fly(const FlightOptions&, RowSink*);
//   * another subcommand (e.g. an experiment flying several configurations): build FlightOptions
//     (add_flight_options() in flight_options.cpp registers the common flags) and call fly(); a RowSink that
//     keeps the rows in memory gives the whole per-step table without a file.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "metrics.hpp"
#include "oscillation.hpp"
#include "pil_link.hpp"
#include "rcac_config.hpp"

namespace rcac_examples {
class OutputFile;  // ../common/output_file.hpp
}

namespace quadcopter {


/// A step-response flight instead of the mission (`--step AXIS:SIZE`).
struct StepOptions {
  /// "" (no step: fly the Hilbert mission), or one of
  ///   x, y, z: position setpoint step (m, NED) from hover, all loops closed ("hover step");
  ///   yaw:     heading setpoint step (rad), all loops closed;
  ///   roll, pitch: attitude setpoint step (rad). G_r and G_v are opened (alpha_r = alpha_v = 0,
  ///            as in a stabilised flight mode) and the tilt is asked for through the
  ///            acceleration feedforward, a = g tan(angle), so the attitude loop sees a clean step.
  std::string axis;
  double size = 0.0;
  double time = 1.0;  ///< s after the start, when the setpoint steps
};

/// The pitch-rate deadzone's default half-width, rad/s: the library's width rule for the
/// reference vehicle (rcac::vehicle::kRateDeadzoneWidth, equal by a static_assert in flight.cpp;
/// this header stays free of the library's).
inline constexpr double kDeadzoneWidth = 0.15;

struct FlightOptions {
  /// x500 | x500-gz | sih | jmavsim; the reference loop's plant is x500-gz (PX4's Gazebo X500),
  /// the paper-era loop's x500 (base link only; apply_loop()).
  std::string preset = "x500-gz";
  std::string controller = "fixed";  ///< fixed (PX4 gains) | adaptive (RCAC on every loop)
  /// Deadzone on G_omega's pitch adaptive part (adaptive only): none | n1 | n2 | n3, and its
  /// parameters (rad/s; docs/algorithm.md §6.1).
  std::string deadzone = "none";
  /// The adaptive autopilot's hyperparameters from a file (`--rcac-config`; rcac_config.hpp);
  /// null: the library's defaults with `deadzone` on the pitch rate axis. When set, it gives every
  /// augmentation parameter and `deadzone`/dz_* are not used.
  std::shared_ptr<const RcacHyperparameters> rcac;
  // The width rule's widths (kDeadzoneWidth); --dz-width paper: the paper's (the library's
  // Deadzone defaults, 0.02 / 0.02 a 1000 / 0.02-0.05 rad/s).
  double dz_s = kDeadzoneWidth;         ///< n1: s
  double dz_s1 = kDeadzoneWidth;        ///< n2, n3: s1
  double dz_a = 1000.0;                 ///< n2: a
  double dz_s2 = 2.0 * kDeadzoneWidth;  ///< n3: s2
  /// The rate loop's plausibility gate (adaptive only; rcac::vehicle::rate_gate()): on by default.
  bool gate = true;
  /// AutopilotParams::cascade_hold (adaptive only): on by default.
  bool cascade_hold = true;
  /// The adaptation's supervisor and its gyro consistency alarm (adaptive only;
  /// rcac::vehicle::supervise_adaptation()): on by default.
  bool supervisor = true;
  /// The gyro consistency check and its substitute rate alone (rcac::vehicle::RateConsistency),
  /// also for the fixed-gain autopilot: off by default (the adaptive default has it through the
  /// supervisor).
  bool consistency = false;
  /// Hard deadzone half-width on G_q's three axes (adaptive only), rad; < 0: the library's
  /// rcac::vehicle::kAttitudeDeadzone, 0: none.
  double dz_att = -1.0;
  /// Box projections |theta| <= B on G_q's and G_omega's adaptive gains (adaptive only); < 0:
  /// the library's kAttitudeBox, kRateBox; 0: none.
  double att_box = -1.0;
  double rate_box = -1.0;
  /// Sigma-modification on G_v's adaptive gains (adaptive only), per velocity-loop step; < 0: the
  /// library's kVelocityLeakage; 0: none.
  double vel_leak = -1.0;
  /// With `rcac` (a hyperparameter file): the pitch-rate deadzone's kind is `deadzone`, its
  /// widths the file's (the experiment's configurations); false: the file's deadzone as it is.
  bool deadzone_over_file = false;
  /// One more drift protection on G_omega, every axis, on top of the above (adaptive only):
  /// none | sigma | emod | projection | covbound, with its setting (the experiment's
  /// configurations; docs/results.md gives the values).
  std::string rate_protection = "none";
  double sigma_mod = 2.5e-5;       ///< sigma: leakage per 400 Hz update
  double e_mod = 6e-4;             ///< emod: per unit |z|
  double box = 0.3;                ///< projection: |K_p|, |K_i| <= box
  double cov_max = 0.1;            ///< covbound: tr P <= cov_max tr P0 (rescale)
  double rate_p0 = 0.0;            ///< P0 = rate_p0 I of G_omega's augmentations; <= 0: as configured
  bool single_precision = false;   ///< run the autopilot in float (the plant is always double)
  double duration = -1.0;          ///< s; < 0: the whole mission (step flights: 5 s)
  std::uint64_t seed = 1;          ///< sensor noise; the gust uses a seed derived from it

  // Sensor noise (sigma per axis), defaults of rcac::vehicle::SensorParams.
  double gyro_noise = 0.01;          ///< rad/s
  double attitude_noise = 0.002;     ///< rad
  double position_noise = 0.01;      ///< m
  double velocity_noise = 0.02;      ///< m/s
  double acceleration_noise = 0.05;  ///< m/s^2
  std::array<double, 3> gyro_bias{{0.0, 0.0, 0.0}};  ///< rad/s, body FRD

  // alpha per loop: G_r, G_v, G_q, G_omega.
  double alpha_r = 1.0, alpha_v = 1.0, alpha_q = 1.0, alpha_w = 1.0;

  // Wind (world NED, m/s): mean plus a mean-reverting gust of stationary sigma per axis.
  std::array<double, 3> wind{{0.0, 0.0, 0.0}};
  std::array<double, 3> gust{{0.0, 0.0, 0.0}};
  double gust_time_constant = 2.0;  ///< s

  // Faults.
  int fault_rotor = -1;  ///< 0..3, -1 none
  double fault_beta = 1.0;
  double fault_time = 0.0;
  double dropout_start = 0.0, dropout_end = 0.0;  ///< s, [start, end)
  // Sensor faults (rcac::vehicle::FaultParams, include/rcac/sim/faults.hpp), all off here.
  double burst_sigma = 0.0, burst_start = 0.0, burst_end = 0.0;  ///< rad/s; s, [start, end)
  int spike_axis = -1;          ///< 0 roll, 1 pitch, 2 yaw; -1 none
  double spike_value = 0.0;     ///< rad/s
  double spike_time = 0.0;      ///< s
  int spike_samples = 1;
  int stuck_channel = -1;       ///< index into sensor_channel_names(); -1 none
  double stuck_start = 0.0, stuck_end = 0.0;
  int nan_channel = -1;         ///< index into sensor_channel_names(); -1 none
  double nan_start = 0.0, nan_end = 0.0;
  std::array<double, 3> bias_step{{0.0, 0.0, 0.0}};  ///< rad/s, body FRD, added from bias_step_time
  double bias_step_time = 0.0;
  std::array<double, 3> gyro_scale{{0.0, 0.0, 0.0}};  ///< scale-factor error per axis, from time
  double gyro_scale_time = 0.0;
  int lag_axis = -1;             ///< 0 roll, 1 pitch, 2 yaw, 3 all; -1 none
  int lag_samples = 0;           ///< autopilot periods
  double lag_start = 0.0, lag_end = 0.0;
  std::array<double, 3> attitude_bias{{0.0, 0.0, 0.0}};  ///< rad, body rotation vector
  double attitude_bias_time = 0.0;

  // Vehicle changes (rcac::vehicle::VehicleChange, include/rcac/sim/vehicle_change.hpp): the
  // autopilot is set up for the preset, the plant flies the changed vehicle.
  double mass_scale = 1.0;
  std::array<double, 3> inertia_scale{{1.0, 1.0, 1.0}};
  std::array<double, 2> com_offset{{0.0, 0.0}};  ///< body x, y, m
  double motor_tau_scale = 1.0;
  int loss_rotor = -1;  ///< 0..3, -1 none
  double loss_fraction = 0.0, loss_time = 0.0;
  double sag_loss = 0.0, sag_start = 0.0, sag_end = 0.0;

  // Hilbert mission (docs/quadcopter.md "Mission planner").
  int order = 2;
  double spacing = 5.0;   ///< m
  double altitude = 10.0; ///< m
  double speed = 2.0;     ///< cruise speed, m/s

  StepOptions step;

  /// Autopilot step rate (every loop's rate is kept <= it): PX4's multicopter gyro rate,
  /// IMU_GYRO_RATEMAX 800 Hz (rc.mc_defaults); the paper-era loop's 400 Hz.
  double rate_hz = 800.0;

  // The gyro path and the command latency (docs/signal_path.md); 0 turns each off.
  /// PX4 IMU_GYRO_CUTOFF: Butterworth low-pass on G_omega's gyro; 40 Hz from PX4 v1.12 on, the
  /// paper-era loop's 30 Hz (v1.9 to v1.11).
  double gyro_cutoff_hz = 40.0;
  double gyro_notch_hz = 0.0;      ///< PX4 IMU_GYRO_NF0_FRQ: notch centre (0: no notch)
  double gyro_notch_bw_hz = 20.0;  ///< PX4 IMU_GYRO_NF0_BW: notch width
  int latency = 2;                 ///< command latency, autopilot periods
  /// The rate controller and gyro path: "px4" (PX4 v1.15's, the default:
  /// rcac::vehicle::follow_px4_rate_control; G_omega runs at the step rate, as PX4's rate loop
  /// runs on every gyro sample) or "paper" (rcac's loop of the paper's era: D from the notched
  /// gyro, clamp and conditional anti-windup inside the loop).
  std::string rate_control = "px4";
  /// Gain compression on G_omega's moment (AttitudeControlParams::gain_compression, PX4's
  /// defaults).
  bool gain_compression = false;
  /// The pitch-rate deadzone's width set while flying from its error's noise floor
  /// (RcacAugmentation::configure_auto_width; --dz-width auto).
  bool dz_width_auto = false;
  /// G_omega's proportional gains (PX4 MC_ROLLRATE_P, MC_PITCHRATE_P, MC_YAWRATE_P).
  std::array<double, 3> rate_p{{0.15, 0.15, 0.2}};
  double hf_cutoff_hz = kHfCutoffHz;  ///< cutoff of hf_moment_ratio, Hz (metrics.hpp)
  int log_every = 1;       ///< write every n-th step to the log (the summary uses every step)
  /// Folder of the PX4-style log of every rate-loop tick (px4_log.hpp); "": none.
  std::string px4_log;
  OscillationParams oscillation{};    ///< the oscillation measure's settings (oscillation.hpp)
  bool spectrum = false;              ///< keep the pitching moment's binned spectrum in FlightSummary
  /// Processor in the loop (`--pil ELF`, pil_link.hpp): the autopilot's commands come from the
  /// image under QEMU, which gets every tick's sensor sample; the host's float autopilot runs on
  /// the same samples and its commands are compared with the image's. Needs single_precision.
  PilOptions pil;
};

/// The two reference loops the programs fly (`--loop`; docs/signal_path.md §2a). "px4", the
/// default: PX4 v1.15 as it flies a multicopter (rate_control "px4", gyro rate 800 Hz,
/// IMU_GYRO_CUTOFF 40 Hz) on PX4's Gazebo X500 (preset x500-gz). "paper": the loop of the
/// paper's era, as the project flew it before (rate_control "paper", 400 Hz, 30 Hz, preset x500).
struct LoopDefaults {
  const char* name;
  const char* preset;
  double rate_hz;
  double gyro_cutoff_hz;
  const char* rate_control;
};
inline constexpr LoopDefaults kPx4Loop{"px4", "x500-gz", 800.0, 40.0, "px4"};
inline constexpr LoopDefaults kPaperLoop{"paper", "x500", 400.0, 30.0, "paper"};
/// The defaults of loop "px4" or "paper" (anything else: null).
inline const LoopDefaults* loop_defaults(const std::string& name) {
  if (name == kPx4Loop.name) return &kPx4Loop;
  if (name == kPaperLoop.name) return &kPaperLoop;
  return nullptr;
}
/// The gyro cut-off that goes with a rate controller when none is given: PX4's 40 Hz with "px4",
/// the paper era's 30 Hz with "paper".
inline double default_gyro_cutoff_hz(const std::string& rate_control) {
  return rate_control == kPaperLoop.rate_control ? kPaperLoop.gyro_cutoff_hz : kPx4Loop.gyro_cutoff_hz;
}

/// Result of one flight. J_r and J_omega as in docs/algorithm.md §10, over every controller step
/// flown: J_r = sqrt(mean |r_sp - r|^2) with r the true position and r_sp the mission's position
/// setpoint; J_omega = sqrt(mean (omega_sp,pitch - omega_pitch)^2) with omega_sp the rate loop's
/// setpoint (G_q's output) and omega the true body pitch rate.
struct FlightSummary {
  double J_r = 0.0;                ///< m
  double J_omega = 0.0;            ///< rad/s
  double duration_s = 0.0;         ///< simulated (steps * period)
  double mission_duration_s = 0.0; ///< planned length of the mission (step flights: duration)
  long steps = 0;
  double period_s = 0.0;
  double max_position_error_m = 0.0;
  double final_position_error_m = 0.0;  ///< true position vs the mission's end point
  /// whole mission flown, ended within 0.2 m of its end, and no touchdown except the mission's
  /// own landing
  bool completed = false;
  bool lands = true;               ///< the mission ends with a landing (false: hovers at the end)
  long touchdowns = 0;             ///< touchdowns after the first take-off (the landing included)
  long unplanned_touchdowns = 0;   ///< touchdowns while the setpoint was above kPlannedTouchdownM
  double first_unplanned_touchdown_s = -1.0;  ///< s; -1: none
  double max_impact_speed_mps = 0.0;  ///< largest vertical speed at a touchdown, m/s
  long non_finite_commands = 0;    ///< steps whose rotor command was not finite
  long supervisor_alarms = 0;      ///< times the supervisor went from nominal to alarm
  /// With --dz-width auto: the pitch-rate deadzone's width at the end and the noise floor's
  /// sigma-hat it came from, rad/s (-1: fixed width, not written to the summary).
  double pitch_deadzone_width = -1.0;
  double pitch_noise_sigma = -1.0;
  /// The noise floor sigma-hat of the pitch-rate loop's error (set-point - filtered gyro) over
  /// the hover after the mission (its last 20 s at 800 Hz; NoiseFloor, the library's defaults),
  /// rad/s, in every flight with such a hover (-1: none, not written to the summary).
  double pitch_error_sigma = -1.0;
  double wall_time_s = 0.0;        ///< the flight loop (including the log), not the set-up
  double realtime_factor = 0.0;    ///< duration_s / wall_time_s
  // metrics.hpp (the same code as the experiment's summary.json):
  double hf_moment_ratio = 0.0;    ///< share of tau_y's spectral energy above hf_cutoff_hz
  double pitch_gain_drift = 0.0;   ///< largest max(|theta_p|, |theta_i|) of G_omega pitch (fixed: 0)
  double pitch_gain_growth = 0.0;  ///< its value at the end minus at half time (fixed: 0)
  /// Sustained narrow peak in the pitch-rate error omega_sp,pitch - omega_pitch (oscillation.hpp).
  Oscillation oscillation{};
  /// G_omega pitch's adapted gains (theta_p, theta_i) at the end (fixed: 0).
  std::array<double, 2> pitch_theta_final{{0.0, 0.0}};
  /// Every step's errors, moment, adapted gains and rotor command were finite, and so are J_r,
  /// J_omega and hf_moment_ratio.
  bool finite = true;
  /// One-sided |DFT| of tau_y, binned (FlightOptions::spectrum; metrics.hpp hf_ratio()).
  std::vector<double> spectrum_f, spectrum_mag;
};

/// The largest command latency, autopilot periods (rcac::vehicle::kMaxCommandLatency).
inline constexpr int kMaxLatency = 16;

/// A touchdown is the mission's own landing when the setpoint is below this height, m.
inline constexpr double kPlannedTouchdownM = 0.5;

/// The sensor channels of --sensor-stuck / --sensor-nan, by index (rcac::vehicle::SensorChannel).
const std::vector<std::string>& sensor_channel_names();

/// A library configure() rejected a value. `parameter` is the library's name for it
/// (e.g. "gyro_noise", "rotor_fault.beta"); the program maps it to its flag.
struct FlightError : std::runtime_error {
  FlightError(std::string param, const std::string& message)
      : std::runtime_error(message), parameter(std::move(param)) {}
  std::string parameter;
};

/// Receives the per-step table: begin() once with the column names, then row() per step.
class RowSink {
 public:
  virtual ~RowSink() = default;
  virtual void begin(const std::vector<std::string>& columns) = 0;
  virtual void row(const std::vector<double>& values) = 0;
};

/// CSV with a header line; numbers in the shortest form that reads back to the same double, so
/// that equal flights give equal files and quantities recomputed from the file are exact. Written
/// to a temporary file next to the path and renamed onto it by close(): a flight that fails or is
/// interrupted leaves an existing file as it was (../common/output_file.hpp).
class CsvWriter final : public RowSink {
 public:
  /// Throws std::runtime_error when the file cannot be created.
  explicit CsvWriter(const std::string& path);
  ~CsvWriter() override;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  void begin(const std::vector<std::string>& columns) override;
  void row(const std::vector<double>& values) override;
  /// Flushes, closes and renames onto the path; throws std::runtime_error on a write error.
  void close();

 private:
  std::unique_ptr<rcac_examples::OutputFile> file_;
  std::FILE* f_ = nullptr;
  std::string buffer_;
};

/// Passes the named columns of the table on to another sink, in the order given (a log of fewer
/// columns, the experiment's: the same numbers as the whole log's). begin() throws
/// std::runtime_error when a name is not one of the table's columns.
class SelectColumns final : public RowSink {
 public:
  SelectColumns(RowSink& out, std::vector<std::string> names) : out_(out), names_(std::move(names)) {}
  void begin(const std::vector<std::string>& columns) override {
    index_.clear();
    for (const std::string& n : names_) {
      std::size_t i = 0;
      while (i < columns.size() && columns[i] != n) ++i;
      if (i == columns.size()) throw std::runtime_error("the log has no column " + n);
      index_.push_back(i);
    }
    out_.begin(names_);
  }
  void row(const std::vector<double>& values) override {
    picked_.clear();
    for (std::size_t i : index_) picked_.push_back(values[i]);
    out_.row(picked_);
  }

 private:
  RowSink& out_;
  std::vector<std::string> names_;
  std::vector<std::size_t> index_;
  std::vector<double> picked_;
};

/// Flies one flight with the autopilot type AutopilotT (defined in flight_impl.hpp, instantiated
/// in flight.cpp). `setup`, if not null, is called with the configured autopilot before take-off
/// (to configure augmentations). Throws FlightError on a rejected parameter.
template <class AutopilotT>
FlightSummary fly(const FlightOptions& options, RowSink* sink,
                  void (*setup)(AutopilotT&, const FlightOptions&) = nullptr);

/// Dispatches on options.controller and options.single_precision.
FlightSummary fly(const FlightOptions& options, RowSink* sink);

/// The per-step table's column names (the header of the CSV log), in order.
std::vector<std::string> log_columns();

// summary.cpp
/// What a flight came to: "completed" (FlightSummary::completed), "truncated" (--duration ended
/// it before the mission's end: not a failure) or "failed" (the whole mission was flown and the
/// vehicle did not end within 0.2 m of its end, or a rotor command was not finite).
struct FlightOutcome {
  std::string status;
  bool failed = false;
  std::string reason;  ///< why it failed ("" otherwise)
};
FlightOutcome flight_outcome(const FlightSummary& summary);
/// The JSON summary (options, results and outcome).
std::string summary_json(const FlightOptions& options, const FlightSummary& summary,
                         const FlightOutcome& outcome);
/// The short human summary (says so when the mission failed).
void print_summary(const FlightOptions& options, const FlightSummary& summary,
                   const FlightOutcome& outcome, std::FILE* out);

}  // namespace quadcopter
