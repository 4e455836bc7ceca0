// `quadcopter margin`: the stability margins of the linearised body-rate loop
// (include/rcac/analysis/rate_margin.hpp, docs/signal_path.md §3) for a set of total proportional
// gains K_p = alpha K_p,fixed + theta_p, and the K_p at which the loop loses stability.
//
// Errors: one line `quadcopter margin: --flag: what is wrong` on stderr, exit status 2.
#include "margin.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../common/output_file.hpp"
#include "flight_impl.hpp"
#include "rcac/analysis/rate_margin.hpp"

namespace quadcopter {

namespace {

[[noreturn]] void margin_fail(const std::string& msg) {
  std::fprintf(stderr, "quadcopter margin: %s\n", msg.c_str());
  std::exit(2);
}

}  // namespace

void add_margin_options(CLI::App& app, MarginArgs& a) {
  a.flags["--loop"] = add_loop_option(app, a.loop);
  a.flags["--preset"] = add_preset_option(app, a.preset);
  app.add_option("--axis", a.axis, "roll, pitch or yaw")
      ->check(CLI::IsMember({"roll", "pitch", "yaw"}))
      ->capture_default_str();
  a.flags["--rate"] = add_rate_option(app, a.rate_hz, "rate-loop rate, Hz (default: --loop's)");
  add_signal_path_options(app, a.cutoff, a.notch, a.latency, &a.flags);
  a.flags["--rate-control"] =
      add_rate_control_option(app, a.rate_control,
                              "the rate loop's D path, as fly --rate-control: px4 (from the filtered gyro, "
                              "PX4's AlphaFilter; --gyro-cutoff default 40 Hz) or paper (D from the notched "
                              "gyro; 30 Hz); default: --loop's");
  app.add_option("--alpha", a.alpha, "scale of the fixed gains (K_i, K_d; K_p is swept), >= 0")
      ->check(check::non_negative())
      ->capture_default_str();
  app.add_option("--theta-i", a.theta_i, "adaptive integral gain theta_i added to alpha K_i")
      ->check(check::number(-1e308, false))
      ->capture_default_str();
  app.add_option("--kp", a.kps,
                 "total K_p values to report, each > 0 (default: a sweep up to 1.5x the limit)")
      ->delimiter(',')
      ->check(check::positive())
      ->type_name("K,...");
  app.add_option("--json", a.json_path, "write the model, the limit and the table to FILE")
      ->type_name("FILE");
  app.add_option("--along", a.along_path,
                 "a flight's CSV log (columns t, th_rate_<axis>_p, th_rate_<axis>_i, as `fly --log` "
                 "and the experiment write): the limit along the flight, as theta_i moves it")
      ->check(check::existing_file())
      ->type_name("RUN.csv");
  app.add_option("--along-out", a.along_out,
                 "with --along: write t, K_p total, K_i total, K_p limit, its frequency to FILE")
      ->type_name("FILE");
  app.add_option("--every", a.along_every, "with --along: one row every S seconds of the log, > 0")
      ->check(check::positive())
      ->capture_default_str();
}

int run_margin(const MarginArgs& args) {
  using namespace rcac::vehicle;
  std::string preset = args.preset, rate_control = args.rate_control;
  double rate_hz = args.rate_hz, cutoff = args.cutoff;
  apply_loop(
      args.loop,
      [&args](const char* flag) {
        const auto it = args.flags.find(flag);
        return it != args.flags.end() && it->second->count() > 0;
      },
      preset, rate_hz, rate_control, cutoff);
  const std::string &axis = args.axis, &json_path = args.json_path;
  const std::string &along_path = args.along_path, &along_out = args.along_out;
  const bool px4 = rate_control == "px4";
  const double alpha = args.alpha, theta_i = args.theta_i, along_every = args.along_every;
  const int latency = args.latency;
  const std::vector<double>& notch = args.notch;
  std::vector<double> kps = args.kps;
  if (!(std::isfinite(rate_hz) && rate_hz > 0.0)) margin_fail("--rate: must be finite and > 0");
  if (!(std::isfinite(cutoff) && cutoff >= 0.0 && cutoff < rate_hz / 2))
    margin_fail("--gyro-cutoff: must be >= 0 and below half the rate");
  double notch_hz = 0.0, notch_bw = 20.0;
  if (!notch.empty()) {
    if (notch.size() != 2) margin_fail("--gyro-notch: expected HZ,BW");
    notch_hz = notch[0];
    notch_bw = notch[1];
    if (!(std::isfinite(notch_hz) && notch_hz >= 0.0 && notch_hz < rate_hz / 2))
      margin_fail("--gyro-notch: HZ must be >= 0 and below half the rate");
    if (notch_hz > 0.0 && !(std::isfinite(notch_bw) && notch_bw > 0.0 && notch_bw < rate_hz / 2))
      margin_fail("--gyro-notch: BW must be > 0 and below half the rate");
  }
  if (latency < 0 || latency > kMaxCommandLatency) margin_fail("--latency: must be in 0..16");
  if (!(std::isfinite(alpha) && alpha >= 0.0)) margin_fail("--alpha: must be finite and >= 0");
  if (!std::isfinite(theta_i)) margin_fail("--theta-i: must be finite");
  for (double k : kps)
    if (!(std::isfinite(k) && k > 0.0)) margin_fail("--kp: every value must be finite and > 0");

  const PlantParams plant = detail::preset(preset);
  AttitudeControlParams<double> ap;
  if (px4) follow_px4_rate_control(ap);
  ap.gyro_cutoff_hz = cutoff;
  ap.gyro_notch_hz = notch_hz;
  ap.gyro_notch_bandwidth_hz = notch_bw;
  const int ax = axis == "roll" ? 0 : axis == "pitch" ? 1 : 2;
  // Searched from the fixed gain (PX4's default 0.15, or alpha of it), a stable point.
  const double kp_start = alpha * ap.rate_p[ax] > 0.0 ? alpha * ap.rate_p[ax] : ap.rate_p[ax];
  RateLoopModel m;
  const RateKpLimit limit =
      settled_rate_kp_limit(plant, ap, ax, rate_hz, latency, alpha, theta_i, kp_start, &m);

  if (kps.empty()) {
    const double top = limit.found ? 1.5 * limit.kp : 2.0;
    for (int i = 1; i <= 15; ++i) kps.push_back(top * double(i) / 15.0);
  }
  std::printf("rate loop (%s, %s): J %.5g kg m^2, M_max %.4g N m, rotor lag %.4g s (equivalent), "
              "K_i %.4g, K_d %.4g\n",
              preset.c_str(), axis.c_str(), m.inertia, m.max_moment, m.motor_time_constant, m.ki,
              m.kd);
  std::printf("gyro low-pass %g Hz, notch %g Hz (bw %g), latency %d periods at %g Hz, %s D path\n",
              cutoff, notch_hz, notch_bw, latency, rate_hz, px4 ? "PX4's" : "the paper-era");
  if (limit.found)
    std::printf("stable for K_p from %.4f up to %.4f; at the upper limit the loop oscillates at "
                "%.2f Hz\n",
                limit.kp_min, limit.kp, limit.frequency_hz);
  else
    std::printf("no stability limit found for K_p up to 20\n");
  std::printf("\n| K_p | gain margin [dB] | phase crossover [Hz] | phase margin [deg] | gain "
              "crossover [Hz] | pole modulus | stable |\n|---|---|---|---|---|---|---|\n");
  nlohmann::json rows = nlohmann::json::array();
  for (double k : kps) {
    const RateMargins r = rate_margins(m, k);
    const DominantPole p = dominant_pole(m, k);
    const double gm_db = std::isfinite(r.gain_margin) ? 20.0 * std::log10(r.gain_margin) : std::numeric_limits<double>::infinity();
    std::printf("| %.4f | %.2f | %.2f | %.1f | %.2f | %.4f | %s |\n", k, gm_db,
                r.phase_crossover_hz, r.phase_margin_deg, r.gain_crossover_hz, p.modulus,
                p.modulus < 1.0 ? "yes" : "no");
    nlohmann::json row = {{"kp", k},
                          {"phase_crossover_hz", r.phase_crossover_hz},
                          {"gain_crossover_hz", r.gain_crossover_hz},
                          {"pole_modulus", p.modulus},
                          {"pole_frequency_hz", p.frequency_hz},
                          {"stable", p.modulus < 1.0}};
    row["gain_margin_db"] = std::isfinite(gm_db) ? nlohmann::json(gm_db) : nlohmann::json(nullptr);
    row["phase_margin_deg"] = std::isfinite(r.phase_margin_deg)
                                  ? nlohmann::json(r.phase_margin_deg)
                                  : nlohmann::json(nullptr);
    rows.push_back(row);
  }
  if (!along_path.empty()) {
    if (along_out.empty()) margin_fail("--along: needs --along-out FILE");
    std::ostringstream out;
    if (!(std::isfinite(along_every) && along_every > 0.0)) margin_fail("--every: must be > 0");
    std::ifstream in(along_path);
    if (!in) margin_fail("--along: cannot read " + along_path);
    std::string line;
    if (!std::getline(in, line)) margin_fail("--along: " + along_path + " is empty");
    std::vector<std::string> names;
    {
      std::stringstream h(line);
      std::string name;
      while (std::getline(h, name, ',')) names.push_back(name);
    }
    const auto column = [&](const std::string& name) {
      for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return i;
      margin_fail("--along: " + along_path + " has no column " + name);
    };
    const std::size_t ct = column("t"), cp = column("th_rate_" + axis + "_p"),
                      ci = column("th_rate_" + axis + "_i");
    out << "t,kp_total,ki_total,kp_limit,frequency_hz\n";
    double next = 0.0;
    long row = 1;
    while (std::getline(in, line)) {
      ++row;
      std::vector<double> v;
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, ',')) {
        char* end = nullptr;
        v.push_back(std::strtod(cell.c_str(), &end));
        if (end == cell.c_str()) margin_fail("--along: row " + std::to_string(row) + ": not a number");
      }
      if (v.size() != names.size())
        margin_fail("--along: row " + std::to_string(row) + " has " + std::to_string(v.size()) +
                    " values, the header " + std::to_string(names.size()));
      if (v[ct] < next) continue;
      next = v[ct] + along_every;
      const RateLoopModel mk = rate_loop_model(plant, ap, ax, rate_hz, latency, alpha, v[ci],
                                               limit.found ? limit.frequency_hz : 10.0);
      const RateKpLimit lk = rate_kp_limit(mk, kp_start);
      out << v[ct] << ',' << alpha * ap.rate_p[ax] + v[cp] << ',' << mk.ki << ','
          << (lk.found ? lk.kp : std::numeric_limits<double>::quiet_NaN()) << ','
          << lk.frequency_hz << '\n';
    }
    try {
      rcac_examples::write_file(along_out, out.str());
    } catch (const std::exception& e) {
      margin_fail(std::string("--along-out: ") + e.what());
    }
  }
  if (!json_path.empty()) {
    nlohmann::json j;
    j["model"] = {{"preset", preset},
                  {"axis", axis},
                  {"rate_hz", rate_hz},
                  {"inertia", m.inertia},
                  {"max_moment", m.max_moment},
                  {"motor_time_constant", m.motor_time_constant},
                  {"ki", m.ki},
                  {"kd", m.kd},
                  {"derivative_cutoff_hz", m.derivative_cutoff_hz},
                  {"gyro_cutoff_hz", cutoff},
                  {"gyro_notch_hz", notch_hz},
                  {"gyro_notch_bw_hz", notch_bw},
                  {"latency", latency},
                  {"rate_control", rate_control},
                  {"loop", args.loop},
                  {"alpha", alpha},
                  {"theta_i", theta_i},
                  {"kp_fixed", ap.rate_p[ax]}};
    j["limit"] = {{"found", limit.found},
                  {"kp", limit.kp},
                  {"frequency_hz", limit.frequency_hz},
                  {"kp_min", limit.kp_min},
                  {"frequency_min_hz", limit.frequency_min_hz}};
    j["table"] = rows;
    try {
      rcac_examples::write_file(json_path, j.dump(2) + "\n");
    } catch (const std::exception& e) {
      margin_fail(std::string("--json: ") + e.what());
    }
  }
  return 0;
}

}  // namespace quadcopter
