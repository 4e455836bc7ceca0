// rcac-replay run as a program on logs it has never seen: its θ sequence is the batch minimiser of
// the retrospective cost, and bad input is refused with a one-line error and exit status 2.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "replay/run_replay.hpp"
#include "batch_reference.hpp"

namespace {

using rcac_test::Run;
using rcac_test::run;
using rcac_test::temp_path;

std::vector<std::vector<double>> parse_csv(const std::string& text, std::string& header) {
  std::istringstream in(text);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream ls(line);
    std::string f;
    // Every column but the last, the step's status (a word).
    while (std::getline(ls, f, ',')) row.push_back(ls.eof() ? 0.0 : std::stod(f));
    row.pop_back();
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("rcac-replay reproduces the batch minimiser on an unseen log", "[replay]") {
  using rcac_test::Ld;
  using rcac_test::VecL;
  const int L = 3;
  const int K = 150;
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> n01(0.0, 1.0);
  const std::string path = temp_path("log.csv");
  rcac_test::LoggedSteps log;
  {
    std::ofstream f(path);
    f << "z,phi_0,phi_1,phi_2,u_prev\n";
    char buf[128];
    for (int k = 0; k < K; ++k) {
      // Values printed with 17 digits, so the program reads exactly the numbers used below.
      double v[L + 2];
      for (double& x : v) x = n01(rng);
      std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g\n", v[0], v[1], v[2], v[3], v[4]);
      f << buf;
      log.z.push_back(v[0]);
      VecL phi(L);
      phi << v[1], v[2], v[3];
      log.phi.push_back(phi);
      log.u_prev.push_back(v[4]);
    }
  }
  rcac_test::BatchProblem pb;
  pb.p0 = 0.5L * rcac_test::MatL::Identity(L, L);
  pb.theta0 = VecL::Zero(L);
  pb.theta0 << 0.1L, -0.2L, 0.05L;
  pb.rz = 1;
  pb.ru = 0.2L;
  pb.lambda = 0.99L;
  pb.filter = VecL(2);
  pb.filter << -0.7L, 1.3L;
  pb.warmup = 0;

  const auto r = run("--filter=-0.7,1.3 --ru 0.2 --lambda 0.99 --p0 0.5 --theta0=0.1,-0.2,0.05 --warmup 0 " + path);
  REQUIRE(r.status == 0);
  std::string header;
  const auto rows = parse_csv(r.out, header);
  CHECK(header == "u,theta_0,theta_1,theta_2,status");
  REQUIRE(rows.size() == static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) {
    const auto& row = rows[static_cast<size_t>(k)];
    REQUIRE(row.size() == static_cast<size_t>(L + 1));
    const VecL ref = rcac_test::batch_minimiser(pb, log, k);
    VecL got(L);
    for (int i = 0; i < L; ++i) got(i) = row[static_cast<size_t>(i + 1)];
    INFO("step " << k);
    CHECK(static_cast<double>((got - ref).norm() / std::max<Ld>(1, ref.norm())) < 1e-9);
    CHECK(row[0] == Approx(static_cast<double>(log.phi[static_cast<size_t>(k)].dot(got))).margin(1e-12));
  }

  // Single precision follows the same minimiser to float accuracy.
  const auto rf = run("--float --filter=-0.7,1.3 --ru 0.2 --lambda 0.99 --p0 0.5 --theta0=0.1,-0.2,0.05 --warmup 0 " + path);
  REQUIRE(rf.status == 0);
  const auto rows_f = parse_csv(rf.out, header);
  REQUIRE(rows_f.size() == static_cast<size_t>(K));
  const VecL ref = rcac_test::batch_minimiser(pb, log, K - 1);
  for (int i = 0; i < L; ++i)
    CHECK(rows_f.back()[static_cast<size_t>(i + 1)] == Approx(static_cast<double>(ref(i))).margin(1e-4));
  std::remove(path.c_str());
}

TEST_CASE("rcac-replay refuses bad input with one line naming the problem, exit 2", "[replay]") {
  const std::string path = temp_path("bad.csv");
  const auto write = [&](const std::string& text) { std::ofstream(path) << text; };
  struct Case {
    const char* what;
    std::string content;
    std::string args;
    std::string expect;
  };
  const Case cases[] = {
      {"ragged row", "z,phi_0,u_prev\n1,2,3\n1,2\n", "--filter=-1", ":3: 2 fields, expected 3"},
      {"non-numeric", "z,phi_0,u_prev\n1,abc,3\n", "--filter=-1", ":2: column 2 (phi_0) is not a number: 'abc'"},
      {"empty field", "z,phi_0,u_prev\n1,2,3\n1,,3\n", "--filter=-1", ":3: column 2 (phi_0) is empty"},
      {"cut last line", "z,phi_0,u_prev\n1,2,3\n1,2,3.1", "--filter=-1", ":3: the file ends inside this line"},
      {"no data", "z,phi_0,u_prev\n", "--filter=-1", "no data rows"},
      {"too many columns",
       "z,phi_0,phi_1,phi_2,phi_3,phi_4,phi_5,phi_6,phi_7,phi_8,phi_9,phi_10,phi_11,phi_12,u_prev\n", "--filter=-1",
       ":1: header has 13 phi_<i> columns"},
      {"no phi column", "z,u_prev\n1,2\n", "--filter=-1", ":1: header has 0 phi_<i> columns"},
      {"unknown column", "timestamp,z,phi_0,u_prev\n0,1,2,3\n", "--filter=-1",
       ":1: unknown column 'timestamp'; the columns are z, phi_0, u_prev"},
      {"old unnamed header", "z,p,u\n1,2,3\n", "--filter=-1", ":1: header has 0 phi_<i> columns"},
      {"missing column", "z,phi_0,phi_2,u_prev\n1,2,3,4\n", "--filter=-1",
       ":1: unknown column 'phi_2'; the columns are z, phi_0, phi_1, u_prev"},
      {"repeated column", "z,phi_0,z,u_prev\n1,2,3,4\n", "--filter=-1", ":1: column 'z' appears twice"},
      {"pass of an input column", "z,phi_0,u_prev\n1,2,3\n", "--filter=-1 --pass z", "--pass: 'z' is an input column"},
      {"pass of an absent column", "z,phi_0,u_prev\n1,2,3\n", "--filter=-1 --pass t", "--pass: no column 't'"},
      {"bad --bad-rows", "z,phi_0,u_prev\n1,2,3\n", "--filter=-1 --bad-rows drop", "--bad-rows"},
      {"unknown flag", "z,phi_0,u_prev\n1,2,3\n", "--filter=-1 --bogus", "--bogus"},
      {"bad number", "z,phi_0,u_prev\n1,2,3\n", "--filter=-1 --rz abc", "--rz"},
      {"rejected R_z", "z,phi_0,u_prev\n1,2,3\n", "--filter=-1 --rz 0", "--rz: R_z must be > 0"},
      {"rejected lambda", "z,phi_0,u_prev\n1,2,3\n", "--filter=-1 --lambda 1.5", "--lambda"},
      {"zero filter", "z,phi_0,u_prev\n1,2,3\n", "--filter=0,0", "--filter"},
      {"too many taps", "z,phi_0,u_prev\n1,2,3\n", "--filter=1,1,1,1,1", "--filter"},
      {"bad p0 size", "z,phi_0,phi_1,u_prev\n1,2,3,4\n", "--filter=-1 --p0=1,2,3", "--p0"},
      {"indefinite p0", "z,phi_0,phi_1,u_prev\n1,2,3,4\n", "--filter=-1 --p0=1,2,2,1", "--p0"},
      {"bad deadzone", "z,phi_0,u_prev\n1,2,3\n", "--filter=-1 --deadzone wide", "--deadzone"},
      {"bad deadzone width", "z,phi_0,u_prev\n1,2,3\n", "--filter=-1 --deadzone hard --dz-s=-1", "--dz-s"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    write(c.content);
    const auto r = run(c.args + " " + path);
    CHECK(r.status == 2);
    CHECK(r.out.empty());
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK(r.err.rfind("rcac-replay: ", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  const auto missing = run("--filter=-1 /nonexistent/log.csv");
  CHECK(missing.status == 2);
  CHECK(missing.err.find("cannot open") != std::string::npos);
  std::remove(path.c_str());
}

TEST_CASE("rcac-replay passes a sensor dropout to the updater, which holds the gains", "[replay]") {
  const std::string path = temp_path("nan.csv");
  std::ofstream(path) << "z,phi_0,u_prev\n0.5,1,0\n0.4,1,0.1\n0.3,1,0.2\nnan,1,0.2\n0.2,1,0.1\n0.2,1,0.1\n";
  const auto r = run("--filter=-1 --warmup 0 " + path);
  REQUIRE(r.status == 0);
  std::string header;
  const auto rows = parse_csv(r.out, header);
  REQUIRE(rows.size() == 6);
  CHECK(std::memcmp(&rows[3][1], &rows[2][1], sizeof(double)) == 0);  // θ held across the NaN sample
  // The history restarts after the gap: the first sample after it has no past to pair with, and the
  // next one adapts again.
  CHECK(std::memcmp(&rows[4][1], &rows[3][1], sizeof(double)) == 0);
  CHECK(std::fabs(rows[5][1] - rows[4][1]) > 1e-6);
  std::remove(path.c_str());
}

TEST_CASE("rcac-replay: subnormal data are numbers, configurations that cannot work are refused", "[replay]") {
  const std::string path = temp_path("ranges.csv");
  std::ofstream(path) << "z,phi_0,u_prev\n1e-310,1,0\n0.4,4.9e-324,0.1\n0.3,1,0.2\n";
  CHECK(run("--filter=-1 " + path).status == 0);  // was "is not a number"
  struct Bad {
    const char* args;
    const char* flag;
  };
  for (const Bad& b : {Bad{"--ru 1e-46 --float", "--ru"},   // rounded to 0: silently the one-row form
                       Bad{"--ru 1e-45 --float", "--ru"},   // was reported as --rz
                       Bad{"--p0 1e308", "--p0"},           // overflowed on symmetrisation
                       Bad{"--p0 1e30 --float", "--p0"},
                       Bad{"--lambda 4.9e-324", "--lambda"},
                       Bad{"--rz 1e300", "--rz"}}) {
    INFO(b.args);
    const auto r = run(std::string("--filter=-1 ") + b.args + " " + path);
    CHECK(r.status == 2);
    CHECK(r.err.rfind(std::string("rcac-replay: ") + b.flag, 0) == 0);
  }
  std::remove(path.c_str());
}

TEST_CASE("rcac-replay reads columns by name: any order, pass-through columns lead the output", "[replay]") {
  const std::string canon = temp_path("canon.csv"), shuffled = temp_path("shuffled.csv");
  std::ofstream(canon) << "z,phi_0,phi_1,u_prev\n0.5,1,0.2,0\n0.4,1,0.3,0.1\n0.3,0.9,0.35,0.2\n0.1,0.8,0.4,0.1\n";
  // The same log with a time column first, a flight-mode word, and the other columns permuted.
  std::ofstream(shuffled) << "timestamp,u_prev,phi_1,mode,z,phi_0\n"
                             "10.0,0,0.2,manual,0.5,1\n10.5,0.1,0.3,manual,0.4,1\n"
                             "11.0,0.2,0.35,auto,0.3,0.9\n11.5,0.1,0.4,auto,0.1,0.8\n";
  const std::string args = "--filter=-1 --warmup 0 --ru 0.1 ";
  const auto a = run(args + canon);
  REQUIRE(a.status == 0);
  // Without --pass the extra columns are refused, naming the expected ones.
  const auto refused = run(args + shuffled);
  CHECK(refused.status == 2);
  CHECK(refused.out.empty());
  CHECK(refused.err.find("unknown column 'timestamp'; the columns are z, phi_0, phi_1, u_prev") != std::string::npos);
  const auto b = run(args + "--pass timestamp --pass mode " + shuffled);
  REQUIRE(b.status == 0);
  // Each output row is the pass-through fields (file order), then the canonical row.
  std::istringstream ia(a.out), ib(b.out);
  std::string la, lb;
  std::getline(ia, la);
  std::getline(ib, lb);
  CHECK(la == "u,theta_0,theta_1,status");
  CHECK(lb == "timestamp,mode," + la);
  const char* lead[] = {"10.0,manual,", "10.5,manual,", "11.0,auto,", "11.5,auto,"};
  int n = 0;
  while (std::getline(ia, la)) {
    REQUIRE(std::getline(ib, lb));
    CHECK(lb == lead[n] + la);
    ++n;
  }
  CHECK(n == 4);
  CHECK(a.err == b.err);
  std::remove(canon.c_str());
  std::remove(shuffled.c_str());
}

TEST_CASE("rcac-replay: a bad row is refused having written nothing, or skipped and counted", "[replay]") {
  const std::string path = temp_path("rows.csv"), good = temp_path("good.csv"), out = temp_path("kept.csv");
  // Rows 2-3 and 6-7 are good, 4 has an empty field, 5 a word, and the file is cut inside its last line.
  const std::string body = "0.5,1,0\n0.4,1,0.1\n0.3,,0.2\n0.3,x,0.2\n0.2,1,0.1\n0.2,1,0.05\n0.1,1,0.1";
  std::ofstream(path) << "z,phi_0,u_prev\n" << body;
  std::ofstream(out) << "precious\n";
  const auto r = run("--filter=-1 --warmup 0 " + path);
  CHECK(r.status == 2);
  CHECK(r.out.empty());  // the good rows before the bad one are not written either
  CHECK(r.err.find(path + ":4: column 2 (phi_0) is empty") != std::string::npos);
  const auto ro = run("--filter=-1 --warmup 0 -o " + out + " " + path);
  CHECK(ro.status == 2);
  std::ifstream kept(out);
  std::string k;
  std::getline(kept, k);
  CHECK(k == "precious");

  const auto s = run("--filter=-1 --warmup 0 --bad-rows skip " + path);
  REQUIRE(s.status == 0);
  CHECK(s.err.find(path + ":4: column 2 (phi_0) is empty") != std::string::npos);
  CHECK(s.err.find(path + ":5: column 2 (phi_0) is not a number: 'x'") != std::string::npos);
  CHECK(s.err.find(path + ":8: the file ends inside this line") != std::string::npos);
  CHECK(s.err.find("4 rows, 0 rejected (updated 4), 3 bad rows skipped") != std::string::npos);
  std::string header;
  const auto rows = parse_csv(s.out, header);
  REQUIRE(rows.size() == 4);
  // The skipped rows are a gap: the updater restarts its history there as for a dropout, so the
  // replay equals that of the two good stretches with a NaN row between them, less that row.
  std::ofstream(good) << "z,phi_0,u_prev\n0.5,1,0\n0.4,1,0.1\nnan,1,0.2\n0.2,1,0.1\n0.2,1,0.05\n";
  const auto g = run("--filter=-1 --warmup 0 " + good);
  REQUIRE(g.status == 0);
  const auto grows = parse_csv(g.out, header);
  REQUIRE(grows.size() == 5);
  for (size_t i = 0; i < 4; ++i) {
    const auto& want = grows[i < 2 ? i : i + 1];
    INFO("row " << i);
    CHECK(std::memcmp(rows[i].data(), want.data(), want.size() * sizeof(double)) == 0);
  }
  std::remove(path.c_str());
  std::remove(good.c_str());
  std::remove(out.c_str());
}
