// quadcopter program: `quadcopter margin` (margin.cpp), the stability margins of the linearised
// body-rate loop.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "flight_options.hpp"

namespace quadcopter {

/// The flags of `quadcopter margin` (defaults: the default signal path, PX4's gains).
struct MarginArgs {
  std::string preset = "x500", axis = "pitch", json_path, along_path, along_out;
  double rate_hz = 400.0, cutoff = 30.0, alpha = 1.0, theta_i = 0.0, along_every = 1.0;
  int latency = 2;
  std::vector<double> notch, kps;
  std::string rate_control = "paper";  ///< "paper" or "px4" (AttitudeControl's D path, as fly)
  std::map<std::string, CLI::Option*> flags;  ///< the signal-path flags (was --gyro-cutoff given)
};

void add_margin_options(CLI::App& app, MarginArgs& args);
/// Prints the margins (and writes --json, --along-out); returns the exit status.
int run_margin(const MarginArgs& args);

}  // namespace quadcopter
