// rcac-replay --rcac-config FILE LOOP.AXIS: the flown configuration replayed on a flight log
// (docs/replay.md). FILE is the quadcopter program's hyperparameter file (docs/tuning.md); every
// setting of the axis's augmentation (updater, regressor and its dt, deadzone, normalisation,
// plausibility gate, drift protections) comes from it, read by the program's own reader, and the
// replay runs the library's RcacAugmentation, the object the flown loop runs: it builds z and phi
// from the logged set-point and measurement, gates, updates and protects as in flight. The input
// is a folder of ulog2csv's CSV files (flight_log.hpp); the replay runs on the armed-and-flying
// segments of the log, resampled onto the rate loop's period, the augmentation reset at each
// segment's start (the flown autopilot resets it at every take-off).
#pragma once

#include <limits>
#include <string>

#include "replay_core.hpp"

namespace rcac_replay {

struct FlownOptions {
  std::string config_file;  ///< --rcac-config FILE
  std::string target;       ///< --rcac-config LOOP.AXIS, e.g. rate.pitch
  /// Which control is fed back as u_prev: adaptive (the flown meaning: the adaptive share of the
  /// applied moment, rcac's own topic), total (the whole torque set-point, what a PX4 log has),
  /// zero, or column (u_prev_column, TOPIC:FIELD).
  std::string u_prev = "adaptive";
  std::string u_prev_column;
  double rate_hz = 0.0;    ///< the rate loop's rate; 0: from the measurement topic's timestamps
  double max_gap_s = 0.0;  ///< a continuous topic older than this is a gap; 0: 3 of its intervals
  double fixed_kp = std::numeric_limits<double>::quiet_NaN();  ///< the loop's fixed K_p (summary)
  /// The plant preset whose rate-loop stability limit the summary compares the total K_p with
  /// (x500, x500-gz, sih, jmavsim; `quadcopter margin`'s model); empty: no comparison.
  std::string margin_preset;
  double margin_cutoff_hz = 40.0;  ///< the log's IMU_GYRO_CUTOFF for that model, Hz
  int margin_latency = 2;          ///< its command latency, rate-loop periods
};

/// Runs the replay; returns the process's exit status (refusals exit through fail()).
int replay_flown(const Options& o, const FlownOptions& f);

}  // namespace rcac_replay
