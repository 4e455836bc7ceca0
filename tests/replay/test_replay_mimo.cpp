// rcac-replay's MIMO format (--lz/--lu) run as a program: the log format round-trips (the tool's
// output equals the library's MimoRcac on the same numbers, bit for bit, in double and float), its θ
// is the batch minimiser of the MIMO cost, and bad input is refused with one line, exit status 2. The
// run-time-size updater (examples/replay/dynamic_updater.hpp) agrees with MimoRcac to rounding at
// compiled sizes, and the tool's θ at sizes outside the compiled set is the batch minimiser.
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
#include "../../examples/replay/dynamic_updater.hpp"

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
  // lθ = 4: a compiled size; the last two cases (lθ = 2) run on the run-time-size updater.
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
       f, ":1: column 'phi_1_2' appears twice"},
      {"unknown column", "t,z_0,z_1,phi_0_0,phi_0_1,phi_0_2,phi_0_3,phi_1_0,phi_1_1,phi_1_2,phi_1_3,u_prev_0,u_prev_1\n0," +
                             good_row,
       f, ":1: unknown column 't'; the columns are z_0, z_1, phi_0_0"},
      {"missing column", "z_0,phi_0_0,phi_0_1,phi_0_2,phi_0_3,phi_1_0,phi_1_1,phi_1_2,phi_1_3,u_prev_0,u_prev_1\n" +
                             good_row,
       f, ":1: no column 'z_1'"},
      {"columns not a multiple of LU", "z_0,z_1,phi_0_0,u_prev_0,u_prev_1\n1,2,3,4,5\n", f,
       ":1: header has 1 phi_<row>_<col> columns"},
      {"ragged row", good_header + good_row + "1,2,3\n", f, ":3: 3 fields, expected 12"},
      {"non-numeric", good_header + "1,2,x,4,5,6,7,8,9,10,11,12\n", f, ":2: column 3 (phi_0_0) is not a number: 'x'"},
      {"empty field", good_header + "1,2,3,4,5,6,7,8,9,10,11,\n", f, ":2: column 12 (u_prev_1) is empty"},
      {"cut last line", good_header + good_row + "1,2,3,4,5,6,7,8,9,10,11,1", f, ":3: the file ends inside this line"},
      {"no data", good_header, f, "no data rows"},
      {"run-time size, bad R_z", "z_0,z_1,phi_0_0,phi_0_1,phi_1_0,phi_1_1,u_prev_0,u_prev_1\n1,2,3,4,5,6,7,8\n",
       f + "--rz=1,2,2,1", "--rz: R_z must be positive definite"},
      {"run-time size, bad p0", "z_0,z_1,phi_0_0,phi_0_1,phi_1_0,phi_1_1,u_prev_0,u_prev_1\n1,2,3,4,5,6,7,8\n",
       f + "--p0=1,2,3", "--p0: expected 1, 2 (diagonal) or 4"},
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
    CHECK(r.out.empty());  // nothing is written unless the whole replay succeeds
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK(r.err.rfind("rcac-replay: ", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  std::remove(path.c_str());
}

namespace {

using MatD = Eigen::MatrixXd;
using VecD = Eigen::VectorXd;

// A random symmetric positive (semi-)definite matrix of rank `rank`, scaled by `s`.
MatD random_gram(int n, int rank, double s, std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  if (rank == 0) return MatD::Zero(n, n);
  MatD A(rank, n);
  for (int i = 0; i < rank; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = n01(rng);
  return s * A.transpose() * A / static_cast<double>(rank);
}

// DynamicRcac<double> against MimoRcac<double, LZ_, LU_, L_, NF_> on the same random inputs (with
// dropouts): the same statuses and θ bit for bit held over a dropout; returns the largest relative θ
// difference over the steps. R_u has rank ru_rank (0: R_u = 0, the l_z-row form).
template <int LZ_, int LU_, int L_, int NF_>
double compare_fixed_dynamic(std::uint64_t seed, int ru_rank, double lambda, int warmup) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  using Fixed = rcac::MimoRcac<double, LZ_, LU_, L_, NF_>;
  typename Fixed::Config fc;
  rcac_replay::DynamicRcac<double>::Config dc;
  dc.lz = LZ_;
  dc.lu = LU_;
  dc.n = L_;
  const MatD rz = random_gram(LZ_, LZ_ + 1, 1.5, rng) + 0.2 * MatD::Identity(LZ_, LZ_);
  const MatD ru = random_gram(LU_, ru_rank, 0.1, rng);
  const MatD p0 = random_gram(L_, L_ + 2, 0.5, rng) + 0.05 * MatD::Identity(L_, L_);
  VecD theta0(L_);
  for (int i = 0; i < L_; ++i) theta0(i) = 0.1 * n01(rng);
  fc.rz = rz;
  fc.ru = ru;
  fc.p0 = p0;
  fc.theta0 = theta0;
  fc.lambda = lambda;
  fc.warmup = warmup;
  dc.rz = rz;
  dc.ru = ru;
  dc.p0 = p0;
  dc.theta0 = theta0;
  dc.lambda = lambda;
  dc.warmup = warmup;
  for (int t = 1; t <= NF_; ++t) {
    MatD N(LZ_, LU_);
    for (int i = 0; i < LZ_; ++i)
      for (int j = 0; j < LU_; ++j) N(i, j) = n01(rng);
    fc.tap(t) = N;
    dc.taps.push_back(N);
  }
  Fixed fixed;
  rcac_replay::DynamicRcac<double> dyn;
  REQUIRE_FALSE(fixed.configure(fc));
  REQUIRE_FALSE(dyn.configure(dc));
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    typename Fixed::ZVector z;
    typename Fixed::Regressor phi;
    typename Fixed::UVector u;
    for (int i = 0; i < LZ_; ++i) z(i) = n01(rng);
    for (int i = 0; i < LU_; ++i) u(i) = n01(rng);
    for (int r = 0; r < LU_; ++r)
      for (int c = 0; c < L_; ++c) phi(r, c) = n01(rng);
    if (k % 97 == 50) phi(0, L_ - 1) = std::numeric_limits<double>::quiet_NaN();  // a dropout
    if (k % 89 == 30) z(LZ_ - 1) = std::numeric_limits<double>::infinity();
    const VecD before = dyn.theta();
    const auto rf = fixed.step(z, phi, u);
    const auto rd = dyn.step(VecD(z), MatD(phi), VecD(u));
    INFO("step " << k);
    REQUIRE(rcac::to_string(rd.status) == std::string(rcac::to_string(rf.status)));
    if (rd.status == rcac::StepStatus::non_finite_input)
      CHECK(std::memcmp(before.data(), dyn.theta().data(), sizeof(double) * L_) == 0);
    const VecD tf = fixed.theta();
    worst = std::max(worst, (dyn.theta() - tf).cwiseAbs().maxCoeff() / std::max(1.0, tf.cwiseAbs().maxCoeff()));
    const VecD uf = rf.u;
    CHECK((rd.u - uf).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, uf.cwiseAbs().maxCoeff()));
    const MatD pf = fixed.covariance();
    CHECK((dyn.covariance() - pf).cwiseAbs().maxCoeff() <= 1e-12 * pf.cwiseAbs().maxCoeff());
  }
  return worst;
}

}  // namespace

TEST_CASE("The run-time-size updater agrees with MimoRcac to rounding at compiled sizes", "[replay][mimo]") {
  // The tool's compiled sizes (with its 4 taps) and others; R_u full rank and singular, λ = 1 and < 1.
  CHECK(compare_fixed_dynamic<2, 2, 4, 4>(1, 3, 0.99, 0) <= 1e-12);
  CHECK(compare_fixed_dynamic<2, 2, 6, 4>(2, 1, 1.0, 2) <= 1e-12);  // singular R_u
  CHECK(compare_fixed_dynamic<2, 2, 8, 4>(3, 3, 1.0, 0) <= 1e-12);
  CHECK(compare_fixed_dynamic<3, 3, 6, 4>(4, 4, 0.995, 1) <= 1e-12);
  CHECK(compare_fixed_dynamic<3, 3, 9, 4>(5, 1, 0.98, 0) <= 1e-12);
  CHECK(compare_fixed_dynamic<1, 2, 3, 2>(6, 3, 1.0, 0) <= 1e-12);
  CHECK(compare_fixed_dynamic<3, 1, 2, 1>(7, 2, 0.99, 0) <= 1e-12);
  CHECK(compare_fixed_dynamic<1, 1, 1, 3>(8, 2, 1.0, 0) <= 1e-12);
  CHECK(compare_fixed_dynamic<2, 3, 5, 2>(9, 0, 1.0, 0) <= 1e-12);  // R_u = 0: the l_z-row form
}

TEST_CASE("rcac-replay at sizes outside the compiled set reproduces the batch minimiser", "[replay][mimo]") {
  struct Size {
    int lz, lu, n, nf;
  };
  // l_z < l_u, l_z > l_u, and n_f beyond the compiled 4 taps at a compiled (l_z, l_u, lθ).
  for (const Size sz : {Size{1, 2, 3, 2}, Size{3, 2, 5, 3}, Size{2, 2, 4, 6}}) {
    INFO("lz " << sz.lz << " lu " << sz.lu << " ltheta " << sz.n << " nf " << sz.nf);
    std::mt19937_64 rng(static_cast<std::uint64_t>(100 + sz.lz * 10 + sz.lu + sz.nf));
    std::normal_distribution<double> n01(0.0, 1.0);
    const std::string path = temp_path("dyn.csv");
    rcac_test::MimoLoggedSteps s;
    const int steps = 80;
    {
      std::ofstream f(path);
      // The columns in a non-canonical order, with a time column passed through.
      f << "time";
      for (int i = 0; i < sz.lu; ++i) f << ",u_prev_" << i;
      for (int r = sz.lu - 1; r >= 0; --r)
        for (int c = 0; c < sz.n; ++c) f << ",phi_" << r << "_" << c;
      for (int i = 0; i < sz.lz; ++i) f << ",z_" << i;
      f << "\n";
      char buf[32];
      const auto put = [&](double v) {
        std::snprintf(buf, sizeof buf, ",%.17g", v);
        f << buf;
      };
      for (int k = 0; k < steps; ++k) {
        Eigen::Matrix<long double, Eigen::Dynamic, 1> z(sz.lz), u(sz.lu);
        Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> phi(sz.lu, sz.n);
        for (int i = 0; i < sz.lz; ++i) z(i) = n01(rng);
        for (int i = 0; i < sz.lu; ++i) u(i) = n01(rng);
        for (int r = 0; r < sz.lu; ++r)
          for (int c = 0; c < sz.n; ++c) phi(r, c) = n01(rng);
        f << k;
        for (int i = 0; i < sz.lu; ++i) put(static_cast<double>(u(i)));
        for (int r = sz.lu - 1; r >= 0; --r)
          for (int c = 0; c < sz.n; ++c) put(static_cast<double>(phi(r, c)));
        for (int i = 0; i < sz.lz; ++i) put(static_cast<double>(z(i)));
        f << "\n";
        s.z.push_back(z);
        s.u_prev.push_back(u);
        s.phi.push_back(phi);
      }
    }
    rcac_test::MimoBatchProblem pb;
    using MatL = rcac_test::MimoBatchProblem::MatL;
    pb.p0 = 0.5L * MatL::Identity(sz.n, sz.n);
    pb.theta0 = Eigen::Matrix<long double, Eigen::Dynamic, 1>::Zero(sz.n);
    pb.rz = MatL::Identity(sz.lz, sz.lz);
    pb.ru = 0.1L * MatL::Identity(sz.lu, sz.lu);
    pb.lambda = 0.99L;
    pb.warmup = 0;
    std::string filter;
    for (int t = 0; t < sz.nf; ++t) {
      MatL N(sz.lz, sz.lu);
      for (int i = 0; i < sz.lz; ++i)
        for (int j = 0; j < sz.lu; ++j) {
          N(i, j) = static_cast<long double>(0.25 * (i + 1) - 0.5 * j + (t % 2 == 0 ? 0.75 : -0.4));
          char buf[32];
          std::snprintf(buf, sizeof buf, "%s%.17g", filter.empty() ? "" : ",", static_cast<double>(N(i, j)));
          filter += buf;
        }
      pb.taps.push_back(N);
    }
    const auto r = run("--lz " + std::to_string(sz.lz) + " --lu " + std::to_string(sz.lu) + " --filter=" + filter +
                       " --ru 0.1 --lambda 0.99 --p0 0.5 --warmup 0 --pass time " + path);
    REQUIRE(r.status == 0);
    const Output o = parse(r.out);
    std::string want = "time";
    for (int i = 0; i < sz.lu; ++i) want += ",u_" + std::to_string(i);
    for (int i = 0; i < sz.n; ++i) want += ",theta_" + std::to_string(i);
    CHECK(o.header == want + ",status");
    REQUIRE(o.rows.size() == static_cast<size_t>(steps));
    for (int k = 0; k < steps; ++k) {
      const auto ref = rcac_test::mimo_batch_minimiser(pb, s, k);
      const auto& row = o.rows[static_cast<size_t>(k)];
      REQUIRE(row.size() == static_cast<size_t>(1 + sz.lu + sz.n));
      CHECK(std::lround(row[0]) == k);  // the time column passed through
      Eigen::Matrix<long double, Eigen::Dynamic, 1> got(sz.n);
      for (int i = 0; i < sz.n; ++i) got(i) = row[static_cast<size_t>(1 + sz.lu + i)];
      INFO("step " << k);
      CHECK(static_cast<double>((got - ref).norm() / std::max<long double>(1, ref.norm())) < 1e-9);
    }
    CHECK(r.err.find(std::to_string(steps) + " rows, 0 rejected") != std::string::npos);
    std::remove(path.c_str());
  }
}

TEST_CASE("rcac-replay's MIMO format skips and counts bad rows with --bad-rows skip", "[replay][mimo]") {
  // A compiled size (2,2,4) and a run-time one (1,2,1): the same reader for both.
  const std::string path = temp_path("skip.csv");
  for (const bool compiled : {true, false}) {
    INFO((compiled ? "compiled size" : "run-time size"));
    std::string header, row, args;
    if (compiled) {
      header = "z_0,z_1,phi_0_0,phi_0_1,phi_0_2,phi_0_3,phi_1_0,phi_1_1,phi_1_2,phi_1_3,u_prev_0,u_prev_1\n";
      row = "0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1,0.01,0.02\n";
      args = "--lz 2 --lu 2 --filter=1,0,0,1 --bad-rows skip ";
    } else {
      header = "u_prev_1,z_0,phi_1_0,phi_0_0,u_prev_0\n";
      row = "0.02,0.1,0.3,0.4,0.01\n";
      args = "--lz 1 --lu 2 --filter=1,0.5 --bad-rows skip ";
    }
    std::ofstream(path) << header << row << row << "1,2\n" << row << row.substr(0, row.size() - 2);
    const auto r = run(args + path);
    REQUIRE(r.status == 0);
    CHECK(r.err.find(path + ":4: 2 fields") != std::string::npos);
    CHECK(r.err.find(path + ":6: the file ends inside this line") != std::string::npos);
    CHECK(r.err.find("3 rows, 0 rejected") != std::string::npos);
    CHECK(r.err.find("2 bad rows skipped") != std::string::npos);
    CHECK(parse(r.out).rows.size() == 3);
    // The default refuses the same log at its first bad row, having written nothing.
    const auto refused = run(args.substr(0, args.find("--bad-rows")) + path);
    CHECK(refused.status == 2);
    CHECK(refused.out.empty());
    CHECK(refused.err.find(path + ":4: 2 fields") != std::string::npos);
  }
  std::remove(path.c_str());
}
