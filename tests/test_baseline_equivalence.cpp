// The benchmark's straightforward baseline (benchmarks/baseline_rcac.hpp: dynamic Eigen, general
// inverse, the formula of docs/algorithm.md §2 as written) and the library's Rcac produce the same θ sequence on
// the same data. The benchmarks compare their cost, so they must compute the same thing.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "../benchmarks/baseline_rcac.hpp"
#include "rcac/core/updater.hpp"

namespace {

struct Setting {
  double ru;
  double lambda;
  int warmup;
};

// Runs both over K steps with u_prev fed back from the library (as flown) and returns the largest
// difference of θ, relative to max(1, |θ|), over all steps; also counts the library's updates.
template <int N, int NF>
double max_theta_difference(std::mt19937_64& rng, const Setting& s, int K, int& updates) {
  std::normal_distribution<double> normal(0.0, 1.0);
  using R = rcac::Rcac<double, N, NF>;
  using B = rcac_bench::BaselineRcac<double>;
  typename R::Config cfg;
  for (int i = 0; i < NF; ++i) cfg.filter(i) = normal(rng);
  cfg.filter(NF - 1) = -10.0;  // the flown rate-loop tap, and never all zero
  Eigen::Matrix<double, N, N> A;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) A(i, j) = 0.3 * normal(rng);
  cfg.p0 = 0.01 * (A * A.transpose() + Eigen::Matrix<double, N, N>::Identity());
  cfg.p0 = 0.5 * (cfg.p0 + cfg.p0.transpose()).eval();
  for (int i = 0; i < N; ++i) cfg.theta0(i) = 0.1 * normal(rng);
  cfg.rz = 1.0;
  cfg.ru = s.ru;
  cfg.lambda = s.lambda;
  cfg.warmup = s.warmup;
  R lib;
  REQUIRE_FALSE(lib.configure(cfg));

  B base;
  base.configure(B::Mat(cfg.p0), B::Vec(cfg.theta0), cfg.rz, cfg.ru, cfg.lambda, B::Vec(cfg.filter), cfg.warmup);

  double worst = 0.0;
  double u_prev = 0.0;
  updates = 0;
  for (int k = 0; k < K; ++k) {
    const double z = 0.5 * normal(rng);
    Eigen::Matrix<double, N, 1> phi;
    for (int i = 0; i < N; ++i) phi(i) = normal(rng);
    const auto r = lib.step(z, phi.transpose(), u_prev);
    const double ub = base.step(z, B::Vec(phi), u_prev);
    if (r.updated()) ++updates;
    const double scale = std::max(1.0, lib.theta().cwiseAbs().maxCoeff());
    worst = std::max(worst, (lib.theta() - base.theta()).cwiseAbs().maxCoeff() / scale);
    worst = std::max(worst, std::abs(r.u - ub) / std::max(1.0, std::abs(r.u)));
    u_prev = r.u;
  }
  return worst;
}

template <int N, int NF>
void check_all_settings() {
  std::mt19937_64 rng(1234u + static_cast<unsigned>(N * 10 + NF));
  const Setting settings[] = {{0.0, 1.0, NF}, {0.1, 1.0, NF}, {0.01, 0.995, NF + 3}, {0.0, 0.99, 0}};
  for (const auto& s : settings) {
    int updates = 0;
    const int K = 1500;
    const double err = max_theta_difference<N, NF>(rng, s, K, updates);
    INFO("n_theta = " << N << ", n_f = " << NF << ", R_u = " << s.ru << ", lambda = " << s.lambda
                      << ", warmup = " << s.warmup << ": max relative difference " << err);
    CHECK(updates == K - s.warmup);  // every step after warm-up updated: the comparison covers them all
    CHECK(err < 1e-9);
  }
}

}  // namespace

TEST_CASE("baseline and library give the same theta sequence, n_theta = 1") { check_all_settings<1, 2>(); }
TEST_CASE("baseline and library give the same theta sequence, n_theta = 2") { check_all_settings<2, 2>(); }
TEST_CASE("baseline and library give the same theta sequence, n_theta = 3") { check_all_settings<3, 2>(); }
TEST_CASE("baseline and library give the same theta sequence, n_theta = 6") { check_all_settings<6, 2>(); }
TEST_CASE("baseline and library give the same theta sequence, n_theta = 12") { check_all_settings<12, 2>(); }
TEST_CASE("baseline and library give the same theta sequence, n_f = 1 and 3") {
  check_all_settings<3, 1>();
  check_all_settings<3, 3>();
}

TEST_CASE("the comparison detects a wrong baseline") {
  // A baseline that drops the R_u row (one-row update on two-row data) must differ: the check is live.
  std::mt19937_64 rng(99u);
  std::normal_distribution<double> normal(0.0, 1.0);
  using R = rcac::Rcac<double, 2, 2>;
  using B = rcac_bench::BaselineRcac<double>;
  R::Config cfg;
  cfg.filter << 0.0, -10.0;
  cfg.set_p0(0.01);
  cfg.ru = 0.1;
  R lib;
  REQUIRE_FALSE(lib.configure(cfg));
  B wrong;
  wrong.configure(B::Mat(cfg.p0), B::Vec(cfg.theta0), 1.0, 0.0, 1.0, B::Vec(cfg.filter), cfg.warmup);
  double worst = 0.0, u = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double z = normal(rng);
    Eigen::Vector2d phi(normal(rng), normal(rng));
    u = lib.step(z, phi.transpose(), u).u;
    wrong.step(z, B::Vec(phi), u);
    worst = std::max(worst, (lib.theta() - wrong.theta()).cwiseAbs().maxCoeff());
  }
  CHECK(worst > 1e-6);
}
