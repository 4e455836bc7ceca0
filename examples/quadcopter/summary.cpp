// quadcopter program: the JSON summary and the short human summary.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "flight.hpp"

namespace quadcopter {

namespace {
nlohmann::json vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
std::string channel(int c) { return c < 0 ? std::string("none") : sensor_channel_names().at(std::size_t(c)); }
}  // namespace

FlightOutcome flight_outcome(const FlightSummary& s) {
  FlightOutcome r;
  char why[160];
  if (s.non_finite_commands > 0) {
    std::snprintf(why, sizeof why, "%ld steps with a non-finite rotor command",
                  s.non_finite_commands);
    r = {"failed", true, why};
  } else if (s.completed) {
    r.status = "completed";
  } else if (s.duration_s < s.mission_duration_s - 0.5 * s.period_s) {
    r.status = "truncated";  // the user's --duration
  } else {
    std::snprintf(why, sizeof why,
                  "the vehicle ended %.3g m from the mission's end point (more than 0.2 m)",
                  s.final_position_error_m);
    r = {"failed", true, why};
  }
  return r;
}

std::string summary_json(const FlightOptions& o, const FlightSummary& s,
                         const FlightOutcome& outcome) {
  nlohmann::json j;
  j["program"] = "quadcopter";
  j["J_r"] = s.J_r;
  j["J_omega"] = s.J_omega;
  j["hf_moment_ratio"] = s.hf_moment_ratio;
  j["hf_cutoff_hz"] = o.hf_cutoff_hz;
  j["pitch_gain_drift"] = s.pitch_gain_drift;
  j["pitch_gain_growth"] = s.pitch_gain_growth;
  j["oscillation"] = {{"detected", s.oscillation.detected},
                      {"frequency_hz", s.oscillation.frequency_hz},
                      {"onset_s", s.oscillation.onset_s},
                      {"peak_to_floor", s.oscillation.peak_to_floor},
                      {"signal", "pitch-rate error (rate set-point - true pitch rate)"},
                      {"window_s", o.oscillation.window_s},
                      {"min_hz", o.oscillation.min_hz},
                      {"threshold", o.oscillation.threshold},
                      {"sustain_s", o.oscillation.sustain_s}};
  j["duration_s"] = s.duration_s;
  j["mission_duration_s"] = s.mission_duration_s;
  j["steps"] = s.steps;
  j["period_s"] = s.period_s;
  j["completed"] = s.completed;
  j["status"] = outcome.status;
  if (outcome.failed) j["failure"] = outcome.reason;
  j["touchdowns"] = s.touchdowns;
  j["unplanned_touchdowns"] = s.unplanned_touchdowns;
  j["first_unplanned_touchdown_s"] = s.first_unplanned_touchdown_s;
  j["max_impact_speed_mps"] = s.max_impact_speed_mps;
  j["max_position_error_m"] = s.max_position_error_m;
  j["final_position_error_m"] = s.final_position_error_m;
  j["non_finite_commands"] = s.non_finite_commands;
  j["supervisor_alarms"] = s.supervisor_alarms;
  if (s.pitch_deadzone_width >= 0.0) {
    j["pitch_deadzone_width"] = s.pitch_deadzone_width;
    j["pitch_noise_sigma"] = s.pitch_noise_sigma;
  }
  if (s.pitch_error_sigma >= 0.0) j["pitch_error_sigma"] = s.pitch_error_sigma;
  j["wall_time_s"] = s.wall_time_s;
  j["realtime_factor"] = s.realtime_factor;
  j["preset"] = o.preset;
  j["controller"] = o.controller;
  if (o.controller != "fixed") j["deadzone"] = o.deadzone;
  j["precision"] = o.single_precision ? "float" : "double";
  j["seed"] = o.seed;
  j["rate_hz"] = o.rate_hz;
  j["gain_compression"] = o.gain_compression;
  j["signal_path"] = {{"gyro_cutoff_hz", o.gyro_cutoff_hz},
                      {"gyro_notch_hz", o.gyro_notch_hz},
                      {"gyro_notch_bw_hz", o.gyro_notch_bw_hz},
                      {"latency_periods", o.latency},
                      {"rate_control", o.rate_control}};
  j["rate_p"] = vec3(o.rate_p);
  j["alpha"] = {{"r", o.alpha_r}, {"v", o.alpha_v}, {"q", o.alpha_q}, {"omega", o.alpha_w}};
  j["noise"] = {{"gyro", o.gyro_noise},         {"gyro_bias", vec3(o.gyro_bias)},
                {"attitude", o.attitude_noise}, {"position", o.position_noise},
                {"velocity", o.velocity_noise}, {"acceleration", o.acceleration_noise}};
  j["wind"] = {{"mean", vec3(o.wind)}, {"gust_std", vec3(o.gust)},
               {"gust_time_constant", o.gust_time_constant}};
  j["faults"] = {{"rotor", o.fault_rotor},
                 {"beta", o.fault_beta},
                 {"rotor_fault_time", o.fault_time},
                 {"dropout", {o.dropout_start, o.dropout_end}},
                 {"gyro_burst", {o.burst_sigma, o.burst_start, o.burst_end}},
                 {"gyro_spike",
                  {{"axis", o.spike_axis},
                   {"value", o.spike_value},
                   {"time", o.spike_time},
                   {"samples", o.spike_samples}}},
                 {"stuck", {{"channel", channel(o.stuck_channel)}, {"window", {o.stuck_start, o.stuck_end}}}},
                 {"nan", {{"channel", channel(o.nan_channel)}, {"window", {o.nan_start, o.nan_end}}}},
                 {"gyro_bias_step", {{"bias", vec3(o.bias_step)}, {"time", o.bias_step_time}}},
                 {"gyro_scale", {{"error", vec3(o.gyro_scale)}, {"time", o.gyro_scale_time}}},
                 {"gyro_lag",
                  {{"axis", o.lag_axis},
                   {"samples", o.lag_samples},
                   {"window", {o.lag_start, o.lag_end}}}},
                 {"attitude_bias",
                  {{"angle", vec3(o.attitude_bias)}, {"time", o.attitude_bias_time}}}};
  j["vehicle_change"] = {
      {"mass_scale", o.mass_scale},
      {"inertia_scale", vec3(o.inertia_scale)},
      {"com_offset", {o.com_offset[0], o.com_offset[1]}},
      {"motor_time_constant_scale", o.motor_tau_scale},
      {"rotor_loss", {{"rotor", o.loss_rotor}, {"loss", o.loss_fraction}, {"time", o.loss_time}}},
      {"battery_sag", {{"loss", o.sag_loss}, {"window", {o.sag_start, o.sag_end}}}}};
  if (o.step.axis.empty()) {
    j["mission"] = {{"type", "hilbert"},      {"order", o.order},
                    {"spacing", o.spacing},   {"altitude", o.altitude},
                    {"cruise_speed", o.speed}, {"lands", s.lands}};
  } else {
    j["mission"] = {{"type", "step"},         {"axis", o.step.axis}, {"size", o.step.size},
                    {"time", o.step.time},    {"altitude", o.altitude}};
  }
  return j.dump(2) + "\n";
}

void print_summary(const FlightOptions& o, const FlightSummary& s, const FlightOutcome& outcome,
                   std::FILE* out) {
  char size[32];
  std::snprintf(size, sizeof size, "%g", o.step.size);
  const std::string what = o.step.axis.empty() ? "Hilbert order " + std::to_string(o.order)
                                               : "step " + o.step.axis + ":" + size;
  const std::string controller =
      o.controller == "fixed" || o.deadzone == "none" ? o.controller
                                                       : o.controller + " (deadzone " + o.deadzone + ")";
  std::fprintf(out, "quadcopter: %s, %s, %s, %s, seed %llu, alpha r/v/q/w %g/%g/%g/%g\n",
               o.preset.c_str(), controller.c_str(), what.c_str(), o.single_precision ? "float" : "double",
               static_cast<unsigned long long>(o.seed), o.alpha_r, o.alpha_v, o.alpha_q,
               o.alpha_w);
  std::fprintf(out, "  J_r     = %.4f m      (RMS position error)\n", s.J_r);
  std::fprintf(out, "  J_omega = %.4f rad/s  (RMS pitch-rate error)\n", s.J_omega);
  if (s.oscillation.detected)
    std::fprintf(out, "  pitch-rate oscillation at %.2f Hz from %.1f s (peak/floor %.0f)\n",
                 s.oscillation.frequency_hz, s.oscillation.onset_s, s.oscillation.peak_to_floor);
  if (s.pitch_deadzone_width >= 0.0)
    std::fprintf(out, "  pitch-rate deadzone width at the end %.4f rad/s (noise floor sigma-hat %.4f rad/s)\n",
                 s.pitch_deadzone_width, s.pitch_noise_sigma);
  if (s.pitch_error_sigma >= 0.0)
    std::fprintf(out, "  pitch-rate error noise floor in the hover: sigma-hat %.4f rad/s\n",
                 s.pitch_error_sigma);
  const char* status = outcome.status == "truncated" ? "truncated by --duration" : outcome.status.c_str();
  if (s.duration_s > s.mission_duration_s + s.period_s)
    // --duration past the mission: the vehicle holds its end (hovers at the last waypoint, or
    // stays down after a landing) for the rest of the flight. The flight's whole steps may end up
    // to one period after the mission's end (86.67 s is 69333.3 steps at 800 Hz): that is not it.
    std::fprintf(out, "  mission %.2f s (%s), then %s %.2f s; max position error %.3f m\n",
                 s.mission_duration_s, status,
                 // A landing mission runs past its end only until the touchdown (kTouchdownWaitS).
                 s.lands ? "came down until" : "hovered at the last waypoint until",
                 s.duration_s, s.max_position_error_m);
  else
    std::fprintf(out, "  flew %.2f s of the %.2f s mission (%s), max position error %.3f m\n",
                 s.duration_s, s.mission_duration_s, status, s.max_position_error_m);
  if (outcome.failed) std::fprintf(out, "  MISSION FAILED: %s\n", outcome.reason.c_str());
  if (s.unplanned_touchdowns > 0)
    std::fprintf(out,
                 "  HIT THE GROUND: %ld unplanned touchdown(s), the first at %.2f s; max impact "
                 "speed %.2f m/s\n",
                 s.unplanned_touchdowns, s.first_unplanned_touchdown_s, s.max_impact_speed_mps);
  else if (s.touchdowns > 0)
    std::fprintf(out, "  landed (%ld touchdown(s), max impact speed %.2f m/s)\n", s.touchdowns,
                 s.max_impact_speed_mps);
  std::fprintf(out, "  wall time %.3f s, %.0fx real time\n", s.wall_time_s, s.realtime_factor);
}

}  // namespace quadcopter
