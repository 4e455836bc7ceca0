// The MIMO RCAC updater: against the batch minimiser of its cost, against the SISO Rcac at
// l_z = l_u = 1, no heap on the step, rejected steps, validation.
#include <catch2/catch.hpp>

#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "bit_identical.hpp"
#include "batch_reference_mimo.hpp"
#include "rcac/core/mimo_updater.hpp"
#include "rcac/core/updater.hpp"

using rcac_test::bit_identical;

namespace {

using Ld = long double;
using MatL = Eigen::Matrix<Ld, Eigen::Dynamic, Eigen::Dynamic>;
using VecL = Eigen::Matrix<Ld, Eigen::Dynamic, 1>;

enum class RuKind { zero, definite, singular };

struct Case {
  Ld lambda;
  RuKind ru;
  int warmup;
};

// A random symmetric matrix B Bᵀ (+ shift·I), B n × rank, rounded to Scalar.
template <class Scalar>
MatL random_gram(std::mt19937_64& rng, int n, int rank, Ld shift) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatL B(n, rank);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < rank; ++j) B(i, j) = static_cast<Ld>(0.6 * normal(rng));
  MatL A = B * B.transpose() + shift * MatL::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) A(i, j) = A(j, i) = static_cast<Ld>(static_cast<Scalar>(A(i, j)));
  return A;
}

template <class Dst>
void assign(Dst& dst, const MatL& src) {
  for (int i = 0; i < src.rows(); ++i)
    for (int j = 0; j < src.cols(); ++j)
      dst(i, j) = static_cast<typename Dst::Scalar>(src(i, j));
}

// A random configuration of MimoRcac<Scalar, LZ, LU, LT, NF> and the same problem for the batch
// reference (every number rounded to Scalar first, so both see the same data).
template <class R>
void random_problem(std::mt19937_64& rng, const Case& c, typename R::Config& cfg, rcac_test::MimoBatchProblem& pb) {
  using Scalar = typename R::scalar_type;
  constexpr int LZ = R::n_z, LU = R::n_u, LT = R::n_theta, NF = R::n_filter;
  std::uniform_real_distribution<double> uni(-1.5, 1.5);
  std::normal_distribution<double> normal(0.0, 1.0);
  pb.taps.clear();
  for (int t = 1; t <= NF; ++t) {
    MatL N(LZ, LU);
    for (int i = 0; i < LZ; ++i)
      for (int j = 0; j < LU; ++j) N(i, j) = static_cast<Ld>(static_cast<Scalar>(uni(rng)));
    pb.taps.push_back(N);
    auto tap = cfg.tap(t);
    assign(tap, N);
  }
  pb.p0 = random_gram<Scalar>(rng, LT, LT, 0.5L);
  assign(cfg.p0, pb.p0);
  pb.theta0 = VecL(LT);
  for (int i = 0; i < LT; ++i) {
    pb.theta0(i) = static_cast<Ld>(static_cast<Scalar>(0.4 * normal(rng)));
    cfg.theta0(i) = static_cast<Scalar>(pb.theta0(i));
  }
  pb.rz = random_gram<Scalar>(rng, LZ, LZ, 0.3L);  // not diagonal: the cross weights count
  assign(cfg.rz, pb.rz);
  if (c.ru == RuKind::zero) pb.ru = MatL::Zero(LU, LU);
  if (c.ru == RuKind::definite) pb.ru = random_gram<Scalar>(rng, LU, LU, 0.1L);
  if (c.ru == RuKind::singular) pb.ru = random_gram<Scalar>(rng, LU, LU - 1 > 0 ? LU - 1 : 1, 0);
  assign(cfg.ru, pb.ru);
  pb.lambda = static_cast<Ld>(static_cast<Scalar>(c.lambda));
  cfg.lambda = static_cast<Scalar>(c.lambda);
  pb.warmup = cfg.warmup = c.warmup;
}

// Runs K random steps; returns the largest error of θ_k against the batch minimiser, relative to
// max(1, |θ*|), over all steps.
template <class Scalar, int LZ, int LU, int LT, int NF>
Ld batch_error(std::mt19937_64& rng, const Case& c, int K) {
  using R = rcac::MimoRcac<Scalar, LZ, LU, LT, NF>;
  typename R::Config cfg;
  rcac_test::MimoBatchProblem pb;
  random_problem<R>(rng, c, cfg, pb);
  R rcac;
  REQUIRE_FALSE(rcac.configure(cfg));
  CHECK(rcac.control_rows() == (c.ru != RuKind::zero));
  std::normal_distribution<double> normal(0.0, 1.0);
  rcac_test::MimoLoggedSteps log;
  Ld worst = 0;
  for (int k = 0; k < K; ++k) {
    VecL z(LZ), u(LU);
    MatL phi(LU, LT);
    typename R::ZVector zs;
    typename R::UVector us;
    typename R::Regressor phis;
    for (int i = 0; i < LZ; ++i) zs(i) = static_cast<Scalar>(normal(rng)), z(i) = static_cast<Ld>(zs(i));
    for (int i = 0; i < LU; ++i) us(i) = static_cast<Scalar>(normal(rng)), u(i) = static_cast<Ld>(us(i));
    for (int i = 0; i < LU; ++i)
      for (int j = 0; j < LT; ++j) phis(i, j) = static_cast<Scalar>(normal(rng)), phi(i, j) = static_cast<Ld>(phis(i, j));
    log.z.push_back(z);
    log.phi.push_back(phi);
    log.u_prev.push_back(u);
    const auto res = rcac.step(zs, phis, us);
    REQUIRE(res.status == (k < c.warmup ? rcac::StepStatus::warming_up : rcac::StepStatus::updated));
    const VecL ref = rcac_test::mimo_batch_minimiser(pb, log, k);
    VecL got(LT);
    for (int i = 0; i < LT; ++i) got(i) = static_cast<Ld>(rcac.theta()(i));
    worst = std::max(worst, (got - ref).norm() / std::max<Ld>(1, ref.norm()));
    // u_k = Φ_k θ_k, as returned.
    const VecL u_expect = phi * got;
    for (int i = 0; i < LU; ++i)
      REQUIRE(std::fabs(static_cast<double>(static_cast<Ld>(res.u(i)) - u_expect(i))) <=
              1e-5 * (1 + std::fabs(static_cast<double>(u_expect(i)))));
    // The reported residual is ẑ_k(θ_{k−1}) (recovered from W_z ẑ): check it on the last step.
    if (k == K - 1 && k >= c.warmup) {
      MatL phif = MatL::Zero(LZ, LT);
      VecL uf = VecL::Zero(LZ);
      for (int t = 1; t <= NF; ++t) {
        if (k - t >= 0) phif += pb.taps[static_cast<size_t>(t - 1)] * log.phi[static_cast<size_t>(k - t)];
        uf += pb.taps[static_cast<size_t>(t - 1)] * log.u_prev[static_cast<size_t>(k - t + 1)];
      }
      const VecL prev = rcac_test::mimo_batch_minimiser(pb, log, k - 1);
      const VecL zhat = z + phif * prev - uf;
      for (int i = 0; i < LZ; ++i)
        CHECK(std::fabs(static_cast<double>(static_cast<Ld>(rcac.residual()(i)) - zhat(i))) <
              1e-8 * (1 + std::fabs(static_cast<double>(zhat(i)))));
    }
  }
  return worst;
}

template <class Scalar, int LZ, int LU, int LT, int NF>
void check_cases(std::mt19937_64& rng) {
  const Case cases[] = {{1, RuKind::zero, 0},         {1, RuKind::definite, NF + 1},
                        {1, RuKind::singular, 0},     {0.97L, RuKind::zero, NF + 1},
                        {0.97L, RuKind::definite, 0}, {0.97L, RuKind::singular, NF}};
  for (const Case& c : cases) {
    INFO("lz=" << LZ << " lu=" << LU << " lθ=" << LT << " nf=" << NF << " λ=" << static_cast<double>(c.lambda)
               << " Ru=" << static_cast<int>(c.ru) << " warmup=" << c.warmup);
    const Ld err = batch_error<Scalar, LZ, LU, LT, NF>(rng, c, 100);
    INFO("worst relative error " << static_cast<double>(err));
    CHECK(err < 1e-9L);
  }
}

template <class Scalar, int L>
using Siso = rcac::Rcac<Scalar, L, 2, rcac::Kernel::scalar>;

}  // namespace

TEST_CASE("MIMO recursion equals the batch minimiser of J_k, double", "[mimo][batch]") {
  std::mt19937_64 rng(2024);
  check_cases<double, 2, 2, 4, 1>(rng);
  check_cases<double, 3, 2, 5, 2>(rng);
  check_cases<double, 2, 3, 6, 3>(rng);
  check_cases<double, 3, 3, 9, 2>(rng);
}

TEST_CASE("MIMO float tracks MIMO double on the same data", "[mimo][float]") {
  // Float against the double recursion (itself checked against the batch minimiser above): same
  // configuration and data, rounded to float first. The cost here is well conditioned (λ = 1,
  // R_u ≻ 0, P₀ ⪰ 0.5 I), so the float recursion stays within a few hundred ε_f of the double one;
  // an algebraic error (a wrong factor, a missing λ) would give errors of order 1e−1.
  std::mt19937_64 rng(77);
  using Rf = rcac::MimoRcac<float, 2, 2, 4, 2>;
  using Rd = rcac::MimoRcac<double, 2, 2, 4, 2>;
  for (const Case& c : {Case{1, RuKind::definite, 2}, Case{0.99L, RuKind::zero, 2}}) {
    Rf::Config cf;
    rcac_test::MimoBatchProblem pb;
    random_problem<Rf>(rng, c, cf, pb);
    Rd::Config cd;
    assign(cd.p0, pb.p0);
    cd.theta0 = cf.theta0.cast<double>();
    assign(cd.rz, pb.rz);
    assign(cd.ru, pb.ru);
    cd.lambda = static_cast<double>(cf.lambda);
    cd.filter = cf.filter.cast<double>();
    cd.warmup = cf.warmup;
    Rf f;
    Rd d;
    REQUIRE_FALSE(f.configure(cf));
    REQUIRE_FALSE(d.configure(cd));
    std::normal_distribution<float> normal(0.0f, 1.0f);
    double worst = 0;
    for (int k = 0; k < 400; ++k) {
      Rf::ZVector z(normal(rng), normal(rng));
      Rf::UVector u(normal(rng), normal(rng));
      Rf::Regressor phi;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 4; ++j) phi(i, j) = normal(rng);
      REQUIRE(f.step(z, phi, u).status == d.step(z.cast<double>(), phi.cast<double>(), u.cast<double>()).status);
      worst = std::max(worst, (f.theta().cast<double>() - d.theta()).norm() / std::max(1.0, d.theta().norm()));
    }
    INFO("worst relative float error " << worst);
    CHECK(worst < 2e-5);
  }
}

TEST_CASE("MIMO at l_z = l_u = 1 computes what Rcac computes", "[mimo][siso]") {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const double ru : {0.0, 0.3}) {
    for (const double lambda : {1.0, 0.98}) {
      INFO("R_u=" << ru << " λ=" << lambda);
      Siso<double, 3>::Config cs;
      rcac::MimoRcac<double, 1, 1, 3, 2>::Config cm;
      cs.filter << 0.4, -1.2;
      cm.filter << 0.4, -1.2;
      cs.p0 = cm.p0 = Eigen::Matrix3d::Identity() * 0.7 + Eigen::Matrix3d::Constant(0.1);
      cs.theta0 = cm.theta0 = Eigen::Vector3d(0.1, -0.2, 0.05);
      cs.rz = 2.5;
      cm.rz(0, 0) = 2.5;
      cs.ru = ru;
      cm.ru(0, 0) = ru;
      cs.lambda = cm.lambda = lambda;
      cs.warmup = cm.warmup = 3;
      Siso<double, 3> s;
      rcac::MimoRcac<double, 1, 1, 3, 2> m;
      REQUIRE_FALSE(s.configure(cs));
      REQUIRE_FALSE(m.configure(cm));
      double worst = 0, worst_p = 0, worst_u = 0;
      double u = 0;
      for (int k = 0; k < 300; ++k) {
        const double z = normal(rng);
        const Eigen::RowVector3d phi(normal(rng), normal(rng), normal(rng));
        const auto rs = s.step(z, phi, u);
        const auto rm = m.step(Eigen::Matrix<double, 1, 1>(z), phi, Eigen::Matrix<double, 1, 1>(u));
        REQUIRE(rs.status == rm.status);
        worst = std::max(worst, (s.theta() - m.theta()).norm() / std::max(1.0, s.theta().norm()));
        worst_p = std::max(worst_p, (s.covariance() - m.covariance()).norm() / s.covariance().norm());
        worst_u = std::max(worst_u, std::fabs(rs.u - rm.u(0)) / std::max(1.0, std::fabs(rs.u)));
        if (k > 3) CHECK(std::fabs(s.residual() - m.residual()(0)) <= 1e-11 * (1 + std::fabs(s.residual())));
        u = std::max(-2.0, std::min(2.0, rs.u));
      }
      INFO("θ " << worst << ", P " << worst_p << ", u " << worst_u);
      CHECK(worst < 1e-12);
      CHECK(worst_p < 1e-12);
      CHECK(worst_u < 1e-12);
    }
  }
}

TEMPLATE_TEST_CASE("the MIMO per-step call never allocates", "[mimo][heap]", float, double) {
  using Scalar = TestType;
  Eigen::internal::set_is_malloc_allowed(false);
  CHECK_THROWS([] { Eigen::MatrixXd m(4, 4); m.setZero(); }());  // the switch is live
  Eigen::internal::set_is_malloc_allowed(true);
  using R = rcac::MimoRcac<Scalar, 2, 2, 4, 2>;
  typename R::Config c;
  c.tap(1) << Scalar(1), Scalar(0.2), Scalar(-0.3), Scalar(1);
  c.tap(2) = c.tap(1) * Scalar(0.5);
  c.ru = Scalar(0.1) * R::UVector::Ones().asDiagonal().toDenseMatrix();
  R full, z_only;
  REQUIRE_FALSE(full.configure(c));
  c.ru.setZero();
  c.lambda = Scalar(0.99);
  REQUIRE_FALSE(z_only.configure(c));
  std::mt19937 rng(3);
  std::normal_distribution<Scalar> n01(Scalar(0), Scalar(1));
  int updated = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 200; ++k) {
    typename R::Regressor phi;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 4; ++j) phi(i, j) = n01(rng);
    const typename R::ZVector z(n01(rng), n01(rng));
    const typename R::UVector u(n01(rng), n01(rng));
    updated += full.step(z, phi, u).updated() + z_only.step(z, phi, u).updated();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(updated == 2 * (200 - 2));
}

TEMPLATE_TEST_CASE("MIMO: a non-finite z, Φ or u_prev leaves θ and P bit-identical", "[mimo][nonfinite]", float,
                   double) {
  using Scalar = TestType;
  using R = rcac::MimoRcac<Scalar, 2, 3, 5, 2>;
  typename R::Config c;
  c.tap(2) << Scalar(1), Scalar(0), Scalar(0.5), Scalar(0), Scalar(1), Scalar(-0.5);
  c.ru = Scalar(0.2) * R::UVector::Ones().asDiagonal().toDenseMatrix();
  R r;
  REQUIRE_FALSE(r.configure(c));
  std::mt19937 rng(11);
  std::normal_distribution<Scalar> n01(Scalar(0), Scalar(1));
  const auto draw = [&](typename R::ZVector& z, typename R::Regressor& phi, typename R::UVector& u) {
    for (int i = 0; i < 2; ++i) z(i) = n01(rng);
    for (int i = 0; i < 3; ++i) u(i) = n01(rng);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 5; ++j) phi(i, j) = n01(rng);
  };
  typename R::ZVector z;
  typename R::Regressor phi;
  typename R::UVector u;
  for (int k = 0; k < 20; ++k) {
    draw(z, phi, u);
    r.step(z, phi, u);
  }
  const Scalar bad[] = {std::numeric_limits<Scalar>::quiet_NaN(), std::numeric_limits<Scalar>::infinity(),
                        -std::numeric_limits<Scalar>::infinity()};
  const int n_entries = 2 + 15 + 3;
  for (int entry = 0; entry < n_entries; ++entry) {
    for (const Scalar b : bad) {
      R copy = r;
      draw(z, phi, u);
      int row_bad = -1;
      if (entry < 2) z(entry) = b;
      else if (entry < 17) phi((entry - 2) / 5, (entry - 2) % 5) = b, row_bad = (entry - 2) / 5;
      else u(entry - 17) = b;
      const auto theta = copy.theta();
      const auto P = copy.covariance();
      const auto res = copy.step(z, phi, u);
      INFO("entry " << entry);
      CHECK(res.status == rcac::StepStatus::non_finite_input);
      CHECK(bit_identical(copy.theta(), theta));
      CHECK(bit_identical(copy.covariance(), P));
      CHECK(copy.samples() == 0);  // the history restarts: the next update waits for a warm-up
      for (int i = 0; i < 3; ++i) {
        if (i == row_bad) CHECK(res.u(i) == Approx(0.0).margin(0));
        else CHECK(static_cast<double>(res.u(i)) == Approx(static_cast<double>(phi.row(i).dot(theta))));
      }
      // The next two finite steps warm up again, the third updates.
      for (int k = 0; k < 3; ++k) {
        draw(z, phi, u);
        CHECK(copy.step(z, phi, u).status == (k < 2 ? rcac::StepStatus::warming_up : rcac::StepStatus::updated));
      }
    }
  }
}

TEST_CASE("MIMO: the numerical guard rejects an overflowing P and leaves θ and P bit-identical", "[mimo][guard]") {
  // λ < 1 and no excitation: P_k = P_{k−1}/λ grows until float overflows; those updates are rejected.
  using R = rcac::MimoRcac<float, 2, 2, 4, 1>;
  R::Config c;
  c.tap(1) = R::Config::Tap::Identity();
  c.ru = 0.1f * R::Config::Tap::Identity();
  c.lambda = 0.95f;
  c.warmup = 0;
  R r;
  REQUIRE_FALSE(r.configure(c));
  const R::Regressor zero = R::Regressor::Zero();
  long guarded = 0;
  for (int k = 0; k < 5000; ++k) {
    const auto theta = r.theta();
    const auto P = r.covariance();
    const auto res = r.step(R::ZVector(0.5f, -0.2f), zero, R::UVector::Zero());
    if (res.status == rcac::StepStatus::numerical_guard) {
      ++guarded;
      CHECK(bit_identical(r.theta(), theta));
      CHECK(bit_identical(r.covariance(), P));
    } else {
      REQUIRE(res.status == rcac::StepStatus::updated);
    }
  }
  CHECK(guarded > 0);
  CHECK(rcac::all_finite(r.covariance()));
  CHECK(r.covariance().diagonal().minCoeff() > 0.0f);
}

TEST_CASE("MIMO: invalid hyperparameters are rejected with the parameter's name", "[mimo][config]") {
  using R = rcac::MimoRcac<double, 2, 2, 3, 2>;
  R::Config good;
  good.tap(1) << 1, 0, 0, 1;
  good.ru = 0.1 * Eigen::Matrix2d::Identity();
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
  const auto with = [&](const char* what, auto&& edit, const char* param, rcac::ErrorCode code) {
    R::Config c = good;
    edit(c);
    bad.push_back({what, c, param, code});
  };
  using E = rcac::ErrorCode;
  with("P0 NaN", [&](R::Config& c) { c.p0(0, 1) = nan; }, "p0", E::non_finite);
  with("P0 not symmetric", [](R::Config& c) { c.p0(0, 1) = 0.5; }, "p0", E::not_positive_definite);
  with("P0 indefinite", [](R::Config& c) { c.p0(2, 2) = -1; }, "p0", E::not_positive_definite);
  with("theta0 inf", [&](R::Config& c) { c.theta0(1) = inf; }, "theta0", E::non_finite);
  with("R_z NaN", [&](R::Config& c) { c.rz(1, 1) = nan; }, "rz", E::non_finite);
  with("R_z not symmetric", [](R::Config& c) { c.rz(0, 1) = 0.3; }, "rz", E::not_positive_definite);
  with("R_z indefinite", [](R::Config& c) { c.rz << 1, 2, 2, 1; }, "rz", E::not_positive_definite);
  with("R_z singular", [](R::Config& c) { c.rz << 1, 1, 1, 1; }, "rz", E::not_positive_definite);
  with("R_z zero", [](R::Config& c) { c.rz.setZero(); }, "rz", E::not_positive_definite);
  with("R_u inf", [&](R::Config& c) { c.ru(0, 0) = inf; }, "ru", E::non_finite);
  with("R_u not symmetric", [](R::Config& c) { c.ru(1, 0) = 0.05; }, "ru", E::not_positive_definite);
  with("R_u indefinite", [](R::Config& c) { c.ru << 1, 0, 0, -0.1; }, "ru", E::not_positive_definite);
  with("R_u indefinite, zero diagonal", [](R::Config& c) { c.ru << 0, 1, 1, 0; }, "ru", E::not_positive_definite);
  with("lambda 0", [](R::Config& c) { c.lambda = 0; }, "lambda", E::out_of_range);
  with("lambda > 1", [](R::Config& c) { c.lambda = 1.01; }, "lambda", E::out_of_range);
  with("lambda NaN", [&](R::Config& c) { c.lambda = nan; }, "lambda", E::non_finite);
  with("filter zero", [](R::Config& c) { c.filter.setZero(); }, "filter", E::all_zero);
  with("filter NaN", [&](R::Config& c) { c.filter(1, 3) = nan; }, "filter", E::non_finite);
  with("warmup negative", [](R::Config& c) { c.warmup = -1; }, "warmup", E::negative);
  for (const Bad& b : bad) {
    INFO(b.what);
    R copy = r;
    const auto err = copy.configure(b.cfg);
    CHECK(err.code == b.code);
    CHECK(std::string(err.parameter) == b.parameter);
    CHECK(std::string(err.message).size() > 0);
    // The previous configuration is kept.
    CHECK(copy.config().ru == good.ru);
    CHECK(copy.configured());
  }
  // Semi-definite R_u (rank 1) and zero R_u are accepted.
  R::Config c = good;
  c.ru << 1, 1, 1, 1;
  CHECK_FALSE(r.configure(c));
  CHECK(r.control_rows());
  c.ru.setZero();
  CHECK_FALSE(r.configure(c));
  CHECK_FALSE(r.control_rows());
}

TEST_CASE("MIMO: reset restores θ0 and P0, freeze keeps u = Φθ without adapting", "[mimo]") {
  using R = rcac::MimoRcac<double, 2, 2, 4, 1>;
  R::Config c;
  c.tap(1) << 1, 0.3, 0, -1;
  c.theta0 << 0.1, 0.2, 0.3, 0.4;
  c.warmup = 0;
  R r;
  REQUIRE_FALSE(r.configure(c));
  std::mt19937 rng(1);
  std::normal_distribution<double> n01(0.0, 1.0);
  R::Regressor phi;
  const auto draw = [&] {
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 4; ++j) phi(i, j) = n01(rng);
  };
  for (int k = 0; k < 10; ++k) {
    draw();
    REQUIRE(r.step(R::ZVector(n01(rng), n01(rng)), phi, R::UVector(n01(rng), n01(rng))).updated());
  }
  r.freeze();
  const R::Vector theta = r.theta();
  const R::Matrix P = r.covariance();
  draw();
  const auto res = r.step(R::ZVector(1, 1), phi, R::UVector(0, 0));
  CHECK(res.status == rcac::StepStatus::frozen);
  CHECK(bit_identical(r.theta(), theta));
  CHECK(bit_identical(r.covariance(), P));
  CHECK((res.u - phi * theta).norm() < 1e-14);
  r.freeze(false);
  r.reset();
  CHECK(r.theta() == c.theta0);
  CHECK(r.covariance() == c.p0);
  CHECK(r.samples() == 0);
  // adjust() commits only healthy states.
  CHECK_FALSE(r.adjust([](R::Vector& t, R::Matrix&) { t(0) = std::numeric_limits<double>::infinity(); }));
  CHECK(r.theta() == c.theta0);
  CHECK(r.adjust([](R::Vector& t, R::Matrix& Pm) { t *= 2; Pm *= 0.5; }));
  CHECK(r.theta() == 2 * c.theta0);
  // Not configured: u = 0.
  R fresh;
  CHECK(fresh.step(R::ZVector(1, 1), phi, R::UVector(0, 0)).status == rcac::StepStatus::not_configured);
}
