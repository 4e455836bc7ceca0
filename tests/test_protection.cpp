// Drift protections (docs/algorithm.md §6.4): each checked for what it promises on plain Eigen objects (leak factor,
// projection inside/idempotent/interior-preserving/nearest, covariance bound enforced with P kept SPD),
// then composed with the updater through Protected<>.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "rcac/core/gain_compression.hpp"
#include "rcac/core/params_schema.hpp"
#include "rcac/core/protection.hpp"
#include "rcac/core/regressor.hpp"
#include "rcac/core/updater.hpp"

using namespace rcac;

namespace {

template <class S>
bool same_value(S a, S b) {
  return !(a < b) && !(b < a);
}
template <class A, class B>
bool same_matrix(const A& a, const B& b) {
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (!same_value(a(i, j), b(i, j))) return false;
  return true;
}

template <class S, int N>
Eigen::Matrix<S, N, 1> random_vector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::Matrix<S, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = static_cast<S>(u(rng));
  return v;
}

template <class S, int N>
Eigen::Matrix<S, N, N> random_spd(std::mt19937& rng, double scale) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix<double, N, N> a;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) a(i, j) = g(rng);
  Eigen::Matrix<double, N, N> p = scale * (a * a.transpose() + 0.1 * Eigen::Matrix<double, N, N>::Identity());
  for (int i = 0; i < N; ++i)
    for (int j = i + 1; j < N; ++j) p(i, j) = p(j, i);  // exactly symmetric, as the updater keeps P
  return p.template cast<S>();
}

template <class M>
bool symmetric_positive_definite(const M& p) {
  if (!same_matrix(p, p.transpose())) return false;
  const Eigen::Matrix<double, M::RowsAtCompileTime, M::ColsAtCompileTime> pd = p.template cast<double>();
  Eigen::SelfAdjointEigenSolver<decltype(pd)> es(pd);
  return es.eigenvalues().minCoeff() > 0.0;
}

template <class S>
double eps() {
  return static_cast<double>(std::numeric_limits<S>::epsilon());
}

}  // namespace

TEMPLATE_TEST_CASE("leakage pulls theta toward theta0 by the factor 1 - sigma", "[protection]", float,
                   double) {
  using S = TestType;
  using V = Eigen::Matrix<S, 3, 1>;
  using M = Eigen::Matrix<S, 3, 3>;
  Leakage<S> leak;
  REQUIRE(leak.configure({S(0.1)}).ok());
  const V theta0(S(0.5), S(-1), S(2));
  V theta(S(1.5), S(3), S(-2));
  M P = M::Identity() * S(2);
  const M p0 = M::Identity();
  const V before = theta;
  leak(theta, P, theta0, p0, S(123));
  for (int i = 0; i < 3; ++i) {
    const double expect = static_cast<double>(theta0(i)) + 0.9 * static_cast<double>(before(i) - theta0(i));
    CHECK(static_cast<double>(theta(i)) == Approx(expect).epsilon(8 * eps<S>()));
  }
  CHECK(same_matrix(P, M(M::Identity() * S(2))));  // P is not its business
  // Repeated: (1 − σ)^n, independent of z.
  for (int n = 1; n < 50; ++n) leak(theta, P, theta0, p0, S(0));
  const double shrink = std::pow(0.9, 50.0);
  for (int i = 0; i < 3; ++i) {
    const double expect =
        static_cast<double>(theta0(i)) + shrink * static_cast<double>(before(i) - theta0(i));
    CHECK(static_cast<double>(theta(i)) == Approx(expect).epsilon(1e-4).margin(1e-5));
  }
  // θ₀ is a fixed point.
  V at0 = theta0;
  leak(at0, P, theta0, p0, S(5));
  CHECK(same_matrix(at0, theta0));

  for (S bad : {S(0), S(-0.1), S(1.5), std::numeric_limits<S>::quiet_NaN()}) {
    const auto err = leak.configure({bad});
    CHECK(err);
    CHECK(std::strcmp(err.parameter, "sigma") == 0);
  }
  CHECK(leak.configure({S(1)}).ok());  // σ = 1: back to θ₀ at every update
}

TEMPLATE_TEST_CASE("e-modification leaks in proportion to |z|, capped at theta0", "[protection]", float,
                   double) {
  using S = TestType;
  using V = Eigen::Matrix<S, 2, 1>;
  using M = Eigen::Matrix<S, 2, 2>;
  EModification<S> em;
  REQUIRE(em.configure({S(0.2)}).ok());
  const V theta0(S(1), S(-1));
  const M p0 = M::Identity();
  M P = p0;
  for (double z : {0.0, 0.5, -0.5, 2.0, -4.0}) {
    V theta(S(3), S(1));
    em(theta, P, theta0, p0, static_cast<S>(z));
    const double f = 0.2 * std::abs(z);
    CAPTURE(z);
    CHECK(static_cast<double>(theta(0)) == Approx(1.0 + (1.0 - f) * 2.0).epsilon(8 * eps<S>()));
    CHECK(static_cast<double>(theta(1)) == Approx(-1.0 + (1.0 - f) * 2.0).epsilon(8 * eps<S>()).margin(1e-6));
  }
  V theta(S(3), S(1));
  em(theta, P, theta0, p0, S(0));
  CHECK(same_matrix(theta, V(S(3), S(1))));  // no error, no leak
  em(theta, P, theta0, p0, S(1e6));
  CHECK(same_matrix(theta, theta0));  // capped: lands on θ₀, never beyond
  theta = V(S(3), S(1));
  em(theta, P, theta0, p0, std::numeric_limits<S>::quiet_NaN());
  CHECK_FALSE(all_finite(theta));  // propagated, so adjust() rejects it
  CHECK(std::strcmp(em.configure({S(0)}).parameter, "sigma") == 0);
  CHECK(em.configure({std::numeric_limits<S>::infinity()}).code == ErrorCode::non_finite);
}

TEMPLATE_TEST_CASE("box projection lands inside, is idempotent, nearest, and leaves interior points alone",
                   "[protection]", float, double) {
  using S = TestType;
  constexpr int N = 4;
  using V = Eigen::Matrix<S, N, 1>;
  using M = Eigen::Matrix<S, N, N>;
  const S inf = std::numeric_limits<S>::infinity();
  BoxProjection<S, N> box;
  typename BoxProjection<S, N>::Params bp;
  bp.lower = V(S(-1), S(0), S(-0.5), -inf);
  bp.upper = V(S(1), S(2), S(-0.25), S(0.1));
  REQUIRE(box.configure(bp).ok());
  std::mt19937 rng(3);
  M P = M::Identity();
  const V theta0 = V::Zero();
  int moved = 0, interior = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const V theta_in = random_vector<S, N>(rng, trial % 2 ? 3.0 : 1.0);
    V theta = theta_in;
    box(theta, P, theta0, P, S(0));
    CHECK(box.contains(theta));
    V again = theta;
    box(again, P, theta0, P, S(0));
    CHECK(same_matrix(again, theta));
    if (box.contains(theta_in)) {
      ++interior;
      CHECK(same_matrix(theta, theta_in));
    } else {
      ++moved;
    }
    // Nearest point: no point of the box is closer to θ_in (checked against random box points).
    for (int j = 0; j < 5; ++j) {
      V y = random_vector<S, N>(rng, 3.0);
      box(y, P, theta0, P, S(0));  // some point of the box
      CHECK(static_cast<double>((theta - theta_in).norm()) <=
            static_cast<double>((y - theta_in).norm()) * (1 + 1e-6) + 1e-6);
    }
  }
  CHECK(moved > 100);
  CHECK(interior > 10);
  // The unbounded side stays unbounded.
  V far(S(0), S(1), S(-0.3), S(-1e30));
  box(far, P, theta0, P, S(0));
  CHECK(same_value(far(3), S(-1e30)));

  // Validation.
  auto bad = bp;
  bad.upper(1) = S(-1);
  auto err = box.configure(bad);
  CHECK(err.code == ErrorCode::inconsistent);
  CHECK(std::strcmp(err.parameter, "upper") == 0);
  bad = bp;
  bad.lower(2) = std::numeric_limits<S>::quiet_NaN();
  CHECK(std::strcmp(box.configure(bad).parameter, "lower") == 0);
  bad = bp;
  bad.upper(0) = -inf;
  CHECK(box.configure(bad).code == ErrorCode::out_of_range);
  CHECK(same_matrix(box.params().upper, bp.upper));  // unchanged by the rejections
  // Default: the whole space.
  BoxProjection<S, N> whole;
  V t = random_vector<S, N>(rng, 1e6);
  const V t0 = t;
  whole(t, P, theta0, P, S(0));
  CHECK(same_matrix(t, t0));
}

TEMPLATE_TEST_CASE("ellipsoid projection lands on the boundary, is idempotent, nearest in the W-norm",
                   "[protection]", float, double) {
  using S = TestType;
  constexpr int N = 3;
  using V = Eigen::Matrix<S, N, 1>;
  using M = Eigen::Matrix<S, N, N>;
  EllipsoidProjection<S, N> ell;
  typename EllipsoidProjection<S, N>::Params ep;
  ep.center = V(S(0.5), S(-0.2), S(1));
  ep.weights = V(S(1), S(4), S(0.25));
  ep.radius = S(0.8);
  REQUIRE(ell.configure(ep).ok());
  const double r2 = 0.64;
  std::mt19937 rng(11);
  M P = M::Identity();
  const V theta0 = ep.center;
  auto wnorm = [&](const V& v) {
    return std::sqrt(static_cast<double>((v.array().square() * ep.weights.array()).sum()));
  };
  int moved = 0, interior = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const V theta_in = ep.center + random_vector<S, N>(rng, 2.0);
    // Independent level: (θ − c)ᵀ W (θ − c) with W as a full matrix.
    const Eigen::Matrix<double, N, 1> d_in = (theta_in - ep.center).template cast<double>();
    const double level_in = d_in.dot(ep.weights.template cast<double>().asDiagonal() * d_in);
    V theta = theta_in;
    ell(theta, P, theta0, P, S(0));
    const Eigen::Matrix<double, N, 1> d = (theta - ep.center).template cast<double>();
    const double level = d.dot(ep.weights.template cast<double>().asDiagonal() * d);
    CAPTURE(trial, level_in, level);
    CHECK(level <= r2);
    CHECK(ell.contains(theta));
    V again = theta;
    ell(again, P, theta0, P, S(0));
    CHECK(same_matrix(again, theta));
    if (level_in <= r2 * (1 - 1e-5)) {
      ++interior;
      CHECK(same_matrix(theta, theta_in));
    } else if (level_in > r2 * (1 + 1e-5)) {
      ++moved;
      CHECK(level == Approx(r2).epsilon(64 * eps<S>()));  // on the boundary
      // Radial: θ − c is a positive multiple of θ_in − c.
      CHECK(d.normalized().dot(d_in.normalized()) == Approx(1.0).epsilon(1e-5));
      // Nearest in the W-norm among random points of the ellipsoid.
      for (int j = 0; j < 5; ++j) {
        V y = ep.center + random_vector<S, N>(rng, 2.0);
        ell(y, P, theta0, P, S(0));
        CHECK(wnorm(theta - theta_in) <= wnorm(y - theta_in) * (1 + 1e-5) + 1e-6);
      }
    }
  }
  CHECK(moved > 100);
  CHECK(interior > 10);

  auto bad = ep;
  bad.weights(1) = S(0);
  auto err = ell.configure(bad);
  CHECK(err.code == ErrorCode::not_positive);
  CHECK(std::strcmp(err.parameter, "weights") == 0);
  bad = ep;
  bad.radius = S(-1);
  CHECK(std::strcmp(ell.configure(bad).parameter, "radius") == 0);
  bad = ep;
  bad.center(0) = std::numeric_limits<S>::infinity();
  CHECK(ell.configure(bad).code == ErrorCode::non_finite);
  CHECK(same_value(ell.params().radius, S(0.8)));
  // Default: unconstrained.
  EllipsoidProjection<S, N> whole;
  V t = random_vector<S, N>(rng, 1e6);
  const V t0 = t;
  whole(t, P, theta0, P, S(0));
  CHECK(same_matrix(t, t0));
}

TEMPLATE_TEST_CASE("covariance bound enforces the bound and keeps P symmetric positive definite",
                   "[protection]", float, double) {
  using S = TestType;
  constexpr int N = 3;
  using V = Eigen::Matrix<S, N, 1>;
  using M = Eigen::Matrix<S, N, N>;
  std::mt19937 rng(5);
  V theta = V::Zero();
  const V theta0 = V::Zero();
  const M p0 = M::Identity() * S(0.5);  // trace 1.5

  SECTION("rescale on the trace keeps P's shape") {
    CovarianceBound<S> cb;
    REQUIRE(cb.configure({S(10), S(0), CovarianceMeasure::trace, CovarianceAction::rescale}).ok());
    for (int trial = 0; trial < 200; ++trial) {
      const M P_in = random_spd<S, N>(rng, 5.0);
      M P = P_in;
      cb(theta, P, theta0, p0, S(0));
      const double tr_in = static_cast<double>(P_in.trace());
      CAPTURE(tr_in);
      CHECK(static_cast<double>(P.trace()) <= 10.0 * (1 + 8 * eps<S>()));
      CHECK(symmetric_positive_definite(P));
      if (tr_in > 10.0) {
        CHECK(static_cast<double>(P.trace()) == Approx(10.0).epsilon(16 * eps<S>()));
        CHECK((P.template cast<double>() - (10.0 / tr_in) * P_in.template cast<double>()).norm() <=
              1e-5 * P_in.template cast<double>().norm());
      } else {
        CHECK(same_matrix(P, P_in));  // within bounds: untouched
      }
    }
  }
  SECTION("reset to P0 when the trace exceeds the bound") {
    CovarianceBound<S> cb;
    REQUIRE(cb.configure({S(10), S(0), CovarianceMeasure::trace, CovarianceAction::reset}).ok());
    M P = M::Identity() * S(4);  // trace 12
    cb(theta, P, theta0, p0, S(0));
    CHECK(same_matrix(P, p0));
    // A P0 that itself exceeds the bound is rescaled, so the bound still holds.
    const M big_p0 = M::Identity() * S(5);
    P = M::Identity() * S(4);
    cb(theta, P, theta0, big_p0, S(0));
    CHECK(static_cast<double>(P.trace()) == Approx(10.0).epsilon(16 * eps<S>()));
  }
  SECTION("bound on the largest diagonal entry") {
    CovarianceBound<S> cb;
    REQUIRE(cb.configure({S(2), S(0), CovarianceMeasure::max_diagonal, CovarianceAction::rescale}).ok());
    for (int trial = 0; trial < 200; ++trial) {
      M P = random_spd<S, N>(rng, 2.0);
      cb(theta, P, theta0, p0, S(0));
      CHECK(static_cast<double>(P.diagonal().maxCoeff()) <= 2.0 * (1 + 8 * eps<S>()));
      CHECK(symmetric_positive_definite(P));
    }
  }
  SECTION("floor lifts every eigenvalue to restore the trace") {
    CovarianceBound<S> cb;
    REQUIRE(cb.configure({std::numeric_limits<S>::infinity(), S(3), CovarianceMeasure::trace,
                          CovarianceAction::rescale})
                .ok());
    for (int trial = 0; trial < 200; ++trial) {
      const M P_in = random_spd<S, N>(rng, 0.05);
      M P = P_in;
      cb(theta, P, theta0, p0, S(0));
      const double tr_in = static_cast<double>(P_in.trace());
      CHECK(symmetric_positive_definite(P));
      if (tr_in < 3.0) {
        CHECK(static_cast<double>(P.trace()) == Approx(3.0).epsilon(16 * eps<S>()));
        // P + δI: eigenvalues shift by δ = (3 − tr)/3, eigenvectors unchanged.
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> a(P_in.template cast<double>()),
            b(P.template cast<double>());
        const double delta = (3.0 - tr_in) / 3.0;
        CHECK((b.eigenvalues().array() - a.eigenvalues().array() - delta).abs().maxCoeff() < 1e-5);
      }
    }
  }
  SECTION("validation") {
    CovarianceBound<S> cb;
    const S nan = std::numeric_limits<S>::quiet_NaN();
    auto err = cb.configure({S(0), S(0), CovarianceMeasure::trace, CovarianceAction::rescale});
    CHECK(err.code == ErrorCode::not_positive);
    CHECK(std::strcmp(err.parameter, "max") == 0);
    err = cb.configure({nan, S(0), CovarianceMeasure::trace, CovarianceAction::rescale});
    CHECK(err.code == ErrorCode::non_finite);
    err = cb.configure({S(1), S(-1), CovarianceMeasure::trace, CovarianceAction::rescale});
    CHECK(err.code == ErrorCode::negative);
    CHECK(std::strcmp(err.parameter, "min") == 0);
    err = cb.configure({S(1), S(2), CovarianceMeasure::trace, CovarianceAction::rescale});
    CHECK(err.code == ErrorCode::inconsistent);
    CHECK(std::strcmp(err.parameter, "min") == 0);
    err = cb.configure({S(1), S(0), static_cast<CovarianceMeasure>(7), CovarianceAction::rescale});
    CHECK(std::strcmp(err.parameter, "measure") == 0);
    // Default: no bound at all.
    M P = random_spd<S, N>(rng, 1e6);
    const M P_in = P;
    cb(theta, P, theta0, p0, S(0));
    CHECK(same_matrix(P, P_in));
  }
}

// ---------------------------------------------------------------------------------------------
// Protected<>: the protections applied through the updater.

namespace {

// A first-order plant y⁺ = a·y + b·u under an adaptive PI loop (z = r − y, so N < 0), as in the rate loop.
template <class Updater>
struct Loop {
  using S = typename Updater::Vector::Scalar;
  PidRegressor<S, RegressorKind::PI> reg;
  double y = 0, u = 0;

  template <class Observe>
  void run(Updater& rcac, int steps, double r, Observe&& observe) {
    for (int k = 0; k < steps; ++k) {
      const S z = static_cast<S>(r - y);
      const auto phi = reg.step(z);
      const auto res = rcac.step(z, phi, static_cast<S>(u));
      observe(res, phi);
      u = static_cast<double>(res.u);
      y = 0.95 * y + 0.05 * u;
    }
  }
};

template <class S>
typename Rcac<S, 2, 2>::Config loop_config() {
  typename Rcac<S, 2, 2>::Config cfg;
  cfg.set_p0(S(1));
  cfg.filter << S(0), S(-1);  // flown convention: φ_k holds z_k, so N₁ = 0, N₂ = N
  return cfg;
}

// Records the order in which protections run; never changes the state.
struct Recorder {
  std::vector<int>* log;
  int id;
  template <class Vec, class Mat>
  void operator()(Vec&, Mat&, const Vec&, const Mat&, typename Vec::Scalar) const {
    log->push_back(id);
  }
};

// A faulty protection: poisons θ. adjust() must refuse it.
struct Poison {
  template <class Vec, class Mat>
  void operator()(Vec& theta, Mat&, const Vec&, const Mat&, typename Vec::Scalar) const {
    theta(0) = std::numeric_limits<typename Vec::Scalar>::quiet_NaN();
  }
};

}  // namespace

TEMPLATE_TEST_CASE("Protected: a box keeps theta inside where the unprotected updater leaves it",
                   "[protection]", float, double) {
  using S = TestType;
  using R = Rcac<S, 2, 2>;
  using V = Eigen::Matrix<S, 2, 1>;
  const auto cfg = loop_config<S>();

  R plain;
  REQUIRE(plain.configure(cfg).ok());
  Loop<R> free_loop;
  double plain_max = 0;
  free_loop.run(plain, 2000, 1.0, [&](const StepResult<S>&, const auto&) {
    plain_max = std::max(plain_max, static_cast<double>(plain.theta().cwiseAbs().maxCoeff()));
  });
  const double bound = 0.3 * plain_max;  // a box the unprotected gains leave
  REQUIRE(bound > 0);

  BoxProjection<S, 2> box;
  typename BoxProjection<S, 2>::Params bp;
  bp.lower = V::Constant(static_cast<S>(-bound));
  bp.upper = V::Constant(static_cast<S>(bound));
  REQUIRE(box.configure(bp).ok());
  Protected<R, BoxProjection<S, 2>> prot(box);
  REQUIRE(prot.configure(cfg).ok());
  Loop<Protected<R, BoxProjection<S, 2>>> loop;
  int updated = 0;
  loop.run(prot, 2000, 1.0, [&](const StepResult<S>& res, const auto& phi) {
    CHECK(prot.template protection<0>().contains(prot.theta()));
    if (res.status == StepStatus::updated) ++updated;
    // The control returned is the one of the protected gains.
    CHECK(static_cast<double>(res.u) ==
          Approx(static_cast<double>(phi.dot(prot.theta().transpose()))).margin(1e-6));
  });
  CHECK(updated > 1900);
  CHECK(prot.rejected() == 0);
  // It is the box that is active, not a quiet loop: some gain sits on its bound.
  CHECK(static_cast<double>(prot.theta().cwiseAbs().maxCoeff()) == Approx(bound).epsilon(1e-6));
  CHECK(symmetric_positive_definite(prot.covariance()));
}

TEMPLATE_TEST_CASE("Protected: a covariance bound stops wind-up under forgetting without excitation",
                   "[protection]", float, double) {
  using S = TestType;
  using R = Rcac<S, 2, 2>;
  auto cfg = loop_config<S>();
  cfg.lambda = S(0.98);
  // φ constant: after the first steps it carries no new information, and P grows by 1/λ along the
  // unexcited direction.
  const Eigen::Matrix<S, 1, 2> phi(S(1), S(0));

  R plain;
  REQUIRE(plain.configure(cfg).ok());
  for (int k = 0; k < 400; ++k) (void)plain.step(S(0.01), phi, S(0));
  CHECK(static_cast<double>(plain.covariance().trace()) > 100.0);

  CovarianceBound<S> cb;
  REQUIRE(cb.configure({S(5), S(0), CovarianceMeasure::trace, CovarianceAction::rescale}).ok());
  Protected<R, CovarianceBound<S>> prot(cb);
  REQUIRE(prot.configure(cfg).ok());
  for (int k = 0; k < 400; ++k) {
    (void)prot.step(S(0.01), phi, S(0));
    CAPTURE(k);
    CHECK(static_cast<double>(prot.covariance().trace()) <= 5.0 * (1 + 1e-5));
    CHECK(symmetric_positive_definite(prot.covariance()));
  }
  CHECK(static_cast<double>(prot.covariance().trace()) == Approx(5.0).epsilon(1e-5));
}

TEST_CASE("Protected: protections run in order, only on steps that updated", "[protection]") {
  using R = Rcac<double, 2, 2>;
  std::vector<int> log;
  Protected<R, Recorder, Recorder> prot(Recorder{&log, 1}, Recorder{&log, 2});
  REQUIRE(prot.configure(loop_config<double>()).ok());
  const Eigen::RowVector2d phi(0.3, -0.1);
  std::vector<StepStatus> seen;
  auto step = [&](double z) {
    log.clear();
    const auto res = prot.step(z, phi, 0.0);
    seen.push_back(res.status);
    return res;
  };
  // Warm-up (n_f = 2 steps): not updated, nothing applied.
  CHECK(step(0.1).status == StepStatus::warming_up);
  CHECK(log.empty());
  CHECK(step(0.1).status == StepStatus::warming_up);
  CHECK(log.empty());
  CHECK(step(0.1).status == StepStatus::updated);
  CHECK(log == std::vector<int>{1, 2});
  prot.freeze();
  CHECK(step(0.1).status == StepStatus::frozen);
  CHECK(log.empty());
  prot.freeze(false);
  CHECK(step(std::numeric_limits<double>::quiet_NaN()).status == StepStatus::non_finite_input);
  CHECK(log.empty());
  // Forwarded accessors agree with the wrapped updater.
  CHECK(prot.theta() == prot.updater().theta());
  CHECK(prot.covariance() == prot.updater().covariance());
  CHECK(prot.configured());
}

TEST_CASE("Protected: a faulty protection is refused by adjust and the others still apply", "[protection]") {
  using R = Rcac<double, 2, 2>;
  Leakage<double> leak;
  REQUIRE(leak.configure({0.5}).ok());
  Protected<R, Poison, Leakage<double>> prot(Poison{}, leak);
  R twin;  // the updater alone, with the leak applied by hand
  const auto cfg = loop_config<double>();
  REQUIRE(prot.configure(cfg).ok());
  REQUIRE(twin.configure(cfg).ok());
  const Eigen::RowVector2d phi(0.3, -0.1);
  for (int k = 0; k < 20; ++k) {
    const double z = std::sin(0.7 * k);
    const auto a = prot.step(z, phi, 0.1);
    const auto b = twin.step(z, phi, 0.1);
    REQUIRE(a.status == b.status);
    if (b.status == StepStatus::updated) {
      REQUIRE(twin.adjust([&](R::Vector& th, R::Matrix& P) { leak(th, P, cfg.theta0, cfg.p0, z); }));
    }
    CAPTURE(k);
    CHECK(all_finite(prot.theta()));
    CHECK((prot.theta() - twin.theta()).norm() <= 1e-12);
  }
  CHECK(prot.rejected() == 18);  // every updating step (20 minus the 2 warm-up steps)
}

// ---------------------------------------------------------------------------------------------
// Gain compression (core/gain_compression.hpp): checked against the filters' closed forms.

namespace {

using GC3 = GainCompression<double, 3>;

// |H(e^{jωT})| of the high-pass h_k = α h_{k−1} + α (u_k − u_{k−1}): α (1 − z⁻¹) / (1 − α z⁻¹).
double highpass_magnitude(double alpha, double f, double dt) {
  const std::complex<double> zi = std::polar(1.0, -2.0 * M_PI * f * dt);
  return std::abs(alpha * (1.0 - zi) / (1.0 - alpha * zi));
}

// Drives axis 0 with A sin(2π f t) (axes 1, 2 constant) for n steps; returns the means of y and k
// over the last `tail` steps.
std::pair<double, double> drive_sine(GC3& gc, double A, double f, int n, int tail) {
  const double dt = gc.params().dt;
  double ysum = 0.0, ksum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = i * dt;
    gc.update(GC3::Vec(A * std::sin(2.0 * M_PI * f * t), 0.2, -0.1));
    if (i >= n - tail) {
      ysum += gc.power()[0];
      ksum += gc.gains()[0];
    }
  }
  return {ysum / tail, ksum / tail};
}

}  // namespace

TEST_CASE("GainCompression: PX4's defaults and the filters' coefficients", "[gain_compression]") {
  GC3 gc;
  GainCompressionParams<double> p;
  CHECK(same_value(p.gain_min, 0.3));
  CHECK(same_value(p.highpass_hz, 10.0));
  CHECK(same_value(p.lowpass_hz, 5.0));
  CHECK(same_value(p.damping_gain, 200.0));
  CHECK(same_value(p.leakage, 0.1));
  p.dt = 1.0 / 800.0;
  REQUIRE(gc.configure(p).ok());
  const double fs = 800.0;
  CHECK(gc.highpass_alpha() == Approx(fs / (fs + 2.0 * M_PI * 10.0)).epsilon(1e-14));
  CHECK(gc.lowpass_gain() == Approx(p.dt / (p.dt + 1.0 / (2.0 * M_PI * 5.0))).epsilon(1e-14));
  CHECK(same_matrix(gc.gains(), GC3::Vec::Ones()));
}

TEST_CASE("GainCompression: a constant output leaves k at 1; after an oscillation k returns with rate L",
          "[gain_compression]") {
  GainCompressionParams<double> p;
  p.dt = 1.0 / 400.0;
  GC3 gc;
  REQUIRE(gc.configure(p).ok());
  // A constant (non-zero) level from the first sample: the seed makes it no step, k stays 1.
  for (int i = 0; i < 400; ++i) gc.update(GC3::Vec(0.4, 0.2, -0.1));
  CHECK(same_matrix(gc.gains(), GC3::Vec::Ones()));
  CHECK(same_matrix(gc.power(), GC3::Vec::Zero()));
  // A 30 Hz oscillation pulls k down to k_min.
  drive_sine(gc, 0.3, 30.0, 4000, 1);
  const double k_low = gc.gains()[0];
  CHECK(k_low < 0.35);
  CHECK(k_low >= p.gain_min);
  // Then constant: once y has decayed (a 5 s, 150 low-pass time constants of 1/(2π 5 Hz) = 32 ms), the
  // recursion is 1 − k ← (1 − L T)(1 − k), the Euler step of k̇ = L (1 − k).
  for (int i = 0; i < 2000; ++i) gc.update(GC3::Vec(0.0, 0.2, -0.1));
  REQUIRE(gc.power()[0] < 1e-20);
  const double gap0 = 1.0 - gc.gains()[0];
  const int n = 4000;  // 10 s
  for (int i = 0; i < n; ++i) gc.update(GC3::Vec(0.0, 0.2, -0.1));
  const double gap = 1.0 - gc.gains()[0];
  CHECK(gap / gap0 == Approx(std::pow(1.0 - p.leakage * p.dt, n)).epsilon(1e-9));
  // and that is e^{−L t} within the Euler step's error: 10 s at L = 0.1/s is e^{−1}.
  CHECK(gap / gap0 == Approx(std::exp(-1.0)).epsilon(2e-3));
  // Axes 1 and 2 never moved.
  CHECK(same_value(gc.gains()[1], 1.0));
  CHECK(same_value(gc.gains()[2], 1.0));
}

TEST_CASE("GainCompression: a sinusoid gives the steady y and k of the filters' analytic gains",
          "[gain_compression]") {
  // y's mean is the mean of h², (A |H_hp|)² / 2 (the low-pass passes DC with gain 1), and k settles
  // where k̇ = 0 with y at that mean: k* = (G ȳ k_min + L) / (G ȳ + L) (interior of [k_min, 1]).
  GainCompressionParams<double> p;
  p.dt = 1.0 / 800.0;
  GC3 gc;
  REQUIRE(gc.configure(p).ok());
  struct Case { double A, f; };
  for (const Case c : {Case{0.012, 20.0}, Case{0.012, 40.0}, Case{0.015, 100.0}, Case{0.03, 8.0}}) {
    CAPTURE(c.A, c.f);
    gc.reset();
    // 100 s (k's time constant 1/(G ȳ + L) is below 10 s), the mean over the last 10 s: a whole
    // number of periods of h² for every case.
    const auto [y, k] = drive_sine(gc, c.A, c.f, 80000, 8000);
    const double H = highpass_magnitude(gc.highpass_alpha(), c.f, p.dt);
    const double y_expected = 0.5 * c.A * c.A * H * H;
    CHECK(y == Approx(y_expected).epsilon(1e-3));
    const double g = p.damping_gain * y_expected;
    const double k_expected = (g * p.gain_min + p.leakage) / (g + p.leakage);
    REQUIRE(k_expected > p.gain_min + 0.05);
    REQUIRE(k_expected < 0.95);
    // The 2f ripple of y moves k by a few parts in 1e4 (k's time constant 1/(G ȳ + L) spans many
    // periods).
    CHECK(k == Approx(k_expected).epsilon(2e-3));
  }
}

TEST_CASE("GainCompression: k stays in [k_min, 1] for any finite input", "[gain_compression]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> scale(-6.0, 1.0);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 50; ++trial) {
    GainCompressionParams<double> p;
    p.gain_min = std::uniform_real_distribution<double>(0.01, 1.0)(rng);
    p.damping_gain = std::pow(10.0, std::uniform_real_distribution<double>(0.0, 5.0)(rng));
    p.leakage = std::uniform_real_distribution<double>(0.0, 50.0)(rng);
    p.dt = 1.0 / 400.0;
    GC3 gc;
    REQUIRE(gc.configure(p).ok());
    const double s = std::pow(10.0, scale(rng));
    for (int i = 0; i < 2000; ++i) {
      const GC3::Vec k = gc.update(GC3::Vec(s * n01(rng), s * n01(rng), s * n01(rng)));
      REQUIRE((k.array() >= p.gain_min).all());
      REQUIRE((k.array() <= 1.0).all());
    }
  }
}

TEST_CASE("GainCompression: a non-finite sample leaves that axis bit-identical", "[gain_compression]") {
  // b (three axes) sees a NaN or an infinity on one axis now and then; its twin, three one-axis
  // compressions, simply is not stepped on that axis then. Every state must stay bit-identical.
  using G1 = GainCompression<float, 1>;
  using V = GainCompression<float, 3>::Vec;
  GainCompressionParams<float> p;
  p.dt = 1.f / 800.f;
  GainCompression<float, 3> b;
  G1 twin[3];
  REQUIRE(b.configure(p).ok());
  for (G1& t : twin) REQUIRE(t.configure(p).ok());
  std::mt19937 rng(3);
  std::normal_distribution<float> n01;
  const float bad[3] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()};
  int skipped = 0;
  for (int i = 0; i < 4000; ++i) {
    V u(0.05f * n01(rng), 0.05f * n01(rng), 0.3f * std::sin(0.2f * float(i)));
    const int axis = i % 97 == 5 || i == 0 ? (i / 97) % 3 : -1;
    if (axis >= 0) {
      u[axis] = bad[(i / 7) % 3];
      ++skipped;
    }
    const V k0 = b.gains(), h0 = b.highpass(), y0 = b.power();
    b.update(u);
    for (int j = 0; j < 3; ++j) {
      if (j == axis) {
        REQUIRE(std::memcmp(&b.gains()[j], &k0[j], sizeof(float)) == 0);
        REQUIRE(std::memcmp(&b.highpass()[j], &h0[j], sizeof(float)) == 0);
        REQUIRE(std::memcmp(&b.power()[j], &y0[j], sizeof(float)) == 0);
        continue;
      }
      twin[j].update(G1::Vec(u[j]));
    }
    for (int j = 0; j < 3; ++j) {
      REQUIRE(std::memcmp(&b.gains()[j], &twin[j].gains()[0], sizeof(float)) == 0);
      REQUIRE(std::memcmp(&b.highpass()[j], &twin[j].highpass()[0], sizeof(float)) == 0);
      REQUIRE(std::memcmp(&b.power()[j], &twin[j].power()[0], sizeof(float)) == 0);
    }
  }
  CHECK(skipped > 40);
  CHECK(b.gains()[2] < 0.99f);  // the oscillating axis was compressed: the comparison saw k move
  // The first sample after reset seeds u_{k-1}; a NaN first does not seed it, so the next finite
  // sample is no step.
  b.reset();
  b.update(V(std::numeric_limits<float>::quiet_NaN(), 1.f, 1.f));
  b.update(V(1.f, 1.f, 1.f));
  CHECK(same_matrix(b.highpass(), V::Zero()));
}

TEST_CASE("GainCompression: bad parameters are rejected by name and change nothing", "[gain_compression]") {
  const auto rejects = [](auto change, const char* field) {
    CAPTURE(field);
    GC3 gc;
    GainCompressionParams<double> good;
    good.gain_min = 0.5;
    REQUIRE(gc.configure(good).ok());
    GainCompressionParams<double> p = good;
    change(p);
    const ConfigError e = gc.configure(p);
    CHECK_FALSE(e.ok());
    CHECK(std::string(e.parameter) == field);
    CHECK(same_value(gc.params().gain_min, 0.5));
    // The schema's bounds, when they reject (the rules against dt are configure()'s alone), name
    // the same field; gain_min, damping_gain and dt have single-field rules only.
    const auto inv = schema::validate(p);
    if (inv) CHECK(std::string(inv.path.c_str()) == field);
    const std::string f = field;
    if (f == "gain_min" || f == "damping_gain" || f == "dt") CHECK(inv);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rejects([](auto& p) { p.gain_min = 0.0; }, "gain_min");
  rejects([](auto& p) { p.gain_min = 1.5; }, "gain_min");
  rejects([=](auto& p) { p.gain_min = nan; }, "gain_min");
  rejects([](auto& p) { p.highpass_hz = 0.0; }, "highpass_hz");
  rejects([](auto& p) { p.highpass_hz = 200.0; }, "highpass_hz");  // >= half of 400 Hz
  rejects([](auto& p) { p.lowpass_hz = -1.0; }, "lowpass_hz");
  rejects([](auto& p) { p.lowpass_hz = 250.0; }, "lowpass_hz");
  rejects([](auto& p) { p.damping_gain = -1.0; }, "damping_gain");
  rejects([=](auto& p) { p.damping_gain = nan; }, "damping_gain");
  rejects([](auto& p) { p.leakage = -0.1; }, "leakage");
  rejects([](auto& p) { p.leakage = 1000.0; }, "leakage");  // L T > 1
  rejects([](auto& p) { p.dt = 0.0; }, "dt");
  rejects([](auto& p) { p.dt = std::numeric_limits<double>::infinity(); }, "dt");
  CHECK_FALSE(schema::validate(GainCompressionParams<double>{}));
}
