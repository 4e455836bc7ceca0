// The paper's experiment on the reference plant (docs/results.md): its configurations (a table,
// kConfigurations), the flight each run is, and the run table.
//
// One run is one flight of the program's one flight runner (flight.hpp, quadcopter::fly()): the
// FlightOptions of flight_options(spec), which `quadcopter fly` flies with the same numbers from
// the flags fly_arguments(spec) gives. The reference loop's plant (SignalPath: x500-gz, or x500
// with --loop paper), default sensor noise except the gyro's (a
// parameter), take-off from the origin, the 16 Hilbert waypoints (5 m grid, 10 m up, 2 m/s
// cruise), then hover at the last waypoint until `duration` (no landing, so RCAC is not restarted
// mid-run). The autopilot runs in float at the loop's step rate (800 Hz, or 400 Hz with --loop
// paper: rate and attitude loops at it, position and velocity 100 Hz). The adaptive configurations fly the paper's augmentations
// (default_adaptive_params, no attitude deadzone and no box projections unless a configuration
// names one, no leakage on G_v, no supervisor); the fixed-gain one the fixed-gain autopilot (which the adaptive autopilot with
// every augmentation disabled is bit for bit, tests/test_rcac_augmentation.cpp).
//
// Metrics (docs/algorithm.md §10), over every autopilot period of the flight:
//   J_r      = sqrt(mean |p_sp - p|^2)                (true position, m)
//   J_omega  = sqrt(mean (q_sp - q)^2)                (true pitch rate, rad/s)
//   hf_moment_ratio, pitch_gain_drift, pitch_gain_growth: metrics.hpp (the same code as the
//              single flight's JSON summary), cutoff hf_cutoff_hz (default kHfCutoffHz = 10 Hz).
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "flight.hpp"
#include "metrics.hpp"
#include "oscillation.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/sim/sim.hpp"
#include "rcac_config.hpp"

namespace quadcopter::experiment {

namespace vehicle = rcac::vehicle;
using rcac::ConfigError;
using rcac::Deadzone;
using rcac::DeadzoneKind;
using Scalar = float;

/// The double nearest the shortest decimal that reads back as x (0.02f -> 0.02, not
/// 0.0199999996): how a float setting is written in summary.json and shown in the help.
inline double shortest_double(Scalar x) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, x).ptr;
  return std::strtod(std::string(buf, end).c_str(), nullptr);
}

/// Drift protections of G_omega (every axis) other than the deadzones (core/protection.hpp).
enum class RateProtection { none, sigma_mod, e_mod, projection, covariance_bound };

/// The values the experiment flies them with (docs/results.md gives the reasoning).
struct ProtectionSettings {
  double sigma = 2.5e-5;      ///< sigma-mod: per 400 Hz update, a 100 s leak time constant
  double e_sigma = 6e-4;      ///< e-mod: per unit |z|; ~100 s at |z| ~ 0.04 (gyro noise 0.05)
  double box = 0.3;           ///< projection: |K_p|, |K_i| <= box
  double cov_max = 0.1;       ///< covariance bound: tr P <= cov_max * tr P0 (rescale)
};

/// The reference loop of the runs: the plant, the step rate, G_omega's rate controller and gyro
/// path, and the command latency (docs/signal_path.md); 0 turns a filter off. The defaults are
/// FlightOptions' (the "px4" loop, flight.hpp kPx4Loop: x500-gz, 800 Hz, PX4 v1.15's rate
/// controller, IMU_GYRO_CUTOFF 40 Hz, no notch) and 2 periods of latency; `--loop paper` flies
/// the paper era's (x500, 400 Hz, paper, 30 Hz).
struct SignalPath {
  std::string preset = kPx4Loop.preset;            ///< FlightOptions::preset
  double rate_hz = kPx4Loop.rate_hz;               ///< FlightOptions::rate_hz, Hz
  double gyro_cutoff_hz = kPx4Loop.gyro_cutoff_hz; ///< gyro low-pass (biquad) cutoff, Hz
  double notch_hz = 0.0;         ///< gyro notch centre, Hz
  double notch_bw_hz = 20.0;     ///< its bandwidth, Hz
  int latency = 2;               ///< command latency, autopilot periods
  std::string rate_control = kPx4Loop.rate_control;  ///< FlightOptions::rate_control ("px4" or "paper")
  std::string loop = kPx4Loop.name;  ///< the --loop these defaults came from (summary.json)
  bool gain_compression = false;       ///< FlightOptions::gain_compression
};

/// One run of the experiment, in the experiment's terms (flight_options() makes it a flight).
struct FlightSpec {
  bool adaptive = false;
  RateProtection protection = RateProtection::none;  ///< on G_omega, every axis
  ProtectionSettings protection_settings{};
  SignalPath signal{};
  Deadzone<Scalar>::Params deadzone{};  ///< on G_omega's pitch axis (kind none: no deadzone)
  /// The deadzone's width set on line from its error's noise floor, starting from `deadzone`'s
  /// (FlightOptions::dz_width_auto; a configuration without deadzone ignores it).
  bool dz_width_auto = false;
  double alpha = 1.0;                   ///< of every loop's fixed-gain output
  std::uint64_t seed = 1;
  double gyro_noise = 0.01;             ///< rad/s, sigma per axis
  double duration = 0.0;                ///< s; <= 0: mission + 5 s
  double hf_cutoff_hz = quadcopter::kHfCutoffHz;
  int log_every = 4;                    ///< keep every n-th period in the log (1: 400 Hz)
  double rate_p0 = 0.0;                 ///< P0 of G_omega's augmentation; <= 0: the default
  /// The hyperparameter file (`--rcac-config`), if given: the augmentation parameters instead of
  /// default_adaptive_params (rate_p0 and the pitch deadzone kind still apply on top).
  std::shared_ptr<const quadcopter::RcacHyperparameters> rcac;
};

/// A run's result: the flight runner's summary (J_r, J_omega, hf_moment_ratio, the oscillation,
/// pitch_gain_drift/growth, pitch_theta_final, duration_s, finite, the touchdowns, the spectrum).
using FlightResult = quadcopter::FlightSummary;

// The metrics (FFT, HF ratio, pitch-gain drift) are the program's, shared with the single flight.
using quadcopter::fft;
using quadcopter::hf_ratio;
using quadcopter::next_pow2;

/// The length of the experiment's mission (order-2 Hilbert, no landing), s.
double mission_duration();

/// The flight of one run, as the flight runner takes it.
quadcopter::FlightOptions flight_options(const FlightSpec& spec);
/// The `quadcopter fly` arguments ("fly" and its flags, without --log / --summary) that fly the
/// same flight with the same numbers; `rcac_config`: the file of spec.rcac, if any. summary.json
/// lists them for every run.
std::vector<std::string> fly_arguments(const FlightSpec& spec, const std::string& rcac_config = "");

/// The columns of a run's CSV log (a selection of the single flight's log, flight.hpp).
const std::vector<std::string>& log_columns();

/// Flies one run; `log` (may be null) receives its rows (log_columns()). Returns a non-finite
/// result if a configuration is rejected (message in `error`).
FlightResult fly(const FlightSpec& spec, quadcopter::RowSink* log, std::string* error = nullptr);

// ---- the experiment table (quadcopter experiment) ----

/// One configuration of the experiment: the autopilot, the deadzone on G_omega's pitch axis and
/// one drift protection on G_omega (every axis). A row added here is flown by every alpha and
/// seed and gets its rows in summary.json and summary.md.
struct Configuration {
  const char* name;
  bool adaptive;
  DeadzoneKind deadzone;
  RateProtection protection;
};

/// The configurations: fixed, the paper's four adaptive ones (no deadzone, N1, N2, N3 on
/// G_omega pitch), and the adaptive autopilot without deadzone plus one drift protection.
inline constexpr Configuration kConfigurations[] = {
    {"fixed", false, DeadzoneKind::none, RateProtection::none},
    {"adaptive", true, DeadzoneKind::none, RateProtection::none},
    {"adaptive-n1", true, DeadzoneKind::hard, RateProtection::none},
    {"adaptive-n2", true, DeadzoneKind::cubic, RateProtection::none},
    {"adaptive-n3", true, DeadzoneKind::smooth, RateProtection::none},
    {"adaptive-sigma", true, DeadzoneKind::none, RateProtection::sigma_mod},
    {"adaptive-emod", true, DeadzoneKind::none, RateProtection::e_mod},
    {"adaptive-projection", true, DeadzoneKind::none, RateProtection::projection},
    {"adaptive-covbound", true, DeadzoneKind::none, RateProtection::covariance_bound},
};
inline constexpr int kNumConfigs = int(sizeof kConfigurations / sizeof kConfigurations[0]);

/// Parameters of the three deadzones (each run uses the one its configuration names).
/// Defaults: the width rule's (rcac::vehicle::rate_deadzone_widths(): s = s1 =
/// kRateDeadzoneWidth, N2 a = 1000, N3 s2 = 2 s1); paper() gives the paper's figures (s = s1 =
/// 0.02 rad/s, a = 1000, s2 = 0.05 rad/s: the library's Deadzone defaults).
struct DeadzoneParams {
  DeadzoneParams();
  static DeadzoneParams paper();
  Deadzone<Scalar>::Params dz{};
};

struct ExperimentOptions {
  std::string out;                  ///< results folder ("" : keep nothing on disk)
  std::vector<double> alphas{1.0, 0.5};
  std::vector<std::uint64_t> seeds{1, 2, 3};  ///< --seeds LIST (e.g. 1,2,3 or 4-9)
  std::vector<std::uint64_t> log_seeds;       ///< seeds whose runs write logs (empty: all)
  double duration = 0.0;            ///< s; <= 0: mission + 5 s
  double gyro_noise = 0.01;         ///< rad/s
  double hf_cutoff_hz = quadcopter::kHfCutoffHz;
  int threads = 2;
  int log_every = 4;
  double rate_p0 = 0.0;             ///< P0 of G_omega's augmentation; <= 0: docs/algorithm.md §9
  DeadzoneParams deadzone{};
  /// --dz-width: "auto" (the deadzones' width set on line from their start `deadzone`), "fixed"
  /// (`deadzone` as given) or "paper" (DeadzoneParams::paper(), fixed).
  std::string dz_width = "auto";
  ProtectionSettings protection{};
  SignalPath signal{};
  int shard = 1, shards = 1;        ///< --shard I/N: fly run k only if k mod N = I - 1
  std::vector<std::string> merge;   ///< --merge DIR (repeated): combine these shards, fly nothing
  std::string rcac_config;          ///< --rcac-config FILE ("" : the library's defaults)
  std::shared_ptr<const quadcopter::RcacHyperparameters> rcac;  ///< its contents
  bool progress = false;            ///< report each finished run on stderr (the program: on)
};

struct RunRecord {
  std::size_t index = 0;  ///< place in the whole run list (run_list())
  int config = 0;
  double alpha = 1.0;
  std::uint64_t seed = 1;
  FlightResult result{};
};

FlightSpec spec_for(int config, double alpha, std::uint64_t seed, const ExperimentOptions& o);
std::string run_name(int config, double alpha, std::uint64_t seed);
/// Parses a seed list "1,2,3", "4-9" or a mix ("1-3,7"): positive integers, ranges lo-hi with
/// lo <= hi, no seed twice, at most 10000. On error returns false and says why in `error`.
bool parse_seeds(const std::string& text, std::vector<std::uint64_t>& seeds, std::string& error);
/// Every (alpha, seed, config) of the experiment, in its fixed order (index = position).
std::vector<RunRecord> run_list(const ExperimentOptions& o);
/// Flies the runs of o's shard of run_list() on o.threads threads; writes logs into o.out if set.
std::vector<RunRecord> run_experiment(const ExperimentOptions& o, std::string* error = nullptr);
std::string summary_json(const std::vector<RunRecord>& runs, const ExperimentOptions& o);
std::string summary_md(const std::vector<RunRecord>& runs, const ExperimentOptions& o);
/// Checks the options the parser cannot (the gyro path, the deadzones, --rcac-config, --merge
/// with --shard) and reads --rcac-config; `width_flag`: a deadzone width flag given ("": none).
/// Returns "" or the usage error ("--flag: why").
std::string finish_options(ExperimentOptions& o, const std::string& width_flag);
/// Flies (or, with o.merge, merges) and writes OUT; `key` is shard_key()'s. Returns the exit
/// status (0, 1 an output or a run's configuration failed, 2 a bad shard, 3 non-finite).
int run_and_write(const ExperimentOptions& o, const std::vector<std::string>& key);

// experiment_shard.cpp: --shard I/N, --merge, `quadcopter experiment-merge`.
bool parse_shard(const std::string& s, int& index, int& count);
/// The arguments that define the run list and its flights (all but --out, --threads, --shard,
/// --merge and their values): shards merged together must have the same.
std::vector<std::string> shard_key(const std::vector<std::string>& args);
/// OUT/runs.json: the key, the shard, the list size and every run's results exactly.
std::string runs_json(const std::vector<RunRecord>& runs, std::size_t total, const ExperimentOptions& o,
                      const std::vector<std::string>& key);
/// The whole list with every run's results from the shards' runs.json (each run exactly once,
/// same key, one split); copies each run's log files into `out`. Throws std::runtime_error.
std::vector<RunRecord> load_shards(const std::vector<std::string>& dirs, const std::vector<std::string>& key,
                                   std::vector<RunRecord> list, const std::string& out);
/// The arguments the shards in `dir` were flown with (its runs.json); throws std::runtime_error.
std::vector<std::string> shard_arguments(const std::string& dir);

}  // namespace quadcopter::experiment
