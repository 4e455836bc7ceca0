// The paper's experiment on the reference plant (docs/results.md): one flight of the order-2
// Hilbert mission with the fixed-gain or the adaptive autopilot, its metrics, and the run table.
//
// One flight: X500 preset, default sensor noise except the gyro's (a parameter), take-off from
// the origin, the 16 Hilbert waypoints (5 m grid, 10 m up, 2 m/s cruise), then hover at the last
// waypoint until `duration` (no landing, so RCAC is not restarted mid-run). The autopilot runs in
// float at 400 Hz (rate and attitude loops 400 Hz, position and velocity 100 Hz). The fixed-gain
// flight is the adaptive autopilot with every augmentation disabled, which is the fixed-gain
// autopilot bit for bit (tests/test_rcac_augmentation.cpp).
//
// Metrics (docs/algorithm.md §10), over every autopilot period of the flight:
//   J_r      = sqrt(mean |p_sp - p|^2)                (true position, m)
//   J_omega  = sqrt(mean (q_sp - q)^2)                (true pitch rate, rad/s)
//   hf_moment_ratio, pitch_gain_drift, pitch_gain_growth: metrics.hpp (the same code as the
//              single flight's JSON summary), cutoff hf_cutoff_hz (default kHfCutoffHz = 10 Hz).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "metrics.hpp"
#include "oscillation.hpp"
#include "rcac_config.hpp"
#include "rcac/vehicle/adaptive_autopilot.hpp"
#include "rcac/vehicle/vehicle.hpp"

namespace rcac::experiment {

using Scalar = float;
using AP = vehicle::AdaptiveAutopilot<Scalar>;
using Sim = vehicle::Simulation<AP>;

/// Drift protections of G_omega (every axis) other than the deadzones (core/protection.hpp).
enum class RateProtection { none, sigma_mod, e_mod, projection, covariance_bound };

/// The values the experiment flies them with (docs/results.md gives the reasoning).
struct ProtectionSettings {
  double sigma = 2.5e-5;      ///< sigma-mod: per 400 Hz update, a 100 s leak time constant
  double e_sigma = 6e-4;      ///< e-mod: per unit |z|; ~100 s at |z| ~ 0.04 (gyro noise 0.05)
  double box = 0.3;           ///< projection: |K_p|, |K_i| <= box
  double cov_max = 0.1;       ///< covariance bound: tr P <= cov_max * tr P0 (rescale)
};

/// The gyro signal path of G_omega and the command latency (docs/signal_path.md); 0 turns each
/// off. The defaults are PX4's (IMU_GYRO_CUTOFF 30 Hz, no notch) and 2 periods of latency.
struct SignalPath {
  double gyro_cutoff_hz = 30.0;  ///< gyro low-pass (biquad) cutoff, Hz
  double notch_hz = 0.0;         ///< gyro notch centre, Hz
  double notch_bw_hz = 20.0;     ///< its bandwidth, Hz
  int latency = 2;               ///< command latency, autopilot periods
};

struct FlightSpec {
  bool adaptive = false;
  RateProtection protection = RateProtection::none;  ///< on G_omega, every axis
  ProtectionSettings protection_settings{};
  SignalPath signal{};
  Deadzone<Scalar>::Params deadzone{};  ///< on G_omega's pitch axis (kind none: no deadzone)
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
  /// Optional overrides of the augmentation parameters (applied to default_adaptive_params).
  bool override_params = false;
  vehicle::AdaptiveParams<Scalar> params{};
};

/// One logged sample (decimated by log_every).
struct Sample {
  double t = 0;
  std::array<double, 3> p{}, p_sp{}, w{}, w_sp{}, moment{};
  std::array<double, 12> adaptive{};  ///< u_adaptive of G_r, G_v, G_q, G_omega (x y z each)
  std::array<double, 18> theta{};     ///< vehicle::adapted_gains order
};

struct FlightResult {
  double J_r = 0, J_omega = 0, hf_moment_ratio = 0;
  quadcopter::Oscillation oscillation{};  ///< of the pitch-rate error (oscillation.hpp)
  double pitch_gain_drift = 0, pitch_gain_growth = 0;
  std::array<double, 2> pitch_theta_final{};
  double duration = 0;
  bool finite = true;
  std::vector<Sample> log;
  std::vector<double> spectrum_f, spectrum_mag;  ///< one-sided |DFT| of the pitching moment, binned
};

// The metrics (FFT, HF ratio, pitch-gain drift) are the program's, shared with the single flight.
using quadcopter::fft;
using quadcopter::hf_ratio;
using quadcopter::next_pow2;

/// The Hilbert mission of the experiment (no landing: the vehicle hovers at the end).
inline vehicle::Mission<double, 16> experiment_mission() {
  vehicle::HilbertParams<double> hp;
  std::array<vehicle::Vec3<double>, 16> wp{};
  int n = 0;
  static_cast<void>(vehicle::hilbert_waypoints(hp, wp.data(), 16, n));
  vehicle::MissionParams<double> mp;
  mp.land = false;
  vehicle::Mission<double, 16> m;
  static_cast<void>(m.configure(mp, vehicle::Vec3<double>::Zero(), wp.data(), n));
  return m;
}

/// Flies one run. Returns an empty, non-finite-flagged result if a configuration is rejected
/// (message in `error`).
FlightResult fly(const FlightSpec& spec, bool keep_log, std::string* error = nullptr);

// ---- the experiment table (quadcopter experiment) ----

/// The configurations, index 0..8: fixed, the paper's four adaptive ones (no deadzone, N1, N2,
/// N3 on G_omega pitch), and the adaptive autopilot without deadzone plus one drift protection on
/// G_omega (every axis).
inline constexpr int kNumConfigs = 9;
inline constexpr const char* kConfigs[kNumConfigs] = {
    "fixed",          "adaptive",        "adaptive-n1",         "adaptive-n2", "adaptive-n3",
    "adaptive-sigma", "adaptive-emod",   "adaptive-projection", "adaptive-covbound"};

/// Parameters of the three deadzones (each run uses the one its configuration names).
/// Defaults: s = s1 = 0.02 rad/s (the paper's figures), N2 a = 1000 (d = 0.018 rad/s), N3 s2 =
/// 0.05 rad/s.
struct DeadzoneParams {
  DeadzoneParams();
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
/// The subcommand; argv holds the arguments after "experiment".
int experiment_main(int argc, char** argv);

// experiment_shard.cpp: --shard I/N, --merge, `quadcopter experiment-merge`.
bool parse_shard(const std::string& s, int& index, int& count);
/// The arguments that define the run list and its flights (all but --out, --threads, --shard,
/// --merge and their values): shards merged together must have the same.
std::vector<std::string> shard_key(int argc, char** argv);
/// OUT/runs.json: the key, the shard, the list size and every run's results exactly.
std::string runs_json(const std::vector<RunRecord>& runs, std::size_t total, const ExperimentOptions& o,
                      const std::vector<std::string>& key);
/// The whole list with every run's results from the shards' runs.json (each run exactly once,
/// same key, one split); copies each run's log files into `out`. Throws std::runtime_error.
std::vector<RunRecord> load_shards(const std::vector<std::string>& dirs, const std::vector<std::string>& key,
                                   std::vector<RunRecord> list, const std::string& out);
/// `quadcopter experiment-merge DIR... --out DIR`.
int experiment_merge_main(int argc, char** argv);

}  // namespace rcac::experiment
