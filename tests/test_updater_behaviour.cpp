// The RCAC updater's contract beyond the batch equivalence: no heap, numerical health over long
// float runs, rejected hyperparameters, non-finite input, reset and freeze.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>

#include "bit_identical.hpp"
#include "rcac/core/updater.hpp"

using rcac_test::bit_identical;

namespace {

template <class Scalar, int L>
using Upd = rcac::Rcac<Scalar, L, 2>;

template <class Scalar, int L>
typename Upd<Scalar, L>::Config flown_rate_config() {
  typename Upd<Scalar, L>::Config c;  // the flight-tested rate loop (docs/algorithm.md §9), flown convention
  c.set_p0(Scalar(1.1e-3));
  c.rz = Scalar(1);
  c.ru = Scalar(0.1);
  c.filter << Scalar(0), Scalar(-10);
  c.warmup = 4;
  return c;
}

template <class Matrix>
bool symmetric_positive_definite(const Matrix& P) {
  for (int i = 0; i < P.rows(); ++i)
    for (int j = 0; j < P.cols(); ++j)
      if (std::memcmp(&P(i, j), &P(j, i), sizeof(P(i, j))) != 0) return false;
  const Eigen::MatrixXd Pd = P.template cast<double>();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Pd);
  return es.info() == Eigen::Success && es.eigenvalues().minCoeff() > 0.0;
}

}  // namespace

TEMPLATE_TEST_CASE("the per-step call never allocates", "[updater][heap]", float, double) {
  using Scalar = TestType;
  // The switch is live: a dynamic allocation under it is caught.
  Eigen::internal::set_is_malloc_allowed(false);
  CHECK_THROWS([] { Eigen::MatrixXd m(4, 4); m.setZero(); }());
  Eigen::internal::set_is_malloc_allowed(true);

  Upd<Scalar, 2> one_row;
  Upd<Scalar, 3> two_row;
  auto c1 = flown_rate_config<Scalar, 2>();
  c1.ru = Scalar(0);
  c1.lambda = Scalar(0.99);
  REQUIRE_FALSE(one_row.configure(c1));
  REQUIRE_FALSE(two_row.configure(flown_rate_config<Scalar, 3>()));
  std::mt19937 rng(7);
  std::normal_distribution<Scalar> n01(Scalar(0), Scalar(1));
  Eigen::internal::set_is_malloc_allowed(false);
  int updated = 0;
  Scalar u1 = 0, u2 = 0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Matrix<Scalar, 1, 2> p2(n01(rng), n01(rng));
    const Eigen::Matrix<Scalar, 1, 3> p3(n01(rng), n01(rng), Scalar(0));
    const auto r1 = one_row.step(n01(rng), p2, u1);
    const auto r2 = two_row.step(n01(rng), p3, u2);
    u1 = r1.u;
    u2 = r2.u;
    updated += r1.updated() + r2.updated();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(updated == 2 * (200 - 4));
}

TEMPLATE_TEST_CASE("P stays symmetric positive definite and θ finite over 10^6 float steps",
                   "[updater][health]", float) {
  using Scalar = TestType;
  enum class Data { exciting, constant, zero };
  const auto run = [](Data data, Scalar lambda, Scalar ru) {
    Upd<Scalar, 3> r;
    auto c = flown_rate_config<Scalar, 3>();
    c.lambda = lambda;
    c.ru = ru;
    REQUIRE_FALSE(r.configure(c));
    std::mt19937 rng(99);
    std::normal_distribution<Scalar> n01(Scalar(0), Scalar(1));
    Scalar u = 0;
    long guarded = 0;
    for (long k = 0; k < 1000000; ++k) {
      Eigen::Matrix<Scalar, 1, 3> phi;
      const Scalar z = data == Data::zero ? Scalar(0) : n01(rng);
      if (data == Data::exciting) phi << n01(rng), n01(rng), n01(rng);
      if (data == Data::constant) phi << Scalar(0.5), Scalar(-0.2), Scalar(0);
      if (data == Data::zero) phi.setZero();
      const auto res = r.step(z, phi, u);
      guarded += res.status == rcac::StepStatus::numerical_guard;
      // The loop's saturation: the applied control is bounded even if φθ is not.
      u = std::max(Scalar(-1), std::min(Scalar(1), res.u));
      REQUIRE(std::isfinite(res.u));
    }
    INFO("steps rejected by the numerical guard: " << guarded);
    CHECK(rcac::all_finite(r.theta()));
    CHECK(symmetric_positive_definite(r.covariance()));
    return guarded;
  };
  SECTION("exciting data, λ = 1, two-row") { CHECK(run(Data::exciting, Scalar(1), Scalar(0.1)) == 0); }
  SECTION("exciting data, λ = 1, one-row") { CHECK(run(Data::exciting, Scalar(1), Scalar(0)) == 0); }
  SECTION("exciting data, λ = 0.99, two-row") { CHECK(run(Data::exciting, Scalar(0.99), Scalar(0.1)) == 0); }
  SECTION("constant regressor, λ = 1") { CHECK(run(Data::constant, Scalar(1), Scalar(0.1)) == 0); }
  SECTION("constant regressor, λ = 1, one-row") { CHECK(run(Data::constant, Scalar(1), Scalar(0)) == 0); }
  SECTION("all-zero regressor, λ = 1") { CHECK(run(Data::zero, Scalar(1), Scalar(0.1)) == 0); }
  SECTION("all-zero regressor, λ = 0.99: P would overflow; the guard keeps it finite") {
    // Without information, P_k = P_{k−1}/λ grows until float overflows (≈ 8,000 steps here);
    // those updates must be rejected rather than written.
    CHECK(run(Data::zero, Scalar(0.99), Scalar(0.1)) > 0);
  }
}

TEST_CASE("invalid hyperparameters are rejected with the parameter's name", "[updater][config]") {
  using R = Upd<double, 2>;
  const auto good = flown_rate_config<double, 2>();
  R r;
  REQUIRE_FALSE(r.configure(good));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Bad {
    const char* what;
    R::Config cfg;
    const char* parameter;
    rcac::ErrorCode code;
  };
  std::vector<Bad> bad;
  auto with = [&](const char* what, auto&& edit, const char* param, rcac::ErrorCode code) {
    R::Config c = good;
    edit(c);
    bad.push_back({what, c, param, code});
  };
  with("P0 indefinite", [](R::Config& c) { c.p0 << 1, 2, 2, 1; }, "p0", rcac::ErrorCode::not_positive_definite);
  with("P0 negative", [](R::Config& c) { c.set_p0(-1); }, "p0", rcac::ErrorCode::not_positive_definite);
  with("P0 zero", [](R::Config& c) { c.set_p0(0); }, "p0", rcac::ErrorCode::not_positive_definite);
  with("P0 asymmetric", [](R::Config& c) { c.p0 << 1, 0.5, 0, 1; }, "p0", rcac::ErrorCode::not_positive_definite);
  with("P0 NaN", [&](R::Config& c) { c.p0(1, 1) = nan; }, "p0", rcac::ErrorCode::non_finite);
  with("theta0 inf", [&](R::Config& c) { c.theta0(0) = inf; }, "theta0", rcac::ErrorCode::non_finite);
  with("Rz zero", [](R::Config& c) { c.rz = 0; }, "rz", rcac::ErrorCode::not_positive);
  with("Rz negative", [](R::Config& c) { c.rz = -1; }, "rz", rcac::ErrorCode::not_positive);
  with("Rz NaN", [&](R::Config& c) { c.rz = nan; }, "rz", rcac::ErrorCode::non_finite);
  with("Ru negative", [](R::Config& c) { c.ru = -0.1; }, "ru", rcac::ErrorCode::negative);
  with("Ru inf", [&](R::Config& c) { c.ru = inf; }, "ru", rcac::ErrorCode::non_finite);
  with("lambda zero", [](R::Config& c) { c.lambda = 0; }, "lambda", rcac::ErrorCode::out_of_range);
  with("lambda above 1", [](R::Config& c) { c.lambda = 1.0001; }, "lambda", rcac::ErrorCode::out_of_range);
  with("lambda NaN", [&](R::Config& c) { c.lambda = nan; }, "lambda", rcac::ErrorCode::non_finite);
  with("filter all zero", [](R::Config& c) { c.filter.setZero(); }, "filter", rcac::ErrorCode::all_zero);
  with("filter NaN", [&](R::Config& c) { c.filter(0) = nan; }, "filter", rcac::ErrorCode::non_finite);
  with("warmup negative", [](R::Config& c) { c.warmup = -1; }, "warmup", rcac::ErrorCode::negative);
  for (const Bad& b : bad) {
    INFO(b.what);
    R fresh;
    const auto err = fresh.configure(b.cfg);
    CHECK(err);
    CHECK(std::string(err.parameter) == b.parameter);
    CHECK(err.code == b.code);
    CHECK(std::string(err.message).size() > 5);
    CHECK_FALSE(fresh.configured());
    // A configured updater keeps its previous, valid configuration.
    const auto theta_before = r.theta();
    CHECK(r.configure(b.cfg));
    CHECK(r.configured());
    CHECK(r.config().p0 == good.p0);
    CHECK(bit_identical(r.theta(), theta_before));
  }
  // The default configuration is invalid only in its filter, which must be chosen.
  R d;
  CHECK(std::string(d.configure(R::Config{}).parameter) == "filter");
  CHECK(d.step(1.0, Eigen::RowVector2d(1, 1), 0.0).status == rcac::StepStatus::not_configured);
}

TEMPLATE_TEST_CASE("non-finite z, φ or u_prev leave θ and P bit-identical", "[updater][nonfinite]", float,
                   double) {
  using Scalar = TestType;
  using R = Upd<Scalar, 2>;
  using Row = typename R::Regressor;
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  auto cfg = flown_rate_config<Scalar, 2>();
  cfg.set_p0(Scalar(0.05));
  R r;
  REQUIRE_FALSE(r.configure(cfg));
  std::mt19937 rng(3);
  std::normal_distribution<Scalar> n01(Scalar(0), Scalar(1));
  Scalar u = 0;
  for (int k = 0; k < 50; ++k) u = r.step(n01(rng), Row(n01(rng), n01(rng)), u).u;
  REQUIRE(r.theta().norm() > Scalar(0));

  struct Input {
    const char* what;
    Scalar z;
    Row phi;
    Scalar u_prev;
    bool phi_finite;
  };
  const Input inputs[] = {
      {"z NaN", nan, Row(Scalar(0.3), Scalar(-1)), Scalar(0.1), true},
      {"z +inf", inf, Row(Scalar(0.3), Scalar(-1)), Scalar(0.1), true},
      {"phi NaN", Scalar(0.2), Row(nan, Scalar(1)), Scalar(0.1), false},
      {"phi -inf", Scalar(0.2), Row(Scalar(1), -inf), Scalar(0.1), false},
      {"u_prev NaN", Scalar(0.2), Row(Scalar(0.3), Scalar(-1)), nan, true},
      {"u_prev inf", Scalar(0.2), Row(Scalar(0.3), Scalar(-1)), -inf, true},
  };
  for (const Input& in : inputs) {
    INFO(in.what);
    R copy = r;
    const auto theta = copy.theta();
    const auto P = copy.covariance();
    const auto res = copy.step(in.z, in.phi, in.u_prev);
    CHECK(res.status == rcac::StepStatus::non_finite_input);
    CHECK(std::isfinite(res.u));
    if (in.phi_finite) {
      CHECK(res.u == Approx(in.phi.dot(theta.transpose())));
    } else {
      CHECK(bit_identical(res.u, Scalar(0)));
    }
    CHECK(bit_identical(copy.theta(), theta));
    CHECK(bit_identical(copy.covariance(), P));
    // No update pairs samples across the gap: the next `warmup` steps only refill the history.
    for (int k = 0; k < cfg.warmup; ++k) {
      CHECK(copy.step(Scalar(0.1), Row(Scalar(1), Scalar(1)), Scalar(0)).status ==
            rcac::StepStatus::warming_up);
    }
    CHECK(copy.step(Scalar(0.1), Row(Scalar(1), Scalar(1)), Scalar(0)).status == rcac::StepStatus::updated);
  }
}

// The scalar kernel's flown mode (two-row, λ = 1) tests its inputs only after the update refuses
// them (updater.hpp): this checks, over random states and inputs, that every non-finite entry of
// (z, φ_k, u_{k−1}) is refused and reported, never adapted on, in both kernels (the sse kernel
// tests first).
template <class Scalar, int L, rcac::Kernel K>
void check_non_finite_never_accepted() {
  using R = rcac::Rcac<Scalar, L, 2, K>;
  using Row = typename R::Regressor;
  auto cfg = flown_rate_config<Scalar, L>();
  const Scalar bad[] = {std::numeric_limits<Scalar>::quiet_NaN(), std::numeric_limits<Scalar>::infinity(),
                        -std::numeric_limits<Scalar>::infinity()};
  std::mt19937 rng(11 + L);
  std::normal_distribution<double> n01(0.0, 1.0);
  int refused = 0, cases = 0;
  for (int trial = 0; trial < 40; ++trial) {
    R r;
    REQUIRE_FALSE(r.configure(cfg));
    // A random history (some of it with a zero regressor, where the gain can vanish).
    Scalar u = 0;
    const int steps = 5 + trial % 30;
    for (int k = 0; k < steps; ++k) {
      Row phi;
      for (int i = 0; i < L; ++i) phi(i) = trial % 4 == 0 ? Scalar(0) : static_cast<Scalar>(n01(rng));
      u = r.step(static_cast<Scalar>(n01(rng)), phi, u).u;
    }
    for (int where = 0; where < L + 2; ++where) {
      for (Scalar b : bad) {
        R copy = r;
        const auto theta = copy.theta();
        const auto P = copy.covariance();
        Scalar z = static_cast<Scalar>(n01(rng)), u_prev = static_cast<Scalar>(n01(rng));
        Row phi;
        for (int i = 0; i < L; ++i) phi(i) = trial % 4 == 0 ? Scalar(0) : static_cast<Scalar>(n01(rng));
        if (where == 0) z = b;
        else if (where == 1) u_prev = b;
        else phi(where - 2) = b;
        const auto res = copy.step(z, phi, u_prev);
        ++cases;
        refused += res.status == rcac::StepStatus::non_finite_input && bit_identical(copy.theta(), theta) &&
                   bit_identical(copy.covariance(), P) && std::isfinite(res.u);
      }
    }
  }
  CHECK(refused == cases);
}

TEMPLATE_TEST_CASE("the flown mode never adapts on a non-finite input, over random states", "[updater][nonfinite]",
                   float, double) {
  using S = TestType;
  check_non_finite_never_accepted<S, 1, rcac::Kernel::scalar>();
  check_non_finite_never_accepted<S, 2, rcac::Kernel::scalar>();
  check_non_finite_never_accepted<S, 3, rcac::Kernel::scalar>();
  check_non_finite_never_accepted<S, 6, rcac::Kernel::scalar>();
  check_non_finite_never_accepted<S, 2, rcac::default_kernel<S, 2>()>();
  check_non_finite_never_accepted<S, 3, rcac::default_kernel<S, 3>()>();
}

TEST_CASE("reset restores θ0 and P0, freeze keeps u = φθ without adapting", "[updater]") {
  using R = Upd<double, 2>;
  auto cfg = flown_rate_config<double, 2>();
  cfg.theta0 << 0.1, -0.2;
  cfg.set_p0(0.01);
  R r;
  REQUIRE_FALSE(r.configure(cfg));
  // A fresh loop behaves as θ0 says: u = φ θ0 until the first update.
  const auto first = r.step(1.0, Eigen::RowVector2d(2.0, 3.0), 0.0);
  CHECK(first.status == rcac::StepStatus::warming_up);
  CHECK(first.u == Approx(2.0 * 0.1 - 3.0 * 0.2));
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  double u = first.u;
  for (int k = 0; k < 30; ++k) u = r.step(n01(rng), Eigen::RowVector2d(n01(rng), n01(rng)), u).u;
  REQUIRE((r.theta() - cfg.theta0).norm() > 1e-6);

  r.freeze();
  const auto theta = r.theta();
  const auto P = r.covariance();
  const Eigen::RowVector2d phi(0.7, -0.4);
  const auto f = r.step(0.5, phi, u);
  CHECK(f.status == rcac::StepStatus::frozen);
  CHECK(f.u == Approx(phi.dot(theta.transpose())));
  CHECK(bit_identical(r.theta(), theta));
  CHECK(bit_identical(r.covariance(), P));
  r.freeze(false);
  CHECK(r.step(0.5, phi, f.u).status == rcac::StepStatus::updated);

  r.reset();
  CHECK(r.theta() == cfg.theta0);
  CHECK(r.covariance() == cfg.p0);
  CHECK(r.samples() == 0);
  CHECK(r.step(0.5, phi, 0.0).status == rcac::StepStatus::warming_up);
}

TEST_CASE("adjust() commits only healthy states", "[updater]") {
  Upd<double, 2> r;
  REQUIRE_FALSE(r.configure(flown_rate_config<double, 2>()));
  CHECK(r.adjust([](auto& theta, auto&) { theta(0) = 0.5; }));
  CHECK(r.theta()(0) == Approx(0.5));
  CHECK_FALSE(r.adjust([](auto& theta, auto&) { theta(1) = std::numeric_limits<double>::quiet_NaN(); }));
  CHECK_FALSE(r.adjust([](auto&, auto& P) { P(1, 1) = -1.0; }));
  CHECK(r.theta()(0) == Approx(0.5));
  CHECK(std::isfinite(r.theta()(1)));
  CHECK(r.covariance()(1, 1) > 0.0);
}

TEST_CASE("the two index conventions describe the same controller", "[updater][convention]") {
  // docs/algorithm.md §2: building φ_k from z_k with N = (0, N) is the papers' φ from z_{k−1} with N₁ = N,
  // one step later. Feed the same signals both ways and compare the gains.
  rcac::Rcac<double, 1, 2> flown;
  rcac::Rcac<double, 1, 1> paper;
  rcac::Rcac<double, 1, 2>::Config cf;
  cf.set_p0(0.5);
  cf.ru = 0.1;
  cf.filter << 0.0, -2.0;
  cf.warmup = 2;
  rcac::Rcac<double, 1, 1>::Config cp;
  cp.set_p0(0.5);
  cp.ru = 0.1;
  cp.filter << -2.0;
  cp.warmup = 1;
  REQUIRE_FALSE(flown.configure(cf));
  REQUIRE_FALSE(paper.configure(cp));
  // With R_u > 0 the control penalty (φθ)² weighs φ_k in one and φ_{k−1} in the other, so the two
  // costs differ; with R_u = 0 they are identical. Check the R_u = 0 case exactly.
  cf.ru = 0;
  cp.ru = 0;
  REQUIRE_FALSE(flown.configure(cf));
  REQUIRE_FALSE(paper.configure(cp));
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> z(200), u(200);
  for (auto& v : z) v = n01(rng);
  for (auto& v : u) v = n01(rng);
  // flown: step k gets z_k, φ_k = [z_k] and u_{k−1}, and applies u_k at once. In the papers'
  // labelling the same controller at step k has φ'_k = [z_{k−1}] and its control u'_k = u_{k−1}, so
  // its "previous applied control" is u'_{k−1} = u_{k−2}. Both give ẑ_k = z_k + N(z_{k−2}θ − u_{k−2}).
  double zprev = 0;
  for (int k = 0; k < 200; ++k) {
    const auto size = static_cast<size_t>(k);
    flown.step(z[size], Eigen::Matrix<double, 1, 1>(z[size]), k ? u[size - 1] : 0.0);
    paper.step(z[size], Eigen::Matrix<double, 1, 1>(zprev), k >= 2 ? u[size - 2] : 0.0);
    zprev = z[size];
    if (k == 199) CHECK(std::fabs(flown.theta()(0)) > 1e-3);  // the gains did adapt
    if (k >= 2) {
      INFO("k = " << k);
      CHECK(flown.theta()(0) == Approx(paper.theta()(0)).epsilon(1e-12));
    }
  }
}
