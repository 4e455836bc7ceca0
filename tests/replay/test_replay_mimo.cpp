// rcac-replay's MIMO format (--lz/--lu) run as a program: the log format round-trips (the tool's
// output equals the library's MimoRcac on the same numbers, bit for bit, in double and float), its θ
// is the batch minimiser of the MIMO cost, and bad input is refused with one line, exit status 2.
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
#include "batch_reference_mimo.hpp"
#include "rcac/core/mimo_updater.hpp"

namespace {

using rcac_test::Run;
using rcac_test::run;
using rcac_test::temp_path;

// Rows of numbers and the last (status) column as text.
struct Output {
  std::string header;
  std::vector<std::vector<double>> rows;
  std::vector<std::string> status;
};

Output parse(const std::string& text) {
  Output o;
  std::istringstream in(text);
  std::getline(in, o.header);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream ls(line);
    std::string f;
    std::vector<std::string> fields;
    while (std::getline(ls, f, ',')) fields.push_back(f);
    for (size_t i = 0; i + 1 < fields.size(); ++i) row.push_back(std::strtod(fields[i].c_str(), nullptr));
    o.rows.push_back(row);
    o.status.push_back(fields.empty() ? "" : fields.back());
  }
  return o;
}

constexpr int LZ = 2, LU = 2, L = 4, K = 120;

// A random log in the MIMO format, with 17 significant digits (so the tool reads exactly these numbers).
struct MimoLog {
  std::vector<Eigen::Vector2d> z, u;
  std::vector<Eigen::Matrix<double, LU, L>> phi;
};

MimoLog write_log(const std::string& path, std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  MimoLog log;
  std::ofstream f(path);
  f << "z_0,z_1";
  for (int r = 0; r < LU; ++r)
    for (int c = 0; c < L; ++c) f << ",phi_" << r << "_" << c;
  f << ",u_prev_0,u_prev_1\n";
  char buf[32];
  const auto put = [&](double v, bool first = false) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    f << (first ? "" : ",") << buf;
  };
  for (int k = 0; k < K; ++k) {
    Eigen::Vector2d z(n01(rng), n01(rng)), u(n01(rng), n01(rng));
    Eigen::Matrix<double, LU, L> phi;
    for (int r = 0; r < LU; ++r)
      for (int c = 0; c < L; ++c) phi(r, c) = n01(rng);
    put(z(0), true);
    put(z(1));
    for (int r = 0; r < LU; ++r)
      for (int c = 0; c < L; ++c) put(phi(r, c));
    put(u(0));
    put(u(1));
    f << "\n";
    log.z.push_back(z);
    log.u.push_back(u);
    log.phi.push_back(phi);
  }
  return log;
}

const char* kArgs = "--lz 2 --lu 2 --filter=0.5,-0.2,0.1,0.8,-1,0.3,0.2,-1.2 --rz=2,0.5,0.5,1 --ru 0.1 "
                    "--lambda 0.99 --p0 0.5 --theta0=0.1,-0.2,0.05,0 --warmup 0";

template <class Scalar>
typename rcac::MimoRcac<Scalar, LZ, LU, L, 4>::Config library_config() {
  typename rcac::MimoRcac<Scalar, LZ, LU, L, 4>::Config c;  // the tool's instantiation: 4 taps
  c.tap(1) << Scalar(0.5), Scalar(-0.2), Scalar(0.1), Scalar(0.8);
  c.tap(2) << Scalar(-1), Scalar(0.3), Scalar(0.2), Scalar(-1.2);
  c.rz << Scalar(2), Scalar(0.5), Scalar(0.5), Scalar(1);
  c.ru = Scalar(0.1) * Eigen::Matrix<Scalar, LU, LU>::Identity();
  c.lambda = Scalar(0.99);
  c.set_p0(Scalar(0.5));
  c.theta0 << Scalar(0.1), Scalar(-0.2), Scalar(0.05), Scalar(0);
  c.warmup = 0;
  return c;
}

// The tool's output against MimoRcac<Scalar> on the same numbers: equal bit for bit (the tool prints
// max_digits10 digits, which read back to the same Scalar).
template <class Scalar>
void check_round_trip(const Output& o, const MimoLog& log) {
  rcac::MimoRcac<Scalar, LZ, LU, L, 4> ref;
  REQUIRE_FALSE(ref.configure(library_config<Scalar>()));
  REQUIRE(o.rows.size() == static_cast<size_t>(K));
  long mismatches = 0;
  for (int k = 0; k < K; ++k) {
    const auto res = ref.step(log.z[static_cast<size_t>(k)].cast<Scalar>(), log.phi[static_cast<size_t>(k)].cast<Scalar>(),
                              log.u[static_cast<size_t>(k)].cast<Scalar>());
    const auto& row = o.rows[static_cast<size_t>(k)];
    REQUIRE(row.size() == static_cast<size_t>(LU + L));
    CHECK(o.status[static_cast<size_t>(k)] == rcac::to_string(res.status));
    for (int i = 0; i < LU; ++i) {
      const Scalar got = static_cast<Scalar>(row[static_cast<size_t>(i)]);
      mismatches += std::memcmp(&got, &res.u(i), sizeof got) != 0;
    }
    for (int i = 0; i < L; ++i) {
      const Scalar got = static_cast<Scalar>(row[static_cast<size_t>(LU + i)]);
      const Scalar want = ref.theta()(i);
      mismatches += std::memcmp(&got, &want, sizeof got) != 0;
    }
  }
  CHECK(mismatches == 0);
}

}  // namespace

TEST_CASE("rcac-replay's MIMO format round-trips and reproduces the batch minimiser", "[replay][mimo]") {
  std::mt19937_64 rng(77);
  const std::string path = temp_path("log.csv");
  const MimoLog log = write_log(path, rng);

  const auto r = run(std::string(kArgs) + " " + path);
  REQUIRE(r.status == 0);
  const Output o = parse(r.out);
  CHECK(o.header == "u_0,u_1,theta_0,theta_1,theta_2,theta_3,status");
  check_round_trip<double>(o, log);

  // The batch minimiser of the MIMO cost on the same log.
  rcac_test::MimoBatchProblem pb;
  using MatL = rcac_test::MimoBatchProblem::MatL;
  pb.p0 = 0.5L * MatL::Identity(L, L);
  pb.theta0 = Eigen::Matrix<long double, Eigen::Dynamic, 1>(L);
  pb.theta0 << 0.1L, -0.2L, 0.05L, 0;
  pb.rz = MatL(2, 2);
  pb.rz << 2, 0.5L, 0.5L, 1;
  pb.ru = 0.1L * MatL::Identity(2, 2);
  pb.lambda = 0.99L;
  MatL n1(2, 2), n2(2, 2);
  n1 << 0.5L, -0.2L, 0.1L, 0.8L;
  n2 << -1, 0.3L, 0.2L, -1.2L;
  pb.taps = {n1, n2};
  pb.warmup = 0;
  rcac_test::MimoLoggedSteps s;
  for (int k = 0; k < K; ++k) {
    s.z.push_back(log.z[static_cast<size_t>(k)].cast<long double>());
    s.phi.push_back(log.phi[static_cast<size_t>(k)].cast<long double>());
    s.u_prev.push_back(log.u[static_cast<size_t>(k)].cast<long double>());
    const auto ref = rcac_test::mimo_batch_minimiser(pb, s, k);
    Eigen::Matrix<long double, Eigen::Dynamic, 1> got(L);
    for (int i = 0; i < L; ++i) got(i) = o.rows[static_cast<size_t>(k)][static_cast<size_t>(LU + i)];
    INFO("step " << k);
    CHECK(static_cast<double>((got - ref).norm() / std::max<long double>(1, ref.norm())) < 1e-9);
  }

  // Single precision: the same format, float's digits.
  const auto rf = run(std::string("--float ") + kArgs + " " + path);
  REQUIRE(rf.status == 0);
  check_round_trip<float>(parse(rf.out), log);
  std::remove(path.c_str());
}

TEST_CASE("rcac-replay's MIMO format refuses bad input with one line naming the problem, exit 2", "[replay][mimo]") {
  const std::string path = temp_path("bad.csv");
  // lθ = 4: a size the tool is built for (the configuration is checked only then).
  const std::string good_header =
      "z_0,z_1,phi_0_0,phi_0_1,phi_0_2,phi_0_3,phi_1_0,phi_1_1,phi_1_2,phi_1_3,u_prev_0,u_prev_1\n";
  const std::string good_row = "1,2,3,4,5,6,7,8,9,10,11,12\n";
  struct Case {
    const char* what;
    std::string content;
    std::string args;
    std::string expect;
  };
  const std::string f = "--lz 2 --lu 2 --filter=1,0,0,1 ";
  const Case cases[] = {
      {"misnamed column", "z_0,z_1,phi_0_0,phi_0_1,phi_0_2,phi_0_3,phi_1_0,phi_1_2,phi_1_2,phi_1_3,u_prev_0,u_prev_1\n" +
                              good_row,
       f, ":1: column 8 is 'phi_1_2', expected 'phi_1_1'"},
      {"columns not a multiple of LU", "z_0,z_1,phi_0_0,u_prev_0,u_prev_1\n1,2,3,4,5\n", f, ":1: header has 5 columns"},
      {"ragged row", good_header + good_row + "1,2,3\n", f, ":3: 3 fields, expected 12"},
      {"non-numeric", good_header + "1,2,x,4,5,6,7,8,9,10,11,12\n", f, ":2: column 3 ('x') is not a number"},
      {"no data", good_header, f, "no data rows"},
      {"unsupported size", "z_0,z_1,phi_0_0,phi_0_1,phi_1_0,phi_1_1,u_prev_0,u_prev_1\n1,2,3,4,5,6,7,8\n", f,
       "ltheta = 2 is not built into rcac-replay"},
      {"lz without lu", good_header + good_row, "--lz 2 --filter=1", "--lu: needed with --lz"},
      {"filter count", good_header + good_row, "--lz 2 --lu 2 --filter=1,0,0", "--filter: expected n_f*2*2"},
      {"rz count", good_header + good_row, f + "--rz=1,2,3", "--rz: expected 1 or 4"},
      {"rz indefinite", good_header + good_row, f + "--rz=1,2,2,1", "--rz: R_z must be positive definite"},
      {"rz not symmetric", good_header + good_row, f + "--rz=1,0.5,0,1", "--rz: R_z must be symmetric"},
      {"ru indefinite", good_header + good_row, f + "--ru=1,0,0,-1", "--ru: R_u must be positive semi-definite"},
      {"p0 count", good_header + good_row, f + "--p0=1,2,3", "--p0"},
      {"SISO with a matrix rz", "z,p,u\n1,2,3\n", "--filter=-1 --rz=1,0,0,1", "--rz: expected one value"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    std::ofstream(path) << c.content;
    const auto r = run(c.args + " " + path);
    CHECK(r.status == 2);
    // The log is streamed: rows before a bad one have been written (here only for the ragged row).
    if (std::string(c.what) != "ragged row") CHECK(r.out.empty());
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK(r.err.rfind("rcac-replay: ", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  std::remove(path.c_str());
}
