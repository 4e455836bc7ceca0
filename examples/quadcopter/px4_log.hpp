// quadcopter program: the flight written as PX4's ulog2csv (pyulog) writes a flight log
// (`quadcopter fly --px4-log DIR`; docs/replay.md), so that rcac-replay reads the simulator's
// flight and a PX4 flight through the same reader.
//
// DIR holds one CSV per topic, named quadcopter_<topic>_0.csv (ulog2csv's <log>_<topic>_<instance>
// layout), each with the column `timestamp` first (µs since the start of the flight) and then
// the topic's fields under PX4's names (arrays as name[i]):
//   vehicle_angular_velocity  timestamp_sample, xyz[0..2]   the gyro the rate loop saw (after its
//                                                           notch and low-pass, as PX4's topic)
//   vehicle_rates_setpoint    roll, pitch, yaw              G_q's output, the rate set-point
//   vehicle_torque_setpoint   timestamp_sample, xyz[0..2]   the rate loop's demanded moment
//   vehicle_thrust_setpoint   timestamp_sample, xyz[0..2]   collective thrust (NED: xyz[2] < 0 up)
//   vehicle_status            arming_state                  2 (armed) throughout: written once
//   vehicle_land_detected     landed                        written at the start and on change
//   rcac_rate_adaptive        u[0..2], u_applied[0..2],     rcac's own topic (not PX4's): the rate
//                             theta[0..5]                   augmentations' output, its share of the
//                                                           applied moment (what the next step's
//                                                           retrospective cost uses) and the gains
//                                                           after the step (roll K_p, K_i, pitch
//                                                           K_p, K_i, yaw K_p, K_i shares)
// One row per rate-loop tick (vehicle_status and vehicle_land_detected: on change, as PX4 logs
// them). Numbers are written in the shortest form that reads back to the same double, so a float
// autopilot's values read back exactly too. Every file is written to a temporary file and renamed
// onto its name by close(): a flight that fails leaves DIR's files as they were.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace quadcopter {

/// One rate-loop tick, as the log holds it.
struct Px4LogTick {
  std::int64_t timestamp_us = 0;
  std::array<double, 3> gyro{};        ///< rad/s, body FRD, as the rate loop saw it
  std::array<double, 3> rates_sp{};    ///< rad/s
  std::array<double, 3> torque_sp{};   ///< normalised moment demanded by the rate loop
  double thrust_z = 0.0;               ///< -collective, normalised
  bool landed = true;
  std::array<double, 3> u{};           ///< adaptive output of each axis (0: fixed-gain autopilot)
  std::array<double, 3> u_applied{};   ///< its share of the applied moment (AxisLoopState::adaptive_applied)
  std::array<double, 6> theta{};       ///< (K_p, K_i) shares of roll, pitch, yaw
};

/// The topic names of the log, in the order above.
const std::vector<std::string>& px4_log_topics();

/// Writes the tick rows of one flight into a folder (created when missing).
class Px4LogWriter {
 public:
  /// Throws std::runtime_error naming the folder or file when one cannot be created.
  explicit Px4LogWriter(const std::string& dir);
  ~Px4LogWriter();
  Px4LogWriter(const Px4LogWriter&) = delete;
  Px4LogWriter& operator=(const Px4LogWriter&) = delete;
  void tick(const Px4LogTick& t);
  /// Flushes every file and renames it onto its name; throws std::runtime_error on a write error.
  void close();

 private:
  struct Topic;
  std::vector<std::unique_ptr<Topic>> topics_;
  bool have_landed_ = false, last_landed_ = false;
  long ticks_ = 0;
};

}  // namespace quadcopter
