// quadcopter program: `quadcopter margin` (margin.cpp), the stability margins of the linearised
// body-rate loop.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "flight_options.hpp"

namespace quadcopter {

/// The flags of `quadcopter margin` (defaults: the default reference loop, PX4's gains).
struct MarginArgs {
  std::string preset = kPx4Loop.preset, axis = "pitch", json_path, along_path, along_out;
  double rate_hz = kPx4Loop.rate_hz, cutoff = kPx4Loop.gyro_cutoff_hz, alpha = 1.0, theta_i = 0.0,
         along_every = 1.0;
  int latency = 2;
  std::vector<double> notch, kps;
  std::string rate_control = kPx4Loop.rate_control;  ///< "px4" or "paper" (AttitudeControl's D path, as fly)
  std::string loop = kPx4Loop.name;                 ///< --loop (flight.hpp LoopDefaults)
  std::map<std::string, CLI::Option*> flags;  ///< the loop and signal-path flags (which were given)
};

void add_margin_options(CLI::App& app, MarginArgs& args);
/// Prints the margins (and writes --json, --along-out); returns the exit status.
int run_margin(const MarginArgs& args);

}  // namespace quadcopter
