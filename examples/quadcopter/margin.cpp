// `quadcopter margin`: the stability margins of the linearised body-rate loop
// (include/rcac/vehicle/rate_margin.hpp, docs/signal_path.md §3) for a set of total proportional
// gains K_p = alpha K_p,fixed + theta_p, and the K_p at which the loop loses stability.
//
// Errors: one line `quadcopter margin: --flag: what is wrong` on stderr, exit status 2.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "flight_impl.hpp"
#include "rcac/vehicle/rate_margin.hpp"

namespace quadcopter {

namespace {

[[noreturn]] void margin_fail(const std::string& msg) {
  std::fprintf(stderr, "quadcopter margin: %s\n", msg.c_str());
  std::exit(2);
}

}  // namespace

int margin_main(int argc, char** argv) {
  using namespace rcac::vehicle;
  std::string preset = "x500", axis = "pitch", json_path;
  double rate_hz = 400.0, cutoff = 30.0, alpha = 1.0, theta_i = 0.0;
  int latency = 2;
  std::vector<double> notch, kps;
  CLI::App app{
      "Stability margins of the linearised body-rate loop (inertia, rotor lag, gyro low-pass and "
      "notch, command latency, the discrete PID at its rate) against the total proportional gain "
      "K_p = alpha K_p,fixed + theta_p, and the K_p where the loop starts to oscillate."};
  app.name("quadcopter margin");
  app.add_option("--preset", preset, "plant: x500, sih, jmavsim")
      ->check(CLI::IsMember({"x500", "sih", "jmavsim"}))
      ->capture_default_str();
  app.add_option("--axis", axis, "roll, pitch or yaw")
      ->check(CLI::IsMember({"roll", "pitch", "yaw"}))
      ->capture_default_str();
  app.add_option("--rate", rate_hz, "rate-loop rate, Hz")->capture_default_str();
  app.add_option("--gyro-cutoff", cutoff, "gyro low-pass cutoff (IMU_GYRO_CUTOFF), Hz; 0: off")
      ->capture_default_str();
  app.add_option("--gyro-notch", notch, "gyro notch HZ,BW (IMU_GYRO_NF0_FRQ, _BW), Hz; 0: off")
      ->delimiter(',')
      ->type_name("HZ,BW");
  app.add_option("--latency", latency, "command latency, periods")->capture_default_str();
  app.add_option("--alpha", alpha, "scale of the fixed gains (K_i, K_d; K_p is swept)")
      ->capture_default_str();
  app.add_option("--theta-i", theta_i, "adaptive integral gain theta_i added to alpha K_i")
      ->capture_default_str();
  app.add_option("--kp", kps, "total K_p values to report (default: a sweep up to 1.5x the limit)")
      ->delimiter(',')
      ->type_name("K,...");
  app.add_option("--json", json_path, "write the model, the limit and the table to FILE")
      ->type_name("FILE");
  std::string along_path, along_out;
  double along_every = 1.0;
  app.add_option("--along", along_path,
                 "a run's CSV log (columns t, th_rate_<axis>_p, th_rate_<axis>_i, as the experiment "
                 "writes): the limit along the flight, as theta_i moves it")
      ->type_name("RUN.csv");
  app.add_option("--along-out", along_out,
                 "with --along: write t, K_p total, K_i total, K_p limit, its frequency to FILE")
      ->type_name("FILE");
  app.add_option("--every", along_every, "with --along: one row every S seconds of the log")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    margin_fail(e.what());
  }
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
  ap.gyro_cutoff_hz = cutoff;
  ap.gyro_notch_hz = notch_hz;
  ap.gyro_notch_bandwidth_hz = notch_bw;
  const int ax = axis == "roll" ? 0 : axis == "pitch" ? 1 : 2;
  // The rotor lag's describing function at the frequency the loop would oscillate at: found by
  // iterating the limit from a 10 Hz first guess (two rounds settle it to < 0.1 %).
  RateLoopModel m = rate_loop_model(plant, ap, ax, rate_hz, latency, alpha, theta_i, 10.0);
  // Searched from the fixed gain (PX4's default 0.15, or alpha of it), a stable point.
  const double kp_start = alpha * ap.rate_p[ax] > 0.0 ? alpha * ap.rate_p[ax] : ap.rate_p[ax];
  RateKpLimit limit = rate_kp_limit(m, kp_start);
  for (int round = 0; round < 2 && limit.found && limit.frequency_hz > 0.5; ++round) {
    m = rate_loop_model(plant, ap, ax, rate_hz, latency, alpha, theta_i, limit.frequency_hz);
    limit = rate_kp_limit(m, kp_start);
  }

  if (kps.empty()) {
    const double top = limit.found ? 1.5 * limit.kp : 2.0;
    for (int i = 1; i <= 15; ++i) kps.push_back(top * double(i) / 15.0);
  }
  std::printf("rate loop (%s, %s): J %.5g kg m^2, M_max %.4g N m, rotor lag %.4g s (equivalent), "
              "K_i %.4g, K_d %.4g\n",
              preset.c_str(), axis.c_str(), m.inertia, m.max_moment, m.motor_time_constant, m.ki,
              m.kd);
  std::printf("gyro low-pass %g Hz, notch %g Hz (bw %g), latency %d periods at %g Hz\n", cutoff,
              notch_hz, notch_bw, latency, rate_hz);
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
    std::ofstream out(along_out);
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
    out.close();
    if (!out) margin_fail("--along-out: cannot write " + along_out);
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
                  {"alpha", alpha},
                  {"theta_i", theta_i},
                  {"kp_fixed", ap.rate_p[ax]}};
    j["limit"] = {{"found", limit.found},
                  {"kp", limit.kp},
                  {"frequency_hz", limit.frequency_hz},
                  {"kp_min", limit.kp_min},
                  {"frequency_min_hz", limit.frequency_min_hz}};
    j["table"] = rows;
    std::ofstream f(json_path);
    f << j.dump(2) << "\n";
    f.close();
    if (!f) margin_fail("--json: cannot write " + json_path);
  }
  return 0;
}

}  // namespace quadcopter
