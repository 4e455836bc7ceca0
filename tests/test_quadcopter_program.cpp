// The quadcopter program (examples/quadcopter), run as a separate process: determinism of its
// log, its answers to bad input, its summary against its own log, and short flights it must fly.
// Wiring (program path, build order, JSON): tests/quadcopter.cmake.
#include <catch2/catch.hpp>

#ifdef QUADCOPTER_PROGRAM

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "oscillation.hpp"
#include <sstream>
#include <string>
#include <vector>

#include "program_scratch.hpp"

namespace fs = std::filesystem;

namespace {

/// The default loop's step rate (flight.hpp kPx4Loop: PX4's 800 Hz multicopter gyro rate): one
/// log row per step.
constexpr int kStepRate = 800;

const fs::path& scratch() { return rcac_test::scratch_dir("rcac_qc_test_"); }

std::string path(const std::string& name) { return (scratch() / name).string(); }

std::string slurp(const std::string& file) { return rcac_test::slurp(file); }

struct Result {
  int status = -1;
  std::string out, err;
};

// Runs the program with `args` (shell words), capturing stdout and stderr.
Result run(const std::string& args, const std::string& tag) {
  const std::string out = path(tag + ".stdout"), err = path(tag + ".stderr");
  const std::string cmd =
      std::string("'") + QUADCOPTER_PROGRAM + "' " + args + " >'" + out + "' 2>'" + err + "'";
  const int raw = std::system(cmd.c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

struct Csv {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<double>> rows;
  double at(std::size_t row, const std::string& name) const {
    const auto it = column.find(name);
    if (it == column.end()) throw std::runtime_error("no column " + name);
    return rows[row][it->second];
  }
};

Csv read_csv(const std::string& file) {
  std::ifstream in(file);
  Csv csv;
  std::string line;
  REQUIRE(std::getline(in, line));
  std::stringstream header(line);
  std::string name;
  for (std::size_t i = 0; std::getline(header, name, ','); ++i) csv.column[name] = i;
  while (std::getline(in, line)) {
    std::vector<double> row;
    const char* p = line.c_str();
    while (*p != '\0') {
      char* end = nullptr;
      row.push_back(std::strtod(p, &end));
      REQUIRE(end != p);
      p = *end == ',' ? end + 1 : end;
    }
    REQUIRE(row.size() == csv.column.size());
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

nlohmann::json read_json(const std::string& file) { return nlohmann::json::parse(slurp(file)); }

// Each (arguments, flag) case exits 2 with one line `quadcopter: ...` naming the flag.
template <std::size_t N>
void check_bad_flags(const std::pair<const char*, const char*> (&cases)[N]) {
  for (const auto& c : cases) {
    INFO("arguments: " << c.first);
    const Result r = run(std::string(c.first) + " --duration 1", "bad");
    CHECK(r.status == 2);
    CHECK(r.out.empty());
    CHECK(r.err.rfind("quadcopter: ", 0) == 0);
    CHECK(r.err.find(c.second) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}

}  // namespace

TEST_CASE("quadcopter program: the same seed gives the same log bit for bit, another seed differs",
          "[quadcopter_program]") {
  for (const std::string precision : {"", "--float"}) {
    INFO("precision flag '" << precision << "'");
    // 4 s of the take-off, with noise on every sensor and a gust, so every random stream is used.
    const std::string common = precision + " --duration 4 --gust 0.5 -q";
    REQUIRE(run(common + " --seed 7 --log '" + path("a.csv") + "'", "a").status == 0);
    REQUIRE(run(common + " --seed 7 --log '" + path("b.csv") + "'", "b").status == 0);
    REQUIRE(run(common + " --seed 8 --log '" + path("c.csv") + "'", "c").status == 0);
    const std::string a = slurp(path("a.csv")), b = slurp(path("b.csv")), c = slurp(path("c.csv"));
    REQUIRE(a.size() > 100000);
    CHECK(a == b);
    CHECK(a != c);
    // The seeds differ in the flight itself, not only in some noise column: the true position.
    const Csv ca = read_csv(path("a.csv")), cc = read_csv(path("c.csv"));
    REQUIRE(ca.rows.size() == 4 * kStepRate);  // 4 s, one row per controller step
    REQUIRE(cc.rows.size() == ca.rows.size());
    CHECK(ca.at(4 * kStepRate - 1, "x") != Approx(cc.at(4 * kStepRate - 1, "x")).epsilon(1e-9).margin(0));
  }
}

TEST_CASE("quadcopter program: bad flags and values exit 2 with a one-line error naming the flag",
          "[quadcopter_program]") {
  const std::pair<const char*, const char*> cases[] = {
      {"--bogus", "--bogus"},                      // unknown flag (CLI11)
      {"--seed abc", "--seed"},                    // not a number (CLI11)
      {"--preset foo", "--preset"},                // not a preset (CLI11 check)
      {"--preset x500_gz", "--preset"},            // the program's name is x500-gz
      {"--duration -1", "--duration"},             // program check
      {"--gyro-noise -1", "--gyro-noise"},         // SensorParams validation
      {"--position-noise=-0.1", "--position-noise"},
      {"--order 7", "--order"},                    // hilbert_waypoints validation
      {"--speed 0", "--speed"},                    // Mission validation
      {"--alpha -1", "--alpha"},                   // PositionControl validation
      {"--alpha-w -0.5", "--alpha-w"},             // AttitudeControl validation
      {"--rotor-fault 1,2,3", "--rotor-fault"},    // FaultParams validation (beta)
      {"--rotor-fault 4,0.5,3", "--rotor-fault"},  // program check (rotor index)
      {"--dropout 5,1", "--dropout"},
      {"--wind 1,2", "--wind"},
      {"--gust-tau 0", "--gust-tau"},              // WindParams validation
      {"--rate 333", "--rate"},                    // Autopilot validation
      {"--step roll", "--step"},
      {"--step pitch:2", "--step"},
      {"--hf-cutoff -1", "--hf-cutoff"},           // program check
  };
  check_bad_flags(cases);
}

TEST_CASE("quadcopter program: --help lists every option", "[quadcopter_program]") {
  const Result r = run("--help", "help");
  CHECK(r.status == 0);
  for (const char* flag :
       {"--preset", "--duration", "--seed", "--float", "--gyro-noise", "--gyro-bias",
        "--attitude-noise", "--position-noise", "--velocity-noise", "--accel-noise", "--no-noise",
        "--alpha", "--alpha-r", "--alpha-v", "--alpha-q", "--alpha-w", "--wind", "--gust",
        "--gust-tau", "--rotor-fault", "--dropout", "--order", "--spacing", "--altitude",
        "--speed", "--step", "--step-time", "--rate", "--hf-cutoff", "--log", "--summary",
        "fly"}) {
    INFO(flag);
    CHECK(r.out.find(flag) != std::string::npos);
  }
}

TEST_CASE("quadcopter program: J_r and J_omega of the summary agree with the CSV log",
          "[quadcopter_program]") {
  for (const std::string precision : {"", "--float"}) {
    INFO("precision flag '" << precision << "'");
    const Result r = run(precision + " --duration 12 --seed 3 --wind 1,0.5,0 --log '" +
                             path("j.csv") + "' --summary '" + path("j.json") + "' -q",
                         "j");
    REQUIRE(r.status == 0);
    const Csv csv = read_csv(path("j.csv"));
    const nlohmann::json s = read_json(path("j.json"));
    REQUIRE(csv.rows.size() == 12 * kStepRate);
    CHECK(s.at("steps").get<long>() == 12 * kStepRate);
    CHECK(s.at("duration_s").get<double>() == Approx(12.0).epsilon(1e-12));
    CHECK(csv.at(12 * kStepRate - 1, "t") == Approx(12.0 - 1.0 / kStepRate).epsilon(1e-12));
    // docs/algorithm.md §10: J_r = sqrt(mean |r_sp - r|^2), J_omega = sqrt(mean (w_sp - w)^2)
    // for pitch, over every controller step.
    double sr = 0.0, sw = 0.0;
    for (std::size_t k = 0; k < csv.rows.size(); ++k) {
      const double dx = csv.at(k, "x_sp") - csv.at(k, "x"), dy = csv.at(k, "y_sp") - csv.at(k, "y"),
                   dz = csv.at(k, "z_sp") - csv.at(k, "z"), dw = csv.at(k, "wy_sp") - csv.at(k, "wy");
      sr += dx * dx + dy * dy + dz * dz;
      sw += dw * dw;
    }
    const double n = double(csv.rows.size());
    CHECK(s.at("J_r").get<double>() == Approx(std::sqrt(sr / n)).epsilon(1e-12));
    CHECK(s.at("J_omega").get<double>() == Approx(std::sqrt(sw / n)).epsilon(1e-12));
    CHECK(s.at("J_r").get<double>() > 0.0);
    CHECK(s.at("seed").get<int>() == 3);
    CHECK(s.at("preset").get<std::string>() == "x500-gz");  // the default loop's plant
    CHECK(s.at("precision").get<std::string>() == (precision.empty() ? "double" : "float"));
    // Not an adaptive autopilot: the adaptive and theta columns are there and zero, the drift
    // figures are zero, the HF ratio is computed.
    for (std::size_t k = 0; k < csv.rows.size(); k += 97)
      for (const char* c : {"adapt_r_x", "adapt_v_z", "adapt_q_pitch", "adapt_w_pitch", "th_pos_x",
                            "th_vel_z_i", "th_att_pitch", "th_rate_pitch_p", "th_rate_pitch_i"})
        REQUIRE(!(std::abs(csv.at(k, c)) > 0.0));
    CHECK(!(std::abs(s.at("pitch_gain_drift").get<double>()) > 0.0));
    CHECK(!(std::abs(s.at("pitch_gain_growth").get<double>()) > 0.0));
    CHECK(s.at("hf_moment_ratio").get<double>() > 0.0);
    CHECK(s.at("hf_moment_ratio").get<double>() < 1.0);
  }
}

namespace {

// hf_moment_ratio recomputed from a logged signal, independently of the program's FFT: the mean
// removed and zero-padded to N = 2^m >= n samples as the program does, the total energy from
// Parseval (sum over all N bins of |X_k|^2 = N sum x^2) and the energy at or below the cutoff
// from a direct DFT of those few bins (one-sided: bins 1 .. N/2 - 1 count twice).
double hf_ratio_by_parseval(const std::vector<double>& x, double fs, double cutoff) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= double(x.size());
  std::size_t n = 1;
  while (n < x.size()) n *= 2;
  double total = 0.0;
  for (double v : x) total += (v - mean) * (v - mean);
  total *= double(n);
  double low = 0.0;
  for (std::size_t k = 0; k <= n / 2 && !(double(k) * fs / double(n) > cutoff); ++k) {
    double re = 0.0, im = 0.0;
    for (std::size_t j = 0; j < x.size(); ++j) {
      const double a = -2.0 * M_PI * double((k * j) % n) / double(n);
      re += (x[j] - mean) * std::cos(a);
      im += (x[j] - mean) * std::sin(a);
    }
    low += (re * re + im * im) * (k == 0 || k == n / 2 ? 1.0 : 2.0);
  }
  return (total - low) / total;
}

}  // namespace

TEST_CASE("quadcopter program: the adaptive run logs theta, and its HF ratio and pitch-gain drift "
          "agree with the log",
          "[quadcopter_program]") {
  for (const std::string precision : {"", "--float"}) {
    INFO("precision flag '" << precision << "'");
    // --dz-att 0: without the G_q deadzone, so that G_q's roll and yaw axes (errors below
    // its 0.02 rad in a vertical take-off) adapt too.
    const Result r = run(precision + " --controller adaptive --dz-att 0 --duration 10 "
                                     "--gyro-noise 0.05 --seed 4 --log '" + path("ad.csv") + "' --summary '" +
                             path("ad.json") + "' -q",
                         "ad");
    REQUIRE(r.status == 0);
    const Csv csv = read_csv(path("ad.csv"));
    const nlohmann::json s = read_json(path("ad.json"));
    REQUIRE(csv.rows.size() == 10 * kStepRate);
    const std::size_t last = csv.rows.size() - 1;
    // Every axis's theta adapts over the flight (theta0 = 0); y and yaw are barely excited by a
    // vertical take-off, so the bar for "changes" is low, and higher for the pitch-rate gains.
    for (const char* c :
         {"th_pos_x", "th_pos_y", "th_pos_z", "th_vel_x_p", "th_vel_x_i", "th_vel_y_p",
          "th_vel_y_i", "th_vel_z_p", "th_vel_z_i", "th_att_roll", "th_att_pitch", "th_att_yaw",
          "th_rate_roll_p", "th_rate_roll_i", "th_rate_pitch_p", "th_rate_pitch_i",
          "th_rate_yaw_p", "th_rate_yaw_i"}) {
      INFO(c);
      double lo = csv.at(0, c), hi = lo;
      for (std::size_t k = 0; k < csv.rows.size(); ++k) {
        lo = std::min(lo, csv.at(k, c));
        hi = std::max(hi, csv.at(k, c));
      }
      CHECK(hi - lo > 1e-6);
    }
    CHECK(std::abs(csv.at(last, "th_rate_pitch_p") - csv.at(0, "th_rate_pitch_p")) > 1e-2);
    // And the adaptive outputs are not zero.
    double adapt = 0.0;
    for (std::size_t k = 0; k < csv.rows.size(); ++k) adapt += std::abs(csv.at(k, "adapt_w_pitch"));
    CHECK(adapt > 0.0);

    // hf_moment_ratio: share of the applied pitching moment's (tau_y) energy above the cutoff.
    CHECK(s.at("hf_cutoff_hz").get<double>() == Approx(10.0).epsilon(1e-15));
    std::vector<double> tau;
    for (std::size_t k = 0; k < csv.rows.size(); ++k) tau.push_back(csv.at(k, "tau_y"));
    const double hf = s.at("hf_moment_ratio").get<double>();
    CHECK(hf > 0.0);
    CHECK(hf < 1.0);
    CHECK(hf == Approx(hf_ratio_by_parseval(tau, double(kStepRate), 10.0)).epsilon(1e-9));

    // pitch_gain_drift = largest max(|theta_p|, |theta_i|) of G_omega pitch after any step;
    // pitch_gain_growth = that max after the last step minus after step steps/2.
    const auto m = [&](std::size_t k) {
      return std::max(std::abs(csv.at(k, "th_rate_pitch_p")), std::abs(csv.at(k, "th_rate_pitch_i")));
    };
    double drift = 0.0;
    for (std::size_t k = 0; k < csv.rows.size(); ++k) drift = std::max(drift, m(k));
    CHECK(drift > 0.0);
    CHECK(s.at("pitch_gain_drift").get<double>() == Approx(drift).epsilon(1e-15).margin(0));
    CHECK(s.at("pitch_gain_growth").get<double>() ==
          Approx(m(last) - m(csv.rows.size() / 2)).epsilon(1e-15).margin(1e-15));
  }
}

TEST_CASE("quadcopter program: a short Hilbert mission is flown with J_r below its bound",
          "[quadcopter_program]") {
  // Order 1: 4 waypoints on a 5 m grid, default sensor noise: take-off 8.17 s, three 5 m legs of
  // 4.5 s, landing 11 s: 32.67 s. Bound as in tests/test_closed_loop.cpp: at 2 m/s cruise the rotor
  // drag (0.24 m/s^2) is held by G_v's and G_r's P gains as a lag of 0.24 / (1.8 * 0.95) = 0.14 m,
  // which caps each leg's error; take-off and landing are vertical and nearly drag-free, and the
  // sensor noise adds ~0.01 m, so the RMS over the mission must be below 0.15 m (measured 0.08).
  const Result r =
      run("--order 1 --summary '" + path("h.json") + "' -q", "h");
  REQUIRE(r.status == 0);
  const nlohmann::json s = read_json(path("h.json"));
  INFO(s.dump());
  CHECK(s.at("mission_duration_s").get<double>() == Approx(98.0 / 3.0).epsilon(1e-9));
  CHECK(s.at("completed").get<bool>());
  CHECK(s.at("J_r").get<double>() < 0.15);
  CHECK(s.at("max_position_error_m").get<double>() < 0.3);
  CHECK(s.at("final_position_error_m").get<double>() < 0.05);
  CHECK(s.at("non_finite_commands").get<long>() == 0);
  // alpha reaches the loops: halving every fixed gain tracks worse.
  const Result d = run("--order 1 --alpha 0.5 --summary '" + path("h2.json") + "' -q", "h2");
  REQUIRE(d.status == 0);
  CHECK(read_json(path("h2.json")).at("J_r").get<double>() > 1.5 * s.at("J_r").get<double>());
}

TEST_CASE("quadcopter program: --preset x500-gz (PX4 Gazebo's X500, linear speed map) flies",
          "[quadcopter_program]") {
  // 20 s of the order-2 mission: the take-off to 10 m and the start of the first leg. The
  // autopilot gets the preset's hover command, the inverse of omega = 150 + 850 u rad/s for
  // 2.0643 kg (0.7287, against x500's 0.5736), so it climbs and cruises in trim; measured
  // J_r 0.096 m, max error 0.18 m (the x500 preset: 0.099 m, 0.19 m over the same 20 s).
  REQUIRE(run("--preset x500-gz --duration 20 --summary '" + path("gz.json") + "' --log '" +
                  path("gz.csv") + "' --log-every 40 -q",
              "gz")
              .status == 0);
  const nlohmann::json s = read_json(path("gz.json"));
  INFO(s.dump());
  CHECK(s.at("preset").get<std::string>() == "x500-gz");
  CHECK(s.at("touchdowns").get<long>() == 0);
  CHECK(s.at("non_finite_commands").get<long>() == 0);
  CHECK(s.at("J_r").get<double>() < 0.15);
  CHECK(s.at("max_position_error_m").get<double>() < 0.3);
  const Csv csv = read_csv(path("gz.csv"));
  REQUIRE(csv.rows.size() == 20 * kStepRate / 40);  // every 40th step of 20 s
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    if (csv.at(k, "t") <= 10.0) continue;
    REQUIRE(csv.at(k, "z") < -9.9);  // holds 10 m
    sum += csv.at(k, "u0") + csv.at(k, "u1") + csv.at(k, "u2") + csv.at(k, "u3");
    n += 4;
  }
  CHECK(sum / n == Approx(0.7287).margin(0.01));  // the rotors fly at the hover command
}

TEST_CASE("quadcopter program: --loop px4 is the default loop, --loop paper the paper era's, a flag given "
          "overrides it",
          "[quadcopter_program]") {
  // Each loop is its four settings (flight.hpp LoopDefaults): the same flight flown through --loop
  // and through the four flags writes the same log bit for bit, and the summary names them.
  const auto fly = [](const std::string& flags, const std::string& tag) {
    REQUIRE(run(flags + " --controller adaptive --duration 3 --log-every 5 --log '" + path(tag + ".csv") +
                    "' --summary '" + path(tag + ".json") + "' -q",
                tag)
                .status == 0);
    return read_json(path(tag + ".json"));
  };
  const nlohmann::json d = fly("", "lp_default");
  fly("--loop px4", "lp_px4");
  fly("--preset x500-gz --rate 800 --gyro-cutoff 40 --rate-control px4", "lp_px4_flags");
  const nlohmann::json p = fly("--loop paper", "lp_paper");
  fly("--preset x500 --rate 400 --gyro-cutoff 30 --rate-control paper", "lp_paper_flags");
  CHECK(d.at("preset") == "x500-gz");
  CHECK(d.at("rate_hz").get<double>() == Approx(800.0).margin(0));
  CHECK(d.at("signal_path").at("gyro_cutoff_hz").get<double>() == Approx(40.0).margin(0));
  CHECK(d.at("signal_path").at("rate_control") == "px4");
  CHECK(p.at("preset") == "x500");
  CHECK(p.at("rate_hz").get<double>() == Approx(400.0).margin(0));
  CHECK(p.at("signal_path").at("gyro_cutoff_hz").get<double>() == Approx(30.0).margin(0));
  CHECK(p.at("signal_path").at("rate_control") == "paper");
  CHECK(slurp(path("lp_default.csv")) == slurp(path("lp_px4.csv")));
  CHECK(slurp(path("lp_px4.csv")) == slurp(path("lp_px4_flags.csv")));
  CHECK(slurp(path("lp_paper.csv")) == slurp(path("lp_paper_flags.csv")));
  CHECK(slurp(path("lp_paper.csv")) != slurp(path("lp_px4.csv")));
  // A flag given wins over the loop's; the cut-off follows a --rate-control given.
  const nlohmann::json o = fly("--loop paper --rate 800 --preset x500-gz", "lp_override");
  CHECK(o.at("rate_hz").get<double>() == Approx(800.0).margin(0));
  CHECK(o.at("preset") == "x500-gz");
  CHECK(o.at("signal_path").at("rate_control") == "paper");
  const nlohmann::json r = fly("--rate-control paper", "lp_rc");
  CHECK(r.at("signal_path").at("gyro_cutoff_hz").get<double>() == Approx(30.0).margin(0));
  CHECK(r.at("rate_hz").get<double>() == Approx(800.0).margin(0));
  const nlohmann::json c = fly("--loop paper --rate-control px4", "lp_rc2");
  CHECK(c.at("signal_path").at("gyro_cutoff_hz").get<double>() == Approx(40.0).margin(0));
  CHECK(c.at("rate_hz").get<double>() == Approx(400.0).margin(0));
  const Result bad = run("--loop px5 --duration 1 -q", "lp_bad");
  CHECK(bad.status == 2);
  CHECK(bad.err.find("--loop") != std::string::npos);
}

TEST_CASE("quadcopter program: step flights settle on the stepped setpoint",
          "[quadcopter_program]") {
  {  // Attitude step, outer loops open: pitch 0.2 rad (see test_closed_loop's 0.3 rad analysis,
     // zeta ~ 0.75: a few % overshoot, settled well within the 4 s after the step).
    REQUIRE(run("--step pitch:0.2 --no-noise -q --log '" + path("sp.csv") + "'", "sp").status == 0);
    const Csv csv = read_csv(path("sp.csv"));
    REQUIRE(csv.rows.size() == 5 * kStepRate);  // default: 1 s before the step, 4 s after
    double peak = 0.0;
    for (std::size_t k = 0; k < csv.rows.size(); ++k) {
      const double t = csv.at(k, "t");
      if (t < 1.0) REQUIRE(std::abs(csv.at(k, "pitch")) < 1e-6);
      peak = std::max(peak, csv.at(k, "pitch"));
    }
    CHECK(csv.at(1999, "pitch_sp") == Approx(0.2).epsilon(1e-9));
    CHECK(csv.at(1999, "pitch") == Approx(0.2).epsilon(0.01));
    CHECK(peak < 0.2 * 1.1);
  }
  {  // Hover step: 1 m up.
    REQUIRE(run("--step z:-1 --duration 8 --no-noise --summary '" + path("sz.json") + "' -q", "sz")
                .status == 0);
    const nlohmann::json s = read_json(path("sz.json"));
    CHECK(s.at("final_position_error_m").get<double>() < 0.02);
    CHECK(s.at("completed").get<bool>());
  }
}

TEST_CASE("quadcopter program: a 60 s flight reports its duration and real-time factor", "[quadcopter_program]") {
  // The speed itself is measured in the benchmarks (docs/benchmarks.md), never asserted here.
  const Result r = run("--duration 60 --summary '" + path("w.json") + "' -q", "w");
  REQUIRE(r.status == 0);
  const nlohmann::json s = read_json(path("w.json"));
  INFO(s.dump());
  CHECK(s.at("duration_s").get<double>() == Approx(60.0));
  CHECK(s.at("wall_time_s").get<double>() > 0.0);
  CHECK(s.at("realtime_factor").get<double>() ==
        Approx(60.0 / s.at("wall_time_s").get<double>()).epsilon(1e-6));
}

TEST_CASE("quadcopter program: a single gyro outlier at 30 s is ridden out by the default adaptive "
          "autopilot (and brings the ungated one down)", "[quadcopter_program][robustness]") {
  // 20 rad/s on the pitch gyro for one 2.5 ms sample, mid-leg of the order-2 mission.
  const std::string common = "--controller adaptive --gyro-spike pitch,20,30 --duration 34";
  REQUIRE(run(common + " -q --summary '" + path("sp.json") + "'", "sp").status == 0);
  const nlohmann::json on = read_json(path("sp.json"));
  INFO(on.dump());
  CHECK(on.at("unplanned_touchdowns").get<long>() == 0);
  CHECK(on.at("max_position_error_m").get<double>() < 0.3);
  // The same flight without the gate on the ideal path (unfiltered gyro, no latency: the sample
  // reaches RCAC whole): the refit of theta to the outlier flips the rate loop's gain and the
  // vehicle hits the ground; the summary must say so. (On the default path the gyro low-pass
  // spreads the sample out and the ungated vehicle survives too; docs/robustness.md.)
  const std::string ideal = " --gyro-cutoff 0 --latency 0";
  REQUIRE(run(common + ideal + " -q --summary '" + path("sj.json") + "'", "sj").status == 0);
  CHECK(read_json(path("sj.json")).at("unplanned_touchdowns").get<long>() == 0);
  // (--rate-box 0 and --gain-compression off as well: the default box on the rate gains alone
  // keeps the refit from flipping the loop's sign, and the gain compression damps what follows,
  // which is not what this checks.)
  const std::string ungated = " --gate off --rate-box 0 --gain-compression off";
  REQUIRE(run(common + ideal + ungated + " -q --summary '" + path("sq.json") + "'", "sq").status == 0);
  const nlohmann::json off = read_json(path("sq.json"));
  INFO(off.dump());
  CHECK(off.at("unplanned_touchdowns").get<long>() >= 1);
  CHECK(off.at("first_unplanned_touchdown_s").get<double>() > 30.0);
  CHECK(off.at("max_impact_speed_mps").get<double>() > 5.0);
  CHECK_FALSE(off.at("completed").get<bool>());
  const Result human = run(common + ideal + ungated, "sh");
  CHECK(human.out.find("HIT THE GROUND") != std::string::npos);
}

TEST_CASE("quadcopter program: a 20 ms gyro lag on every axis is ridden out by the default adaptive "
          "autopilot through its gain compression",
          "[quadcopter_program][robustness]") {
  // The fault table's row (docs/robustness.md): from 30 s to 40 s every gyro axis reads 16
  // periods (20 ms) late, which puts the rate loop's limit (quadcopter margin --latency 16: a
  // total K_p of 0.29) under the adapted gain (the rate box allows 0.35). The fixed gains hold;
  // the default adaptive autopilot holds only because its gain compression shrinks the moment
  // while it oscillates: switched off, the same flight hits the ground.
  const std::string lag = "--gyro-lag all,16,30,40 --seed 1 --allow-incomplete -q";
  REQUIRE(run("--controller adaptive " + lag + " --summary '" + path("lg1.json") + "'", "lg1").status == 0);
  const nlohmann::json on = read_json(path("lg1.json"));
  INFO(on.dump());
  CHECK(on.at("gain_compression").get<bool>());  // the adaptive default has it
  CHECK(on.at("unplanned_touchdowns").get<long>() == 0);
  CHECK(on.at("max_position_error_m").get<double>() < 0.3);
  REQUIRE(run("--controller adaptive --gain-compression off " + lag + " --summary '" + path("lg0.json") + "'",
              "lg0")
              .status == 0);
  const nlohmann::json off = read_json(path("lg0.json"));
  INFO(off.dump());
  CHECK_FALSE(off.at("gain_compression").get<bool>());
  CHECK(off.at("unplanned_touchdowns").get<long>() >= 1);
  REQUIRE(run("--controller fixed " + lag + " --summary '" + path("lgf.json") + "'", "lgf").status == 0);
  const nlohmann::json fixed = read_json(path("lgf.json"));
  CHECK_FALSE(fixed.at("gain_compression").get<bool>());  // not part of the fixed gains
  CHECK(fixed.at("unplanned_touchdowns").get<long>() == 0);
}

TEST_CASE("quadcopter program: a 1 s NaN pitch gyro mid-mission is ridden out by the default "
          "adaptive autopilot", "[quadcopter_program][robustness]") {
  // The rate loop outputs its trim while the gyro is NaN (it used to hold its last output, one
  // noisy instant, which flew the pitch axis open-loop into the ground).
  REQUIRE(run("--controller adaptive --sensor-nan gyro-q,30,31 --duration 40 -q --summary '" +
                  path("nq.json") + "'",
              "nq")
              .status == 0);
  const nlohmann::json s = read_json(path("nq.json"));
  INFO(s.dump());
  CHECK(s.at("unplanned_touchdowns").get<long>() == 0);
  CHECK(s.at("max_position_error_m").get<double>() < 1.0);
}

TEST_CASE("quadcopter program: an hour of hover at gyro sigma 0.05 — the default adaptive "
          "autopilot stays up, the paper's configuration drifts into the ground",
          "[quadcopter_program][robustness]") {
  const std::string hour = "--controller adaptive --step x:0 --duration 3600 --gyro-noise 0.05 "
                           "--float --log-every 4000 -q";
  REQUIRE(run(hour + " --summary '" + path("h1.json") + "' --log '" + path("h1.csv") + "'", "h1")
              .status == 0);
  const nlohmann::json s = read_json(path("h1.json"));
  INFO(s.dump());
  CHECK(s.at("unplanned_touchdowns").get<long>() == 0);
  CHECK_FALSE(s.at("oscillation").at("detected").get<bool>());
  CHECK(s.at("max_position_error_m").get<double>() < 0.1);
  const Csv csv = read_csv(path("h1.csv"));
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {  // the rate box holds theta
    REQUIRE(std::abs(csv.at(k, "th_rate_pitch_p")) <= 0.2 + 1e-6);
    REQUIRE(std::abs(csv.at(k, "th_rate_pitch_i")) <= 0.2 + 1e-6);
  }
  // Without the long-flight protections (the paper's configuration) the pitch-rate gains drift
  // past the rate loop's stability limit and the vehicle falls within the hour.
  REQUIRE(run(hour + " --gate off --dz-att 0 --att-box 0 --rate-box 0 --cascade-hold off "
                     "--gain-compression off --allow-incomplete --summary '" + path("h0.json") + "'",
              "h0")
              .status == 0);
  const nlohmann::json p = read_json(path("h0.json"));
  INFO(p.dump());
  CHECK(p.at("unplanned_touchdowns").get<long>() >= 1);
}

TEST_CASE("quadcopter program: touchdowns are reported, a longer --duration hovers at the end",
          "[quadcopter_program][robustness]") {
  {  // Rotor 0 cut at 20 s (at 10 m): the vehicle falls and the flight is not completed.
    REQUIRE(run("--rotor-fault 0,0,20 --duration 30 --summary '" + path("rf.json") + "' -q", "rf")
                .status == 0);
    const nlohmann::json s = read_json(path("rf.json"));
    INFO(s.dump());
    CHECK(s.at("unplanned_touchdowns").get<long>() >= 1);
    CHECK(s.at("touchdowns").get<long>() >= s.at("unplanned_touchdowns").get<long>());
    CHECK(s.at("first_unplanned_touchdown_s").get<double>() > 20.0);
    CHECK(s.at("max_impact_speed_mps").get<double>() > 5.0);
    CHECK_FALSE(s.at("completed").get<bool>());
  }
  {  // The whole mission (it ends on the landing's last metres): no unplanned touchdown.
    REQUIRE(run("--summary '" + path("ms.json") + "' -q", "ms").status == 0);
    const nlohmann::json s = read_json(path("ms.json"));
    INFO(s.dump());
    CHECK(s.at("unplanned_touchdowns").get<long>() == 0);
    CHECK(s.at("max_impact_speed_mps").get<double>() < 1.5);
    CHECK(s.at("mission").at("lands").get<bool>());
    CHECK(s.at("completed").get<bool>());
  }
  for (const char* controller : {"fixed", "adaptive"}) {
    // 40 s past the mission: the vehicle hovers at the last waypoint (no landing, no re-take-off
    // and so no restart of the adaptation), and the flight is completed there.
    INFO(controller);
    REQUIRE(run(std::string("--controller ") + controller + " --duration 120 --summary '" +
                    path("lg.json") + "' --log '" + path("lg.csv") + "' --log-every 40 -q",
                "lg")
                .status == 0);
    const nlohmann::json s = read_json(path("lg.json"));
    INFO(s.dump());
    CHECK(s.at("touchdowns").get<long>() == 0);
    CHECK_FALSE(s.at("mission").at("lands").get<bool>());
    CHECK(s.at("completed").get<bool>());
    CHECK(s.at("mission_duration_s").get<double>() < 120.0);
    const Csv csv = read_csv(path("lg.csv"));
    REQUIRE(csv.rows.size() == 120 * kStepRate / 40);  // every 40th step of 120 s
    for (std::size_t k = 0; k < csv.rows.size(); ++k)
      if (csv.at(k, "t") > 10.0) REQUIRE(csv.at(k, "z") < -9.0);  // in the air at 10 m
  }
}

TEST_CASE("quadcopter program: fault flags are validated, named, and listed in --help",
          "[quadcopter_program][robustness]") {
  const std::pair<const char*, const char*> cases[] = {
      {"--gyro-burst 1,2", "--gyro-burst"},                  // value count
      {"--gyro-burst -1,1,2", "--gyro-burst"},               // FaultParams: sigma >= 0
      {"--gyro-burst 1,3,2", "--gyro-burst"},                // FaultParams: end >= start
      {"--gyro-spike pitch,20", "--gyro-spike"},             // value count
      {"--gyro-spike up,20,1", "--gyro-spike"},              // axis name
      {"--gyro-spike pitch,x,1", "--gyro-spike"},            // not a number
      {"--gyro-spike pitch,inf,1", "--gyro-spike"},          // not finite
      {"--gyro-spike pitch,20,1,0", "--gyro-spike"},         // N >= 1
      {"--gyro-spike pitch,20,1,1.5", "--gyro-spike"},       // N whole
      {"--sensor-stuck gyro-w,1,2", "--sensor-stuck"},       // channel name
      {"--sensor-stuck gyro-q,2,1", "--sensor-stuck"},       // FaultParams: end >= start
      {"--sensor-nan gyro-q,1", "--sensor-nan"},             // value count
      {"--sensor-nan pos-x,nan,2", "--sensor-nan"},          // not finite
      {"--gyro-bias-step 0,0.1,0", "--gyro-bias-step"},      // value count
      {"--gyro-bias-step 0,1e999,0,1", "--gyro-bias-step"},  // not finite (CLI11 or FaultParams)
      {"--gate maybe", "--gate"},
      {"--dz-att -0.1", "--dz-att"},
      {"--att-box -1", "--att-box"},
      {"--rate-box inf", "--rate-box"},
      {"--cascade-hold maybe", "--cascade-hold"},
      {"--log-every 0", "--log-every"},
  };
  check_bad_flags(cases);
  const Result h = run("--help", "helpf");
  for (const char* flag : {"--gyro-burst", "--gyro-spike", "--sensor-stuck", "--sensor-nan",
                           "--gyro-bias-step", "--gate", "--dz-att", "--att-box", "--rate-box",
                           "--cascade-hold", "--log-every"}) {
    INFO(flag);
    CHECK(h.out.find(flag) != std::string::npos);
  }
  // With a hyperparameter file the file gives every deadzone and protection, and it cannot
  // express the gate: the program-level flags are refused rather than silently ignored.
  REQUIRE(run("--write-rcac-config '" + path("defaults.json") + "'", "wd").status == 0);
  for (const char* flag : {"--dz-att 0.01", "--att-box 2", "--rate-box 0.1", "--gate off"}) {
    INFO(flag);
    const Result r = run("--rcac-config '" + path("defaults.json") + "' " + flag, "rf");
    CHECK(r.status == 2);
    CHECK(r.err.find(std::string(flag).substr(0, std::string(flag).find(' '))) != std::string::npos);
    CHECK(r.err.find("not with --rcac-config") != std::string::npos);
  }
}

TEST_CASE("quadcopter program: the summary's oscillation measure is the one of the log's pitch-rate error",
          "[quadcopter_program]") {
  const Result r = run("--controller adaptive --duration 30 --seed 4 --gyro-noise 0.05 --log '" + path("o.csv") +
                           "' --summary '" + path("o.json") + "' -q",
                       "o");
  REQUIRE(r.status == 0);
  const Csv csv = read_csv(path("o.csv"));
  const nlohmann::json s = read_json(path("o.json"));
  std::vector<double> e;
  for (std::size_t k = 0; k < csv.rows.size(); ++k) e.push_back(csv.at(k, "wy_sp") - csv.at(k, "wy"));
  const quadcopter::Oscillation o = quadcopter::detect_oscillation(e, double(kStepRate));
  const auto& j = s.at("oscillation");
  CHECK(j.at("detected").get<bool>() == o.detected);
  CHECK(j.at("frequency_hz").get<double>() == Approx(o.frequency_hz).margin(1e-12));
  CHECK(j.at("onset_s").get<double>() == Approx(o.onset_s).margin(1e-12));
  CHECK(j.at("peak_to_floor").get<double>() == Approx(o.peak_to_floor).epsilon(1e-12));
  CHECK(j.at("peak_to_floor").get<double>() > 1.0);  // it measured something
  CHECK(j.at("threshold").get<double>() == Approx(quadcopter::OscillationParams{}.threshold));
}

TEST_CASE("quadcopter program: experiment flags, seed lists, named log columns and the oscillation columns",
          "[quadcopter_program]") {
  const std::pair<const char*, const char*> bad[] = {
      {"--seeds 0", "--seeds"},           {"--seeds 3-1", "--seeds"},     {"--seeds 1,1", "--seeds"},
      {"--seeds x", "--seeds"},           {"--gyro-notch 50", "--gyro-notch"},
      {"--gyro-notch 50,0", "--gyro-notch"}, {"--latency 1.5", "--latency"}, {"--latency -1", "--latency"},
      {"--gyro-cutoff -3", "--gyro-cutoff"}, {"--sigma-mod 2", "--sigma-mod"}, {"--e-mod 0", "--e-mod"},
      {"--box 0", "--box"},               {"--cov-max 0", "--cov-max"},     {"--log-seeds 0", "--log-seeds"},
  };
  for (const auto& c : bad) {
    INFO("arguments: " << c.first);
    const Result r = run(std::string("experiment --out '") + path("xbad") + "' " + c.first, "xbad");
    CHECK(r.status == 2);
    CHECK(r.err.find(c.second) != std::string::npos);
    CHECK_FALSE(fs::exists(path("xbad") + "/summary.json"));
  }
  const std::string out = path("x");
  const std::string args = "experiment --out '" + out + "' --seeds 2,5 --log-seeds 5 --alpha 1 --duration 15 --log-every 4";
  const Result r = run(args, "x");
  REQUIRE(r.status == 0);
  const nlohmann::json s = read_json(out + "/summary.json");
  CHECK(s.at("settings").at("seeds") == nlohmann::json::array({2, 5}));
  const auto& runs = s.at("runs");
  REQUIRE(runs.size() == 18);  // 9 configurations x 2 seeds
  std::vector<std::string> configs;
  for (const auto& run_ : runs) {
    configs.push_back(run_.at("config").get<std::string>());
    const auto& o = run_.at("oscillation");
    CHECK(o.contains("detected"));
    CHECK(o.contains("frequency_hz"));
    CHECK(o.contains("onset_s"));
    CHECK(o.at("peak_to_floor").get<double>() > 0.0);
  }
  for (const char* c : {"fixed", "adaptive", "adaptive-n1", "adaptive-n2", "adaptive-n3", "adaptive-sigma",
                        "adaptive-emod", "adaptive-projection", "adaptive-covbound"})
    CHECK(std::count(configs.begin(), configs.end(), c) == 2);
  for (const auto& a : s.at("aggregates")) {
    CHECK(a.contains("oscillating"));
    CHECK(a.contains("oscillation_frequency_hz"));
    CHECK(a.contains("oscillation_onset_s"));
  }
  CHECK(slurp(out + "/summary.md").find("oscillating") != std::string::npos);
  // The per-run log: named columns, and e_w_pitch_true = wy_sp - wy.
  const Csv csv = read_csv(out + "/adaptive_a1.00_s5.csv");
  REQUIRE(csv.rows.size() == 15 * kStepRate / 4);  // 15 s, every 4th period
  for (const char* c : {"t", "wy", "wy_sp", "e_w_pitch_true", "tau_y", "adapt_w_pitch", "th_rate_pitch_p",
                        "th_rate_pitch_i"})
    CHECK(csv.column.count(c) == 1);
  for (std::size_t k = 0; k < csv.rows.size(); k += 97)
    CHECK(csv.at(k, "e_w_pitch_true") == Approx(csv.at(k, "wy_sp") - csv.at(k, "wy")).margin(1e-6));
  CHECK_FALSE(fs::exists(out + "/adaptive_a1.00_s2.csv"));  // --log-seeds 5
  CHECK(fs::exists(out + "/adaptive_a1.00_s5.spectrum.csv"));
  // Determinism: the same command gives the same summary.
  const std::string first = slurp(out + "/summary.json");
  REQUIRE(run(args, "x2").status == 0);
  CHECK(slurp(out + "/summary.json") == first);
}

/// A CSV file as text: its header's names and each row's fields as written.
struct CsvText {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> v;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) v.push_back(f);
  return v;
}

CsvText read_csv_text(const std::string& file) {
  std::ifstream in(file);
  CsvText t;
  std::string line;
  REQUIRE(std::getline(in, line));
  t.names = split_commas(line);
  while (std::getline(in, line)) t.rows.push_back(split_commas(line));
  return t;
}

/// Shell words of `args`, each quoted.
std::string shell_words(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += " '" + a + "'";
  return s;
}

TEST_CASE(
    "quadcopter program: one flight runner: a run flies the same numbers and log through "
    "experiment, fly, tune.py's command line and margin --along",
    "[quadcopter_program]") {
  // The numbers are compared as JSON values: both programs write doubles in their shortest
  // round-trip form, so equal values are equal doubles, bit for bit.
  // Every configuration of a short experiment (with a deadzone width off its default, so that the
  // widths must reach the flight), each run's `fly` arguments from summary.json flown again.
  const std::string out = path("one");
  const Result e = run("experiment --out '" + out +
                           "' --alpha 0.5 --seeds 3 --duration 12 --gyro-noise 0.05 --n1-s 0.15 "
                           "--box 0.05 --log-every 3",
                       "one");
  REQUIRE(e.status == 0);
  const nlohmann::json summary = read_json(out + "/summary.json");
  const auto& runs = summary.at("runs");
  REQUIRE(runs.size() == 9);
  std::vector<std::string> configs;
  for (const auto& r : runs) {
    const std::string name = r.at("run").get<std::string>();
    INFO(name);
    configs.push_back(r.at("config").get<std::string>());
    const std::string log = path("one_" + name + ".csv"), js = path("one_" + name + ".json");
    const Result f = run(shell_words(r.at("fly").get<std::vector<std::string>>()) + " --log '" + log +
                             "' --summary '" + js + "' -q --allow-incomplete",
                         "one_fly");
    REQUIRE(f.status == 0);
    const nlohmann::json s = read_json(js);
    CHECK(s.at("J_r") == r.at("J_r"));
    CHECK(s.at("J_omega") == r.at("J_omega"));
    CHECK(s.at("hf_moment_ratio") == r.at("hf_moment_ratio"));
    CHECK(s.at("pitch_gain_drift") == r.at("pitch_gain_drift"));
    CHECK(s.at("unplanned_touchdowns").get<long>() == r.at("unplanned_touchdowns").get<long>());
    CHECK(s.at("oscillation").at("peak_to_floor") == r.at("oscillation").at("peak_to_floor"));
    // The experiment's log is a selection of the flight's columns, every field the same text.
    const CsvText a = read_csv_text(out + "/" + name + ".csv"), b = read_csv_text(log);
    REQUIRE(a.rows.size() == 12 * kStepRate / 3);  // 12 s, every 3rd step
    REQUIRE(b.rows.size() == a.rows.size());
    std::size_t compared = 0;
    for (std::size_t j = 0; j < a.names.size(); ++j) {
      const auto at = std::find(b.names.begin(), b.names.end(), a.names[j]);
      REQUIRE(at != b.names.end());
      const auto k = std::size_t(at - b.names.begin());
      for (std::size_t row = 0; row < a.rows.size(); ++row, ++compared)
        if (a.rows[row][j] != b.rows[row][k]) {
          FAIL_CHECK(a.names[j] << " row " << row << ": " << a.rows[row][j] << " vs " << b.rows[row][k]);
          break;
        }
    }
    CHECK(compared == a.names.size() * a.rows.size());
    if (name == "adaptive_a0.50_s3") {
      // margin --along reads either log to the same limits.
      const Result ma = run("margin --alpha 0.5 --along '" + out + "/" + name + ".csv' --along-out '" +
                                path("one_ma.csv") + "'",
                            "one_ma");
      const Result mb =
          run("margin --alpha 0.5 --along '" + log + "' --along-out '" + path("one_mb.csv") + "'", "one_mb");
      REQUIRE(ma.status == 0);
      REQUIRE(mb.status == 0);
      CHECK(slurp(path("one_ma.csv")).size() > 100);
      CHECK(slurp(path("one_ma.csv")) == slurp(path("one_mb.csv")));
    }
  }
  for (const char* c : {"fixed", "adaptive", "adaptive-n1", "adaptive-n2", "adaptive-n3", "adaptive-sigma",
                        "adaptive-emod", "adaptive-projection", "adaptive-covbound"})
    CHECK(std::count(configs.begin(), configs.end(), c) == 1);
  // The runs differ (the configurations reach the flights): N1 and the 0.05 box move J_omega.
  CHECK(runs.at(1).at("J_omega") != runs.at(2).at("J_omega"));
  CHECK(runs.at(1).at("J_omega") != runs.at(7).at("J_omega"));

  // scripts/tune.py's command line (flight_command()) on a hyperparameter file: the experiment's
  // adaptive run with that file.
  const std::string h = path("one_h.json");
  REQUIRE(run("--write-rcac-config '" + h + "'", "one_h").status == 0);
  const std::string out2 = path("one2");
  REQUIRE(run("experiment --out '" + out2 + "' --rcac-config '" + h +
                  "' --alpha 0.5 --seeds 3 --duration 12 --gyro-noise 0.05",
              "one2")
              .status == 0);
  const nlohmann::json s2 = read_json(out2 + "/summary.json");
  const auto& adaptive = s2.at("runs").at(1);
  REQUIRE(adaptive.at("config") == "adaptive");
  const Result t = run("--rcac-config '" + h +
                           "' --summary - -q --allow-incomplete --seed 3 --alpha 0.5 "
                           "--gyro-noise 0.05 --duration 12.0 --float",
                       "one_tune");
  REQUIRE(t.status == 0);
  const nlohmann::json ts = nlohmann::json::parse(t.out);
  CHECK(ts.at("J_r") == adaptive.at("J_r"));
  CHECK(ts.at("J_omega") == adaptive.at("J_omega"));
  CHECK(ts.at("unplanned_touchdowns").get<long>() == adaptive.at("unplanned_touchdowns").get<long>());
}

TEST_CASE("quadcopter program: a usage error of every subcommand exits 2 with one line",
          "[quadcopter_program]") {
  const std::string dir = path("usage_dir");
  fs::create_directories(dir);
  const std::pair<std::string, std::string> cases[] = {
      {"--bogus", "quadcopter: "},
      {"fly --seed x", "quadcopter: "},
      {"fly --latency 17", "quadcopter: "},
      {"fly --rate-protection leak", "quadcopter: "},
      {"fly --rcac-config '" + path("no_such.json") + "'", "quadcopter: "},
      {"experiment --alpha 1", "quadcopter experiment: "},  // --out is required
      {"experiment --out '" + dir + "' --threads 0", "quadcopter experiment: "},
      {"experiment --out '" + dir + "' --shard 3/2", "quadcopter experiment: "},
      {"experiment --out '" + dir + "' --controller adaptive", "quadcopter experiment: "},
      {"experiment-merge", "quadcopter experiment-merge: "},
      {"experiment-merge '" + dir + "'", "quadcopter experiment-merge: "},  // --out is required
      {"experiment-merge '" + path("no_such_dir") + "' --out '" + dir + "'", "quadcopter experiment-merge: "},
      {"margin --axis up", "quadcopter margin: "},
      {"margin --kp 0", "quadcopter margin: "},
      {"margin --along '" + path("no_such.csv") + "'", "quadcopter margin: "},
  };
  for (const auto& c : cases) {
    INFO("arguments: " << c.first);
    const Result r = run(c.first, "usage");
    CHECK(r.status == 2);
    CHECK(r.out.empty());
    CHECK(r.err.rfind(c.second, 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  // Every subcommand's --help is help (exit 0 on stdout).
  for (const char* sub : {"", "fly", "experiment", "experiment-merge", "margin"}) {
    INFO("subcommand '" << sub << "'");
    const Result r = run(std::string(sub) + " --help", "usage_help");
    CHECK(r.status == 0);
    CHECK(r.out.find("--help") != std::string::npos);
  }
}

TEST_CASE("quadcopter program: the pitch-rate deadzone's width is set on line by default, the "
          "width rule's or the paper's one flag away",
          "[quadcopter_program][deadzone_width]") {
  const auto summary = [](const std::string& args, const std::string& tag) {
    const std::string file = path(tag + ".json");
    const Result r = run("--controller adaptive --duration 20 -q " + args + " --summary '" + file + "'", tag);
    INFO(args << ": " << r.err);
    REQUIRE(r.status == 0);
    return read_json(file);
  };
  // --dz-width paper flies the paper's widths: the flight of those widths given as fixed ones.
  const auto paper = summary("--deadzone n3 --dz-width paper", "dzp");
  const auto fixed = summary("--deadzone n3 --dz-width fixed --dz-s1 0.02 --dz-a 1000 --dz-s2 0.05", "dzf");
  // (Compared as their shortest round-trip texts: equal texts, equal doubles.)
  CHECK(paper.at("J_r").dump() == fixed.at("J_r").dump());
  CHECK(paper.at("J_omega").dump() == fixed.at("J_omega").dump());
  CHECK_FALSE(paper.contains("pitch_deadzone_width"));  // fixed: no on-line width
  // The default with a deadzone: the width set on line, starting from the rule's.
  const auto dflt = summary("--deadzone n1", "dza");
  REQUIRE(dflt.contains("pitch_deadzone_width"));
  CHECK(dflt.at("pitch_deadzone_width").get<double>() > 0.0);
  CHECK(dflt.at("J_r").dump() != summary("--deadzone n1 --dz-width fixed", "dzx").at("J_r").dump());
  // Without a deadzone there is nothing to set (and the default does not ask for one).
  CHECK_FALSE(summary("", "dzn").contains("pitch_deadzone_width"));
  // The hyperparameter file: the rule's widths by default, the paper's one flag away.
  const auto widths = [](const std::string& args, const std::string& tag) {
    const std::string file = path(tag + ".json");
    REQUIRE(run("--write-rcac-config '" + file + "' " + args, tag).status == 0);
    const auto dz = read_json(file).at("rate").at("pitch").at("deadzone");
    return std::vector<std::string>{dz.at("n1").at("s").dump(), dz.at("n2").at("s1").dump(),
                                    dz.at("n2").at("a").dump(), dz.at("n3").at("s1").dump(),
                                    dz.at("n3").at("s2").dump()};
  };
  CHECK(widths("", "wfr") == std::vector<std::string>{"0.15", "0.15", "1000.0", "0.15", "0.3"});
  CHECK(widths("--dz-width paper", "wfp") == std::vector<std::string>{"0.02", "0.02", "1000.0", "0.02", "0.05"});
  check_bad_flags({
      {"--controller adaptive --deadzone n1 --dz-width paper --dz-s 0.1", "--dz-s"},
      {"--controller adaptive --dz-width wide", "--dz-width"},
      {"--controller adaptive --dz-width auto", "dz_width"},
  });
}

TEST_CASE("quadcopter program: the summary's pitch_error_sigma is the noise floor of the rate loop's "
          "error in the hover",
          "[quadcopter_program][deadzone_width]") {
  // Against the plain standard deviation of the logged error e_w_pitch (set-point - filtered
  // gyro) over the last 20 s: for an error close to Gaussian the two agree.
  const std::string log = path("ef.csv"), js = path("ef.json");
  REQUIRE(run("--controller fixed --gyro-noise 0.05 --duration 200 --seed 9 -q --log '" + log +
                  "' --summary '" + js + "'",
              "ef")
              .status == 0);
  const double sigma_hat = read_json(js).at("pitch_error_sigma").get<double>();
  const Csv c = read_csv(log);
  double sum = 0.0, sum2 = 0.0;
  long n = 0;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    if (c.at(i, "t") < 180.0) continue;
    const double e = c.at(i, "e_w_pitch");
    sum += e;
    sum2 += e * e;
    ++n;
  }
  REQUIRE(n > 10000);
  const double sd = std::sqrt(sum2 / double(n) - (sum / double(n)) * (sum / double(n)));
  INFO("sigma-hat " << sigma_hat << ", sd " << sd);
  CHECK(sigma_hat > 0.85 * sd);
  CHECK(sigma_hat < 1.15 * sd);
  // A flight that lands at the end of its mission has no hover: no value.
  REQUIRE(run("--controller fixed --order 1 -q --summary '" + js + "'", "ef2").status == 0);
  CHECK_FALSE(read_json(js).contains("pitch_error_sigma"));
}

TEST_CASE("quadcopter program: the width rule in flight: N1 at the paper's width oscillates where "
          "the rule's width and the on-line width do not",
          "[quadcopter_program][deadzone_width]") {
  // The paper's configuration (quadcopter experiment's adaptive-n1 run), gyro sigma 0.01 rad/s,
  // 1.5 m/s gusts, 400 s: a cell of the width map (docs/results.md) where N1 needs the rule's
  // width, on seeds the map does not fly.
  const std::string paper_config =
      "--float --controller adaptive --dz-att 0 --att-box 0 --rate-box 0 --vel-leak 0 --supervisor off "
      "--gain-compression off --gyro-noise 0.01 --gust 1.5 --duration 400 --allow-incomplete -q "
      "--deadzone n1 ";
  for (int seed : {7, 8}) {
    const auto fly = [&](const std::string& width, const std::string& tag) {
      const std::string file = path(tag + ".json");
      REQUIRE(run(paper_config + width + " --seed " + std::to_string(seed) + " --summary '" + file + "'", tag)
                  .status == 0);
      const auto j = read_json(file);
      return j.at("oscillation").at("detected").get<bool>() || j.at("unplanned_touchdowns").get<long>() > 0;
    };
    INFO("seed " << seed);
    CHECK(fly("--dz-width paper", "wr_paper"));
    CHECK_FALSE(fly("--dz-width fixed", "wr_rule"));
    CHECK_FALSE(fly("--dz-width auto --dz-s 0.02", "wr_auto"));
  }
}

#endif
