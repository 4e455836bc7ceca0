// quadcopter program: the command-line vocabulary of a flight, defined once for every subcommand.
//
// add_flight_options() registers every flag that describes one flight (`quadcopter fly`): the
// plant, the controller and its protections, sensor noise, wind, faults, the mission, the signal
// path and the outputs. A new flight flag (a fault, a plant or sensor option) is added there, to
// FlightFlags if it needs a raw value, to finish_flight_options() if it needs a check CLI11 cannot
// make, and to flag_for() if the library names its parameter. The flags `experiment` and `margin`
// share with `fly` (the signal path, the noise, the drift protections ...) are registered by the
// add_*_option() functions below, which add_flight_options() uses too, so that a flag has one
// name, one help text and one validator whichever subcommand takes it.
//
// Errors: CLI11's own (unknown flag, a value that is not a number, a validator's message), and
// UsageError from finish_flight_options(), each "--flag: what is wrong"; the program prints it on
// one line and exits 2.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "flight.hpp"

namespace quadcopter {

/// A usage error that CLI11 cannot see (a value count, a combination of flags): "--flag: why".
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// CLI11 validators the subcommands share.
namespace check {
/// A finite number >= lo (lo_open: > lo) and <= hi.
CLI::Validator number(double lo, bool lo_open, double hi = 1e308);
/// A finite number >= 0.
inline CLI::Validator non_negative() { return number(0.0, false); }
/// A finite number > 0 (and <= hi).
inline CLI::Validator positive(double hi = 1e308) { return number(0.0, true, hi); }
/// `v` without its description in the help's type names ("INT", not "INT:INT in [0 - 16]": the
/// help text says the range).
inline CLI::Validator quiet(CLI::Validator v) {
  v.description("");
  return v;
}
inline CLI::Validator range(int lo, int hi) { return quiet(CLI::Range(lo, hi)); }
inline CLI::Validator existing_file() { return quiet(CLI::ExistingFile); }
inline CLI::Validator existing_folder() { return quiet(CLI::ExistingDirectory); }
}  // namespace check

// ---- Flags shared by several subcommands (each registered by one function) ----
CLI::Option* add_duration_option(CLI::App& app, double& seconds, const std::string& default_text);
CLI::Option* add_gyro_noise_option(CLI::App& app, double& sigma);
CLI::Option* add_hf_cutoff_option(CLI::App& app, double& hz);
CLI::Option* add_log_every_option(CLI::App& app, int& n);
CLI::Option* add_rcac_config_option(CLI::App& app, std::string& file, const std::string& more);
CLI::Option* add_preset_option(CLI::App& app, std::string& preset);
CLI::Option* add_rate_option(CLI::App& app, double& hz, const std::string& help);
/// --rate-control px4|paper (FlightOptions::rate_control) with the caller's help text.
CLI::Option* add_rate_control_option(CLI::App& app, std::string& rate_control, const std::string& help);
/// --loop px4|paper: the reference loop whose defaults the flight takes (flight.hpp LoopDefaults).
CLI::Option* add_loop_option(CLI::App& app, std::string& loop);
/// Gives each of the preset, the step rate, the rate controller and the gyro cut-off whose flag
/// (--preset, --rate, --rate-control, --gyro-cutoff) was not given the value of `loop`; the
/// cut-off follows the rate controller (default_gyro_cutoff_hz()) when --rate-control is given.
void apply_loop(const std::string& loop, const std::function<bool(const char* flag)>& given, std::string& preset,
                double& rate_hz, std::string& rate_control, double& gyro_cutoff_hz);
/// --gyro-cutoff, --gyro-notch HZ,BW, --latency (docs/signal_path.md).
void add_signal_path_options(CLI::App& app, double& cutoff_hz, std::vector<double>& notch, int& latency,
                             std::map<std::string, CLI::Option*>* opt = nullptr);
/// --rate-p0, and the settings of the drift protections on G_omega: --sigma-mod, --e-mod,
/// --box, --cov-max.
void add_protection_options(CLI::App& app, double& rate_p0, double& sigma, double& e_mod, double& box,
                            double& cov_max, std::map<std::string, CLI::Option*>* opt = nullptr);
/// HZ,BW of --gyro-notch (empty: not given) into hz and bw; throws UsageError.
void notch_values(const std::vector<double>& v, double& hz, double& bw);

/// The flags of one flight and the raw values some of them need before they become
/// FlightOptions (finish_flight_options()).
struct FlightFlags {
  FlightOptions o;
  std::string log_path, summary_path;
  std::string rcac_config, write_rcac_config, write_px4_params;
  bool quiet = false, no_noise = false, allow_incomplete = false;
  double alpha = 1.0;
  std::vector<double> gyro_bias, wind, gust, rotor_fault, dropout, gyro_burst, bias_step, gyro_notch, rate_p;
  std::vector<std::string> gyro_spike, sensor_stuck, sensor_nan, gyro_lag;
  std::vector<double> gyro_scale, attitude_bias, inertia_scale, com_offset, rotor_loss, battery_sag;
  double payload = 0.0;
  std::string step, gate = "on", cascade_hold = "on", supervisor = "on", consistency = "off";
  std::string loop = kPx4Loop.name;
  std::string gain_compression = "off";  ///< --gain-compression (given(): else the controller's default)
  std::string dz_width = "auto";         ///< --dz-width (given(): else auto, fixed with --rcac-config)
  std::map<std::string, CLI::Option*> opt;  // by flag, for "was it given"
  bool given(const std::string& flag) const {
    const auto it = opt.find(flag);
    return it != opt.end() && it->second->count() > 0;
  }
};

/// Registers every flag that describes one flight on `app`.
void add_flight_options(CLI::App& app, FlightFlags& c);
/// Turns the parsed flags into c.o (checks what CLI11 cannot: value counts, formats,
/// combinations) and reads --rcac-config; throws UsageError.
void finish_flight_options(FlightFlags& c);
/// --write-rcac-config, --write-px4-params: returns true when a file was written and the program
/// is done (it flies nothing then); throws UsageError.
bool write_config_files(const FlightFlags& c);
/// The flag for a library parameter name (FlightError::parameter).
std::string flag_for(const std::string& parameter, const FlightFlags& c);

}  // namespace quadcopter
