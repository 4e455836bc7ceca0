// rcac-replay --rcac-config on flight logs in ulog2csv's layout: the quadcopter program's flight
// (quadcopter fly --px4-log) replayed with the file it flew gives the flown gains bit for bit, with
// either rate controller; a replay that feeds back another u_prev does not; the folder reader
// resamples by zero-order hold, splits at gaps and refuses a log without flight.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <vector>

#include "replay/run_replay.hpp"

namespace {

using rcac_test::run;
using rcac_test::temp_path;

/// A CSV file as a header and rows of numbers (the last column of the replay's output, the status
/// word, is read as NaN).
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::size_t col(const std::string& n) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return i;
    FAIL("no column " << n);
    return 0;
  }
};

Table read_table(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  Table t;
  std::string line, f;
  std::getline(in, line);
  std::istringstream h(line);
  while (std::getline(h, f, ',')) t.names.push_back(f);
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<double> row;
    while (std::getline(ls, f, ',')) {
      char* end = nullptr;
      const double v = std::strtod(f.c_str(), &end);
      row.push_back(end != f.c_str() && *end == '\0' ? v : std::nan(""));
    }
    t.rows.push_back(row);
  }
  return t;
}

/// a == b without -Wfloat-equal's complaint: the tests compare exact values on purpose.
bool same(double a, double b) { return !(a < b) && !(a > b); }

int shell(const std::string& cmd) {
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

/// Flies the adaptive autopilot for 3 s of the mission (take-off included) with the rate
/// controller `rc`, the hyperparameter file `cfg`, and writes the PX4-style log into `dir`.
void fly(const std::string& cfg, const std::string& rc, const std::string& dir, const std::string& extra = "") {
  const std::string cmd = std::string(QUADCOPTER_PROGRAM) + " fly --rcac-config " + cfg + " --rate-control " + rc +
                          " --duration 3 --allow-incomplete -q --px4-log " + dir + " " + extra + " >/dev/null";
  REQUIRE(shell(cmd) == 0);
}

std::string write_default_config() {
  const std::string cfg = temp_path("rcac.json");
  REQUIRE(shell(std::string(QUADCOPTER_PROGRAM) + " fly --write-rcac-config " + cfg) == 0);
  return cfg;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

/// The state topics of a ulog2csv folder: vehicle_status (one sample at 1 s, `arming_state`) and
/// vehicle_land_detected (`land_rows`: "timestamp,landed,maybe_landed" rows).
void write_state(const std::string& dir, int arming_state, const std::string& land_rows) {
  write_file(dir + "/log_vehicle_status_0.csv",
             "timestamp,arming_state,nav_state\n1000000," + std::to_string(arming_state) + ",0\n");
  write_file(dir + "/log_vehicle_land_detected_0.csv", "timestamp,landed,maybe_landed\n" + land_rows);
}

}  // namespace

TEST_CASE("rcac-replay --rcac-config gives the flown rate gains bit for bit", "[replay][flight]") {
  const std::string cfg = write_default_config();
  for (const std::string rc : {"paper", "px4"}) {
    for (const bool single : {false, true}) {
      INFO("--rate-control " << rc << (single ? " --float" : ""));
      const std::string dir = temp_path("flight_" + rc + (single ? "_float" : ""));
      fly(cfg, rc, dir, single ? "--float" : "");
      const Table flown = read_table(dir + "/quadcopter_rcac_rate_adaptive_0.csv");
      const Table land = read_table(dir + "/quadcopter_vehicle_land_detected_0.csv");
      // The flying ticks, from the land detector's changes (held between them).
      std::map<long long, bool> flying;
      {
        std::size_t j = 0;
        bool landed = true;
        for (const auto& r : flown.rows) {
          while (j < land.rows.size() && land.rows[j][0] <= r[0]) landed = land.rows[j++][1] > 0.5;
          flying[static_cast<long long>(r[0])] = !landed;
        }
      }
      long n_flying = 0;
      for (const auto& kv : flying) n_flying += kv.second ? 1 : 0;
      REQUIRE(n_flying > 400);           // it took off and flew for more than a second
      REQUIRE(n_flying < long(flown.rows.size()));  // and started on the ground
      for (int axis = 0; axis < 3; ++axis) {
        const char* names[3] = {"rate.roll", "rate.pitch", "rate.yaw"};
        INFO(names[axis]);
        const std::string out = temp_path("replayed.csv");
        const auto r = run(std::string("--rcac-config ") + cfg + " " + names[axis] + " " + dir + " -o " + out +
                           (single ? " --float" : ""));
        INFO(r.err);
        REQUIRE(r.status == 0);
        CHECK(r.err.find("u_prev: adaptive") != std::string::npos);
        CHECK(r.err.find("open loop") != std::string::npos);
        const Table rep = read_table(out);
        REQUIRE(long(rep.rows.size()) == n_flying);
        std::map<long long, std::size_t> at;
        for (std::size_t i = 0; i < flown.rows.size(); ++i) at[static_cast<long long>(flown.rows[i][0])] = i;
        const std::size_t th0 = rep.col("theta_0"), th1 = rep.col("theta_1");
        const std::size_t f0 = flown.col("theta[" + std::to_string(2 * axis) + "]");
        long mismatches = 0;
        double largest = 0.0;
        for (const auto& row : rep.rows) {
          const auto ts = static_cast<long long>(row[0]);
          REQUIRE(flying.at(ts));
          const auto& fr = flown.rows[at.at(ts)];
          // With --float the replay prints the shortest text of each float and the flight's log the
          // float's exact double: both read back to the same float.
          const auto bits = [&](double v) { return single ? double(float(v)) : v; };
          if (!(same(bits(row[th0]), bits(fr[f0])) && same(bits(row[th1]), bits(fr[f0 + 1])))) ++mismatches;
          if (single) CHECK(same(double(float(fr[f0])), fr[f0]));  // the flown gains are floats
          largest = std::max(largest, std::abs(fr[f0]) + std::abs(fr[f0 + 1]));
        }
        CHECK(mismatches == 0);
        CHECK(largest > 1e-6);  // the gains moved: the comparison is not of zeros
        // Feeding back nothing instead of the adaptive share gives other gains.
        const auto z = run(std::string("--rcac-config ") + cfg + " " + names[axis] + " " + dir + " -o " + out +
                           " --u-prev zero" + (single ? " --float" : ""));
        REQUIRE(z.status == 0);
        const Table zero = read_table(out);
        REQUIRE(zero.rows.size() == rep.rows.size());
        long differ = 0;
        for (std::size_t i = 0; i < zero.rows.size(); ++i) differ += same(zero.rows[i][th0], rep.rows[i][th0]) ? 0 : 1;
        CHECK(differ > 0);
        std::remove(out.c_str());
      }
      shell("rm -rf " + dir);
    }
  }
  std::remove(cfg.c_str());
}

TEST_CASE("rcac-replay reads a ulog2csv folder: hold, gaps, armed-and-flying segments", "[replay][flight]") {
  const std::string cfg = write_default_config();
  const std::string dir = temp_path("ulog");
  mkdir(dir.c_str(), 0777);
  // Gyro at 250 Hz with a gap of 60 ms from 1.0 s, set-point at 50 Hz, torque at 100 Hz.
  const long long t0 = 1000000;  // µs since boot
  const auto gyro = [](long long t) { return 0.3 * std::sin(1e-6 * double(t) * 7.0); };
  const auto setp = [](long long t) { return 0.2 * std::cos(1e-6 * double(t) * 3.0); };
  std::vector<long long> gyro_t, sp_t;
  {
    std::ostringstream g, s, q;
    g << "timestamp,timestamp_sample,xyz[0],xyz[1],xyz[2]\n";
    for (long long t = t0; t <= t0 + 2000000; t += 4000) {
      if (t > t0 + 1000000 && t < t0 + 1060000) continue;
      gyro_t.push_back(t);
      char b[160];
      std::snprintf(b, sizeof b, "%lld,%lld,0,%.17g,0\n", t, t, gyro(t));
      g << b;
    }
    s << "timestamp,roll,pitch,yaw,thrust_body[0],thrust_body[1],thrust_body[2]\n";
    for (long long t = t0 + 1500; t <= t0 + 2000000; t += 20000) {
      sp_t.push_back(t);
      char b[160];
      std::snprintf(b, sizeof b, "%lld,0,%.17g,0,0,0,-0.5\n", t, setp(t));
      s << b;
    }
    q << "timestamp,timestamp_sample,xyz[0],xyz[1],xyz[2]\n";
    for (long long t = t0; t <= t0 + 2000000; t += 10000) q << t << "," << t << ",0,0.01,0\n";
    write_file(dir + "/log_vehicle_angular_velocity_0.csv", g.str());
    write_file(dir + "/log_vehicle_rates_setpoint_0.csv", s.str());
    write_file(dir + "/log_vehicle_torque_setpoint_0.csv", q.str());
  }
  SECTION("a bench log (disarmed or landed throughout) is refused") {
    write_state(dir, 1, "1000000,0,0\n");  // disarmed
    auto r = run("--rcac-config " + cfg + " rate.pitch " + dir + " --u-prev total");
    CHECK(r.status == 2);
    CHECK(r.err.find("no armed-and-flying samples") != std::string::npos);
    CHECK(r.out.empty());
    write_state(dir, 2, "1000000,1,0\n");  // armed, landed throughout
    r = run("--rcac-config " + cfg + " rate.pitch " + dir + " --u-prev total");
    CHECK(r.status == 2);
    CHECK(r.err.find("no armed-and-flying samples") != std::string::npos);
    // A PX4 log has no adaptive share: the default --u-prev says what to do instead.
    r = run("--rcac-config " + cfg + " rate.pitch " + dir);
    CHECK(r.status == 2);
    CHECK(r.err.find("--u-prev total") != std::string::npos);
  }
  SECTION("zero-order hold onto the rate loop's grid, a new segment after the gap") {
    // Armed throughout, landed until 0.1 s after the start.
    write_state(dir, 2, "1000000,1,0\n1100000,0,0\n");
    const std::string out = temp_path("grid.csv");
    const auto r = run("--rcac-config " + cfg + " rate.pitch " + dir + " --u-prev total --rate-hz 400 -o " + out);
    INFO(r.err);
    REQUIRE(r.status == 0);
    CHECK(r.err.find("2 segment(s)") != std::string::npos);
    const Table tab = read_table(out);
    // The expected grid: every 2500 µs from the first time all topics have a sample, flying
    // (from 1.1 s), and the gyro's last sample no older than 3 x 4 ms.
    const long long start = t0 + 1500;
    std::size_t row = 0, g = 0, s = 0;
    int segment = 0;
    bool in = false;
    long checked = 0;
    const long long end = std::min(gyro_t.back(), std::min(sp_t.back(), t0 + 2000000));
    for (long long t = start; t <= end; t += 2500) {
      while (g + 1 < gyro_t.size() && gyro_t[g + 1] <= t) ++g;
      while (s + 1 < sp_t.size() && sp_t[s + 1] <= t) ++s;
      const bool ok = t >= t0 + 100000 && t - gyro_t[g] <= 12000 && t - sp_t[s] <= 60000;
      if (!ok) {
        in = false;
        continue;
      }
      const bool first = !in;
      if (!in) ++segment;
      in = true;
      REQUIRE(row < tab.rows.size());
      CHECK(static_cast<long long>(tab.rows[row][tab.col("timestamp")]) == t);
      CHECK(same(tab.rows[row][tab.col("segment")], segment));
      CHECK(same(tab.rows[row][tab.col("e")], setp(sp_t[s]) - gyro(gyro_t[g])));
      // u_prev: the torque held at the previous grid point, 0 at a segment's start (a reset).
      CHECK(same(tab.rows[row][tab.col("u_prev")], first ? 0.0 : 0.01));
      ++row;
      ++checked;
    }
    CHECK(row == tab.rows.size());
    CHECK(segment == 2);
    CHECK(checked > 600);
    std::remove(out.c_str());
  }
  SECTION("an older release's topics: vehicle_attitude, actuator_controls_0, actuator_armed") {
    for (const char* t : {"vehicle_angular_velocity", "vehicle_torque_setpoint"})
      std::remove((dir + "/log_" + t + "_0.csv").c_str());
    std::ostringstream att, act;
    att << "timestamp,rollspeed,pitchspeed,yawspeed\n";
    for (std::size_t i = 0; i < gyro_t.size(); ++i) att << gyro_t[i] << ",0," << gyro(gyro_t[i]) << ",0\n";
    // No thrust for the first 0.5 s: armed and not landed, but not flying.
    act << "timestamp,control[0],control[1],control[2],control[3]\n";
    for (long long t = t0; t <= t0 + 2000000; t += 10000) act << t << ",0,0.02,0," << (t < t0 + 500000 ? 0 : 0.6) << "\n";
    write_file(dir + "/log_vehicle_attitude_0.csv", att.str());
    write_file(dir + "/log_actuator_controls_0_0.csv", act.str());
    write_file(dir + "/log_actuator_armed_0.csv", "timestamp,armed\n1000000,1\n");
    write_file(dir + "/log_vehicle_land_detected_0.csv", "timestamp,landed\n1000000,0\n");
    const std::string out = temp_path("old.csv");
    const auto r = run("--rcac-config " + cfg + " rate.pitch " + dir + " --u-prev total --rate-hz 400 -o " + out);
    INFO(r.err);
    REQUIRE(r.status == 0);
    CHECK(r.err.find("vehicle_attitude pitchspeed") != std::string::npos);
    CHECK(r.err.find("actuator_controls_0 control[1]") != std::string::npos);
    CHECK(r.err.find("actuator_armed armed") != std::string::npos);
    CHECK(r.err.find("actuator_controls_0 control[3] > 0") != std::string::npos);
    const Table tab = read_table(out);
    REQUIRE(!tab.rows.empty());
    CHECK(static_cast<long long>(tab.rows.front()[0]) >= t0 + 500000);
    CHECK(same(tab.rows[1][tab.col("u_prev")], 0.02));
    // --u-prev column names the same field: the same replay.
    const std::string out2 = temp_path("old_column.csv");
    const auto c = run("--rcac-config " + cfg + " rate.pitch " + dir +
                       " --u-prev column --u-prev-column actuator_controls_0:control[1] --rate-hz 400 -o " + out2);
    REQUIRE(c.status == 0);
    CHECK(c.err.find("u_prev: column actuator_controls_0 control[1]") != std::string::npos);
    std::ifstream a1(out), a2(out2);
    std::stringstream s1, s2;
    s1 << a1.rdbuf();
    s2 << a2.rdbuf();
    CHECK(s1.str() == s2.str());
    std::remove(out.c_str());
    std::remove(out2.c_str());
  }
  SECTION("conflicting and misplaced flags are refused") {
    write_state(dir, 2, "1000000,0,0\n");
    auto r = run("--rcac-config " + cfg + " rate.pitch " + dir + " --p0 1");
    CHECK(r.status == 2);
    CHECK(r.err.find("--p0: not with --rcac-config") != std::string::npos);
    r = run("--rcac-config " + cfg + " attitude.pitch " + dir + " --u-prev total");
    CHECK(r.status == 2);
    CHECK(r.err.find("only the rate loop") != std::string::npos);
    r = run("--rcac-config " + cfg + " rate.pitch " + dir + "/log_vehicle_status_0.csv");
    CHECK(r.status == 2);
    CHECK(r.err.find("folder") != std::string::npos);
    r = run("--u-prev total --filter 0,-10 " + dir + "/log_vehicle_status_0.csv");
    CHECK(r.status == 2);
    CHECK(r.err.find("--u-prev: only with --rcac-config") != std::string::npos);
  }
  shell("rm -rf " + dir);
  std::remove(cfg.c_str());
}

TEST_CASE("rcac-replay --margin reads the total K_p against quadcopter margin's limit", "[replay][flight]") {
  const std::string cfg = write_default_config();
  const std::string dir = temp_path("flight_margin");
  fly(cfg, "px4", dir);
  const auto r = run("--rcac-config " + cfg + " rate.pitch " + dir + " -o " + temp_path("m.csv") +
                     " --fixed-kp 0.15 --margin x500-gz --gyro-cutoff 40");
  INFO(r.err);
  REQUIRE(r.status == 0);
  // The command the summary names, run by the quadcopter program, prints the same limit.
  const auto at = r.err.find("(quadcopter margin ");
  REQUIRE(at != std::string::npos);
  const auto close = r.err.find("):", at);
  REQUIRE(close != std::string::npos);
  const std::string args = r.err.substr(at + 19, close - at - 19);
  const std::string out = temp_path("margin.txt");
  REQUIRE(shell(std::string(QUADCOPTER_PROGRAM) + " margin " + args + " --json " + out + " >/dev/null") == 0);
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string json = ss.str();
  const auto k = json.find("\"kp\": ", json.find("\"limit\""));
  REQUIRE(k != std::string::npos);
  const double program_limit = std::strtod(json.c_str() + k + 6, nullptr);
  const auto t = r.err.find("): total K_p ");
  REQUIRE(t != std::string::npos);
  const double replay_limit = std::strtod(r.err.c_str() + t + 13, nullptr);
  CHECK(replay_limit == Approx(program_limit).epsilon(1e-8));
  CHECK(replay_limit > 0.5);
  // Another cut-off, another limit; the margin flags need --margin, and a cut-off at Nyquist is refused.
  const auto r30 = run("--rcac-config " + cfg + " rate.pitch " + dir + " -o " + temp_path("m.csv") +
                       " --margin x500-gz --gyro-cutoff 30");
  REQUIRE(r30.status == 0);
  const auto t30 = r30.err.find("): total K_p ");
  REQUIRE(t30 != std::string::npos);
  CHECK(std::abs(std::strtod(r30.err.c_str() + t30 + 13, nullptr) - replay_limit) > 0.01);
  CHECK(run("--rcac-config " + cfg + " rate.pitch " + dir + " --latency 3").status == 2);
  const auto nyq = run("--rcac-config " + cfg + " rate.pitch " + dir + " --margin x500 --gyro-cutoff 400");
  CHECK(nyq.status == 2);
  CHECK(nyq.err.find("--gyro-cutoff") != std::string::npos);
  shell("rm -rf " + dir);
  std::remove(cfg.c_str());
}
