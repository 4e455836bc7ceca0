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
    while (std::getline(ls, f, ',')) row.push_back(std::stod(f));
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
  CHECK(header == "u,theta_0,theta_1,theta_2");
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
      {"ragged row", "z,p,u\n1,2,3\n1,2\n", "--filter=-1", ":3: 2 fields, expected 3"},
      {"non-numeric", "z,p,u\n1,abc,3\n", "--filter=-1", ":2: column 2 ('abc') is not a number"},
      {"no data", "z,p,u\n", "--filter=-1", "no data rows"},
      {"too many columns", "z,a,b,c,d,e,f,g,h,i,j,k,l,m,u\n", "--filter=-1", "columns"},
      {"unknown flag", "z,p,u\n1,2,3\n", "--filter=-1 --bogus", "--bogus"},
      {"bad number", "z,p,u\n1,2,3\n", "--filter=-1 --rz abc", "--rz"},
      {"rejected R_z", "z,p,u\n1,2,3\n", "--filter=-1 --rz 0", "--rz: R_z must be > 0"},
      {"rejected lambda", "z,p,u\n1,2,3\n", "--filter=-1 --lambda 1.5", "--lambda"},
      {"zero filter", "z,p,u\n1,2,3\n", "--filter=0,0", "--filter"},
      {"too many taps", "z,p,u\n1,2,3\n", "--filter=1,1,1,1,1", "--filter"},
      {"bad p0 size", "z,p,q,u\n1,2,3,4\n", "--filter=-1 --p0=1,2,3", "--p0"},
      {"indefinite p0", "z,p,q,u\n1,2,3,4\n", "--filter=-1 --p0=1,2,2,1", "--p0"},
      {"bad deadzone", "z,p,u\n1,2,3\n", "--filter=-1 --deadzone wide", "--deadzone"},
      {"bad deadzone width", "z,p,u\n1,2,3\n", "--filter=-1 --deadzone hard --dz-s=-1", "--dz-s"},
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
  std::ofstream(path) << "z,p,u\n0.5,1,0\n0.4,1,0.1\n0.3,1,0.2\nnan,1,0.2\n0.2,1,0.1\n0.2,1,0.1\n";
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
  std::ofstream(path) << "z,p,u\n1e-310,1,0\n0.4,4.9e-324,0.1\n0.3,1,0.2\n";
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
