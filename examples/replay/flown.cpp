// rcac-replay --rcac-config (flown.hpp): the flight log's topics onto the rate loop's grid, and the
// flown augmentation over its armed-and-flying segments.
#include "flown.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "flight_log.hpp"
#include "rcac/analysis/rate_margin.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac_config_impl.hpp"

namespace rcac_replay {

namespace {

const char* const kAxes[3] = {"roll", "pitch", "yaw"};

/// One signal of the replay: a topic's field, read from the first of several (topic, field)
/// candidates present in the folder (PX4 releases name it differently).
struct Signal {
  std::string what;  // e.g. "measurement"
  TopicSeries series;
  std::string text() const { return series.topic + " " + series.names[0]; }
};

struct Candidate {
  std::string topic, field;
};

bool load(const std::string& dir, const std::vector<Candidate>& candidates, BadRows policy, Signal& out) {
  for (const auto& c : candidates) {
    const std::string file = find_topic(dir, c.topic);
    if (file.empty()) continue;
    out.series = read_topic(file, c.topic, {c.field}, policy);
    return true;
  }
  return false;
}

std::string names_of(const std::vector<Candidate>& candidates) {
  std::string t;
  for (const auto& c : candidates) t += (t.empty() ? "" : ", or ") + c.topic + " " + c.field;
  return t;
}

Signal require(const std::string& dir, const std::string& what, const std::vector<Candidate>& candidates,
               BadRows policy, const std::string& hint = "") {
  Signal s;
  s.what = what;
  if (!load(dir, candidates, policy, s))
    fail(dir + ": no " + what + " topic (looked for <log>_<topic>_0.csv of " + names_of(candidates) + ")" + hint);
  return s;
}

std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

template <class Scalar>
int run(const Options& o, const FlownOptions& f, int axis, const quadcopter::RcacHyperparameters& h) {
  const std::string& dir = o.input;
  const BadRows policy = o.bad_rows == "skip" ? BadRows::skip : BadRows::refuse;
  const std::string a = std::to_string(axis);
  // The topics, per PX4 release (docs/replay.md's table).
  Signal meas = require(dir, "measurement (gyro)",
                        {{"vehicle_angular_velocity", "xyz[" + a + "]"},
                         {"vehicle_attitude", std::string(kAxes[axis]) + "speed"},
                         {"sensor_combined", "gyro_rad[" + a + "]"}},
                        policy);
  Signal sp = require(dir, "rate set-point", {{"vehicle_rates_setpoint", kAxes[axis]}}, policy);
  Signal armed = require(dir, "arming state", {{"vehicle_status", "arming_state"}, {"actuator_armed", "armed"}},
                         policy, ": cannot tell when the vehicle was armed");
  const bool armed_is_status = armed.series.topic == "vehicle_status";
  Signal landed = require(dir, "land detector", {{"vehicle_land_detected", "landed"}}, policy,
                          ": cannot tell when the vehicle flew");
  Signal thrust;
  const bool have_thrust =
      load(dir, {{"vehicle_thrust_setpoint", "xyz[2]"}, {"actuator_controls_0", "control[3]"}}, policy, thrust);
  const bool thrust_is_ned = have_thrust && thrust.series.topic == "vehicle_thrust_setpoint";
  Signal up;  // u_prev's source (none for zero)
  std::string up_text;
  if (f.u_prev == "adaptive") {
    up = require(dir, "adaptive share (rcac's own topic)", {{"rcac_rate_adaptive", "u_applied[" + a + "]"}},
                 policy,
                 ": --u-prev adaptive (the default) needs the adaptive share the flown loop fed back, which only a "
                 "flight with RCAC logs; for a flight without it say --u-prev total (the logged torque set-point) "
                 "or zero");
    up_text = "adaptive, the adaptive share of the applied moment (" + up.text() +
              "), what the flown loop feeds back to its updater";
  } else if (f.u_prev == "total") {
    up = require(dir, "torque set-point",
                 {{"vehicle_torque_setpoint", "xyz[" + a + "]"}, {"actuator_controls_0", "control[" + a + "]"}},
                 policy);
    up_text = "total, the whole torque set-point (" + up.text() +
              "), not the adaptive share the flown loop feeds back";
  } else if (f.u_prev == "column") {
    const auto colon = f.u_prev_column.find(':');
    if (f.u_prev_column.empty() || colon == std::string::npos || colon == 0 || colon + 1 == f.u_prev_column.size())
      fail("--u-prev-column: expected TOPIC:FIELD (e.g. vehicle_torque_setpoint:xyz[1]), got '" + f.u_prev_column +
           "'");
    up = require(dir, "--u-prev-column", {{f.u_prev_column.substr(0, colon), f.u_prev_column.substr(colon + 1)}},
                 policy);
    up_text = "column " + up.text();
  } else {
    up_text = "zero";
  }
  const bool have_up = f.u_prev != "zero";

  // The rate loop's period on the grid.
  double rate_hz = f.rate_hz;
  std::string rate_text = "--rate-hz";
  if (rate_hz <= 0.0) {
    const std::int64_t m = meas.series.median_interval();
    if (m <= 0) fail(meas.series.file + ": fewer than two samples: cannot tell the rate loop's rate (give --rate-hz)");
    rate_hz = std::round(1e6 / double(m));
    rate_text = "the median interval of " + meas.series.topic + " (give --rate-hz for the rate the loop ran at)";
  }
  const std::int64_t period_us = std::llround(1e6 / rate_hz);
  if (period_us < 1) fail("--rate-hz: above 1 MHz, finer than the log's microsecond timestamps");

  // Each continuous signal's gap bound.
  std::vector<Signal*> continuous{&meas, &sp};
  if (have_up) continuous.push_back(&up);
  std::vector<std::int64_t> gap;
  for (Signal* s : continuous) {
    const std::int64_t g = f.max_gap_s > 0.0 ? std::llround(f.max_gap_s * 1e6)
                                              : std::max<std::int64_t>(3 * s->series.median_interval(), period_us);
    gap.push_back(g);
  }

  // The augmentation the flight configures from the file: resolve() with the loop's rate.
  rcac::vehicle::AutopilotParams<Scalar> ap;
  ap.rate_rate_hz = Scalar(rate_hz);
  const auto params = quadcopter::resolve<Scalar>(h, ap);
  using Aug = rcac::vehicle::RateRcac<Scalar>;
  auto aug = std::make_unique<Aug>();
  if (auto e = aug->configure(params.rate[std::size_t(axis)]))
    fail("--rcac-config: " + f.config_file + ": " + f.target + "." + e.parameter + ": " + e.message);
  if (!aug->enabled())
    std::cerr << "rcac-replay: note: " << f.target << " is disabled in " << f.config_file
              << " (\"enabled\": false): u = 0 and the gains stay at theta0\n";

  std::int64_t t0 = 0, t_end = std::numeric_limits<std::int64_t>::max();
  std::vector<Signal*> all = continuous;
  all.push_back(&armed);
  all.push_back(&landed);
  if (have_thrust) all.push_back(&thrust);
  for (Signal* s : all) t0 = std::max(t0, s->series.t.front());
  for (Signal* s : continuous) t_end = std::min(t_end, s->series.t.back());

  RowWriter out(o.output);
  out.text("timestamp,segment,e,z,u_prev,u,theta_0,theta_1,status");
  out.end_row();
  // ht and hu are only read when their topic exists (else they hold the set-point, unused).
  Hold hm(meas.series), hs(sp.series), ha(armed.series), hl(landed.series), ht(have_thrust ? thrust.series : sp.series),
      hu(have_up ? up.series : sp.series);
  std::vector<Hold*> holds{&hm, &hs};
  if (have_up) holds.push_back(&hu);
  Counts counts;
  long grid = 0, flying_points = 0, stale = 0, segments = 0, non_finite = 0;
  bool in_segment = false;
  Scalar u_prev = Scalar(0);
  for (std::int64_t t = t0; t <= t_end; t += period_us) {
    ++grid;
    ha.at(t);
    hl.at(t);
    const double arm = ha.value(0);
    // State fields are whole numbers: arming_state 2 is ARMED, armed and landed are 0 or 1.
    bool flying = (armed_is_status ? std::lround(arm) == 2 : arm > 0.5) && hl.value(0) < 0.5;
    if (have_thrust) {
      ht.at(t);
      flying = flying && (thrust_is_ned ? ht.value(0) < 0.0 : ht.value(0) > 0.0);
    }
    bool fresh = true;
    for (std::size_t i = 0; i < holds.size(); ++i) fresh = holds[i]->at(t) && holds[i]->age(t) <= gap[i] && fresh;
    if (flying) ++flying_points;
    if (flying && !fresh) ++stale;
    if (!flying || !fresh) {
      in_segment = false;
      continue;
    }
    if (!in_segment) {
      // A take-off, or the end of a gap: the flown autopilot resets the augmentation at take-off,
      // and across a gap the retrospective cost would pair samples that are not consecutive.
      aug->reset();
      u_prev = Scalar(0);
      in_segment = true;
      ++segments;
    }
    const Scalar setpoint = to_scalar<Scalar>(hs.value(0));
    const Scalar e = setpoint - to_scalar<Scalar>(hm.value(0));
    if (!rcac::all_finite(e)) {
      // The flown loop holds its output on a non-finite sample and does not step its augmentation.
      ++non_finite;
      continue;
    }
    const Scalar used_u_prev = u_prev;
    const Scalar u = aug->step_adaptive(e, setpoint, used_u_prev);
    counts.add(aug->status());
    u_prev = have_up ? to_scalar<Scalar>(hu.value(0)) : Scalar(0);
    const auto theta = aug->theta();
    out.number(t);
    out.text(",");
    out.number(segments);
    out.text(",");
    out.number(e);
    out.text(",");
    out.number(aug->performance());
    out.text(",");
    out.number(used_u_prev);
    out.text(",");
    out.number(u);
    out.text(",");
    out.number(theta(0));
    out.text(",");
    out.number(theta(1));
    out.text(",");
    out.text(rcac::to_string(aug->status()));
    out.end_row();
  }
  if (counts.rows == 0) {
    fail(dir + ": no armed-and-flying samples to replay (" + std::to_string(grid) + " grid points at " +
         number_text(rate_hz) + " Hz, " + std::to_string(flying_points) + " flying: armed (" + armed.text() +
         (armed_is_status ? " = 2" : " != 0") + "), not landed (" + landed.text() + " = 0)" +
         (have_thrust ? std::string(", thrusting (") + thrust.text() + (thrust_is_ned ? " < 0)" : " > 0)") : "") +
         (stale > 0 ? ", " + std::to_string(stale) + " of them in gaps of a topic" : std::string()) +
         "): a bench or ground log has no flight to replay");
  }
  out.finish();

  const auto theta = aug->theta();
  std::cerr << "rcac-replay: " << f.target << " of " << f.config_file << " ("
            << (sizeof(Scalar) == sizeof(float) ? "float" : "double") << "), the rate loop at "
            << number_text(rate_hz) << " Hz (from " << rate_text << ")\n"
            << "rcac-replay: e = " << sp.text() << " - " << meas.text()
            << ", zero-order hold onto the rate loop's period; flying: armed (" << armed.text()
            << (armed_is_status ? " = 2" : " != 0") << "), not landed (" << landed.text() << " = 0)"
            << (have_thrust ? std::string(", thrusting (") + thrust.text() + (thrust_is_ned ? " < 0)" : " > 0)")
                            : std::string(", thrust not logged (not checked)"))
            << "\n"
            << "rcac-replay: u_prev: " << up_text << "\n"
            << "rcac-replay: " << segments << " segment(s) (armed and flying, split at gaps and landings; the "
            << "augmentation reset at each), " << counts.rows << " of " << grid << " grid points replayed"
            << (stale > 0 ? ", " + std::to_string(stale) + " flying points in gaps" : std::string())
            << (non_finite > 0 ? ", " + std::to_string(non_finite) + " non-finite samples held" : std::string())
            << "; " << counts.text() << "\n"
            << "rcac-replay: final gains (end of the last segment): K_p share theta_0 = " << number_text(double(theta(0)))
            << ", K_i share theta_1 = " << number_text(double(theta(1)));
  if (std::isfinite(f.fixed_kp))
    std::cerr << "; total K_p = fixed " << number_text(f.fixed_kp) << " + theta_0 = "
              << number_text(f.fixed_kp + double(theta(0)));
  else
    std::cerr << "; total K_p = the loop's fixed K_p + theta_0 (--fixed-kp K prints it)";
  if (!f.margin_preset.empty()) {
    // quadcopter margin's model of the axis on PX4's rate controller, at the loop's rate, with
    // the replay's theta_1 on top of the fixed K_i: the limit the total K_p is to be read against.
    using namespace rcac::vehicle;
    PlantParams plant;
    plant_preset(f.margin_preset, plant);  // the flag's values are the preset names
    AttitudeControlParams<double> rate;
    follow_px4_rate_control(rate);
    rate.gyro_cutoff_hz = f.margin_cutoff_hz;
    const int ax = axis;
    const double ti = double(theta(1));
    if (!(f.margin_cutoff_hz < rate_hz / 2))
      fail("--gyro-cutoff: must be below half the rate loop's rate (" + number_text(rate_hz / 2) + " Hz)");
    const RateKpLimit limit =
        settled_rate_kp_limit(plant, rate, ax, rate_hz, f.margin_latency, 1.0, ti, rate.rate_p[ax]);
    const double kp = (std::isfinite(f.fixed_kp) ? f.fixed_kp : rate.rate_p[ax]) + double(theta(0));
    std::cerr << "\nrcac-replay: stability limit (quadcopter margin --preset " << f.margin_preset << " --axis "
              << kAxes[ax] << " --rate " << number_text(rate_hz) << " --gyro-cutoff "
              << number_text(f.margin_cutoff_hz) << " --latency " << f.margin_latency << " --theta-i "
              << number_text(ti) << "): ";
    if (limit.found)
      std::cerr << "total K_p " << number_text(limit.kp) << " at " << number_text(limit.frequency_hz)
                << " Hz; the replay's total K_p " << number_text(kp) << " is " << number_text(100.0 * kp / limit.kp)
                << " % of it" << (std::isfinite(f.fixed_kp) ? "" : " (fixed K_p: PX4's default; --fixed-kp K)");
    else
      std::cerr << "not found in the model's search range";
  }
  std::cerr << "\nrcac-replay: open loop: the replay adapts on the signals the flown controller produced; "
               "it does not show how a flight with these gains would respond\n";
  return 0;
}

}  // namespace

int replay_flown(const Options& o, const FlownOptions& f) {
  const auto dot = f.target.find('.');
  const std::string loop = f.target.substr(0, dot);
  const std::string axis_name = dot == std::string::npos ? "" : f.target.substr(dot + 1);
  int axis = -1;
  for (int i = 0; i < 3; ++i)
    if (axis_name == kAxes[i]) axis = i;
  if (loop != "rate" || axis < 0) {
    const bool known_loop = loop == "position" || loop == "velocity" || loop == "attitude";
    fail("--rcac-config: '" + f.target + "': " +
         (known_loop ? std::string("only the rate loop is replayed from a flight log") : std::string("unknown LOOP.AXIS")) +
         "; one of rate.roll, rate.pitch, rate.yaw");
  }
  if (!rcac_examples::is_directory(o.input))
    fail(o.input + ": with --rcac-config the input is a folder of ulog2csv's CSV files (<log>_<topic>_0.csv, "
                   "e.g. written by quadcopter fly --px4-log DIR)");
  std::shared_ptr<const quadcopter::RcacHyperparameters> h;
  try {
    h = quadcopter::read_rcac_config(f.config_file);
  } catch (const std::exception& e) {
    fail("--rcac-config: " + f.config_file + ": " + e.what());
  }
  return o.single ? run<float>(o, f, axis, *h) : run<double>(o, f, axis, *h);
}

}  // namespace rcac_replay
