// Robustness contract of the core (docs/algorithm.md §3–§4): a committed covariance is always finite,
// symmetric and positive definite, a refused step leaves θ and P bit for bit; configurations whose
// arithmetic cannot work are rejected naming the parameter; every map is finite for finite input.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Cholesky>

#include "fuzz/pd_oracle.hpp"
#include "rcac/core/deadzone.hpp"
#include "rcac/core/normalization.hpp"
#include "rcac/core/protection.hpp"
#include "rcac/core/updater.hpp"

namespace {

template <class A>
bool same_bits(const A& a, const A& b) {
  return std::memcmp(&a, &b, sizeof(a)) == 0;
}

// Independent of the updater's own test (fuzz/pd_oracle.hpp).
using rcac_oracle::finite_symmetric_pd;

template <class Scalar, int L>
typename rcac::Rcac<Scalar, L, 2>::Config flown_config() {
  typename rcac::Rcac<Scalar, L, 2>::Config c;
  c.set_p0(Scalar(1.1e-3));
  c.rz = Scalar(1);
  c.ru = Scalar(0.1);
  c.filter << Scalar(0), Scalar(-10);
  c.warmup = 2;
  return c;
}

// Steps an updater and checks the contract after every step: updated ⇒ θ finite, P finite,
// symmetric, positive definite; any other status ⇒ θ and P bit-identical to before.
template <class U>
struct Checked {
  U upd;
  long updated = 0, refused = 0, bad = 0;

  template <class Phi>
  void step(typename U::scalar_type z, const Phi& phi, typename U::scalar_type u_prev) {
    const auto theta = upd.theta();
    const auto P = upd.covariance();
    const auto r = upd.step(z, phi, u_prev);
    if (r.status == rcac::StepStatus::updated) {
      ++updated;
      if (!upd.theta().allFinite() || !finite_symmetric_pd(upd.covariance())) ++bad;
    } else {
      if (r.status == rcac::StepStatus::numerical_guard) ++refused;
      const auto theta2 = upd.theta();
      const auto P2 = upd.covariance();
      if (!same_bits(theta, theta2) || !same_bits(P, P2)) ++bad;
    }
  }
};

}  // namespace

// Two regressor samples of 1e4·(1, 1) in the flown float configuration: the classical covariance
// update cancels P almost entirely in the excited direction and, in float, the rounding left P
// indefinite (min eigenvalue ≤ 0 for ~1900 later steps) while every step reported `updated`.
TEMPLATE_TEST_CASE_SIG("a large regressor never commits an indefinite P (flown float form)", "[robust][pd]",
                       ((rcac::Kernel K), K), (rcac::Kernel::scalar), (rcac::default_kernel<float, 2>())) {
  // The burst lands at several points of a smooth excitation; on the unguarded update the one at
  // steps 5–6 left P indefinite for the remaining ~4000 steps.
  for (int at = 3; at <= 8; ++at) {
    Checked<rcac::Rcac<float, 2, 2, K>> c;
    REQUIRE_FALSE(c.upd.configure(flown_config<float, 2>()));
    for (int k = 0; k < 4000; ++k) {
      const float t = static_cast<float>(k);
      const bool burst = k == at || k == at + 1;
      const Eigen::Vector2f phi =
          burst ? Eigen::Vector2f(1e4f, 1e4f) : Eigen::Vector2f(std::sin(0.1f * t), std::cos(0.37f * t));
      c.step(0.1f * std::sin(0.05f * t), phi, 0.0f);
    }
    INFO("burst at " << at << ": updated " << c.updated << ", refused " << c.refused);
    CHECK(c.bad == 0);
    CHECK(c.updated > 3900);  // the guard refuses the unsafe steps only, not the adaptation
  }
}

// Randomised: regressor magnitudes from 1e-6 to 1e6 (bursts), forgetting, both forms, lθ = 1…4,
// both kernels, float and double.
template <class Scalar, int L, rcac::Kernel K>
void random_contract(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  long bad = 0, updated = 0;
  for (int run = 0; run < 30; ++run) {
    Checked<rcac::Rcac<Scalar, L, 2, K>> c;
    auto cfg = flown_config<Scalar, L>();
    cfg.set_p0(static_cast<Scalar>(std::pow(10.0, -4.0 + 6.0 * u01(rng))));
    cfg.ru = run % 3 == 0 ? Scalar(0) : static_cast<Scalar>(std::pow(10.0, -3.0 + 4.0 * u01(rng)));
    cfg.lambda = run % 2 == 0 ? Scalar(1) : static_cast<Scalar>(0.5 + 0.5 * u01(rng));
    cfg.filter << static_cast<Scalar>(n01(rng)), static_cast<Scalar>(-10.0 * u01(rng) - 0.1);
    REQUIRE_FALSE(c.upd.configure(cfg));
    double scale = 1.0;
    Scalar u = Scalar(0);
    for (int k = 0; k < 400; ++k) {
      if (k % 37 == 0) scale = std::pow(10.0, -6.0 + 12.0 * u01(rng));
      Eigen::Matrix<Scalar, L, 1> phi;
      for (int i = 0; i < L; ++i) phi(i) = static_cast<Scalar>(scale * (k % 5 == 0 ? 1.0 : n01(rng)));
      c.step(static_cast<Scalar>(scale * n01(rng)), phi, u);
      u = static_cast<Scalar>(scale * n01(rng));
    }
    bad += c.bad;
    updated += c.updated;
  }
  INFO("lθ = " << L << ", " << updated << " updates");
  CHECK(bad == 0);
  CHECK(updated > 1000);
}

TEST_CASE("every committed P is finite, symmetric and positive definite", "[robust][pd]") {
  using rcac::Kernel;
  random_contract<float, 1, Kernel::scalar>(1);
  random_contract<float, 2, Kernel::scalar>(2);
  random_contract<float, 3, Kernel::scalar>(3);
  random_contract<float, 4, Kernel::scalar>(4);
  random_contract<float, 2, rcac::default_kernel<float, 2>()>(5);
  random_contract<float, 3, rcac::default_kernel<float, 3>()>(6);
  random_contract<float, 4, rcac::default_kernel<float, 4>()>(7);
  random_contract<double, 2, Kernel::scalar>(8);
  random_contract<double, 3, Kernel::scalar>(9);
}

// With λ < 1 and no excitation P grows by 1/λ per step until it would overflow; the overflow must
// be refused, not committed (it was: P = [3.3e38, −inf; −inf, 3.3e38] with status `updated`).
TEMPLATE_TEST_CASE("forgetting never commits an overflowed P", "[robust][pd]", float, double) {
  using Scalar = TestType;
  Checked<rcac::Rcac<Scalar, 2, 2>> c;
  auto cfg = flown_config<Scalar, 2>();
  cfg.lambda = Scalar(0.5);
  cfg.set_p0(Scalar(1e3));
  REQUIRE_FALSE(c.upd.configure(cfg));
  const Eigen::Matrix<Scalar, 2, 1> tiny(Scalar(1e-30), Scalar(-1e-30));
  const int steps = std::numeric_limits<Scalar>::max_exponent + 200;
  for (int k = 0; k < steps; ++k) c.step(Scalar(1e-30), tiny, Scalar(0));
  CHECK(c.bad == 0);
  CHECK(c.refused > 0);  // it did reach the overflow
  CHECK(finite_symmetric_pd(c.upd.covariance()));
}

// Configurations that cannot work are rejected at configure(), naming the parameter.
TEMPLATE_TEST_CASE("configure rejects parameters outside the documented ranges", "[robust][config]", float,
                   double) {
  using Scalar = TestType;
  using R = rcac::Rcac<Scalar, 2, 2>;
  const Scalar max = std::numeric_limits<Scalar>::max();
  const Scalar hi = R::config_max();
  CHECK(same_bits(hi, std::ldexp(Scalar(1), std::numeric_limits<Scalar>::max_exponent / 2)));
  struct Bad {
    const char* what;
    typename R::Config cfg;
    const char* parameter;
  };
  const auto good = flown_config<Scalar, 2>();
  std::vector<Bad> bad;
  auto with = [&](const char* what, auto&& edit, const char* param) {
    auto c = good;
    edit(c);
    bad.push_back({what, c, param});
  };
  with("P0 = max/2 (overflowed when symmetrised)", [&](auto& c) { c.set_p0(max / 2); }, "p0");
  with("P0 just above the bound", [&](auto& c) { c.set_p0(hi * Scalar(2)); }, "p0");
  with("lambda = denorm_min", [](auto& c) { c.lambda = std::numeric_limits<Scalar>::denorm_min(); }, "lambda");
  with("lambda = 0.4", [](auto& c) { c.lambda = Scalar(0.4); }, "lambda");
  with("N = max", [&](auto& c) { c.filter(1) = max; }, "filter");
  with("N subnormal", [](auto& c) { c.filter(0) = std::numeric_limits<Scalar>::denorm_min(); }, "filter");
  with("R_z = max", [&](auto& c) { c.rz = max; }, "rz");
  with("R_z = denorm_min", [](auto& c) { c.rz = std::numeric_limits<Scalar>::denorm_min(); }, "rz");
  with("R_u = max", [&](auto& c) { c.ru = max; }, "ru");
  with("R_u = denorm_min", [](auto& c) { c.ru = std::numeric_limits<Scalar>::denorm_min(); }, "ru");
  with("theta0 = max", [&](auto& c) { c.theta0(1) = max; }, "theta0");
  for (const auto& b : bad) {
    INFO(b.what);
    R r;
    const auto err = r.configure(b.cfg);
    CHECK(err);
    CHECK(std::string(err.parameter) == b.parameter);
    CHECK_FALSE(r.configured());
  }
  // The bounds themselves are accepted and the arithmetic of a step stays finite at them.
  auto edge = good;
  edge.set_p0(hi);
  edge.rz = Scalar(1) / hi;
  edge.ru = hi;
  edge.lambda = Scalar(0.5);
  edge.theta0 << hi, -hi;
  R r;
  CHECK_FALSE(r.configure(edge));
  CHECK(finite_symmetric_pd(r.covariance()));
}

// 𝒩₃ and the run-time Deadzone were ±inf once s₂ or |x| exceeded √max (t² overflowed) and its
// derivative −inf for a tiny band (3c₃ overflowed); 𝒩₂'s derivative overflowed for a > max/3.
TEMPLATE_TEST_CASE("every deadzone is finite for every finite input", "[robust][deadzone]", float, double) {
  using Scalar = TestType;
  const Scalar max = std::numeric_limits<Scalar>::max();
  const Scalar root = std::sqrt(max);
  rcac::SmoothDeadzone<Scalar> smooth;
  REQUIRE_FALSE(smooth.configure({Scalar(1), Scalar(4) * root}));
  for (const Scalar x : {Scalar(2) * root, Scalar(3) * root, -Scalar(2.5) * root}) {
    INFO("x = " << x);
    CHECK(std::isfinite(smooth(x)));
    CHECK(std::isfinite(smooth.derivative(x)));
    CHECK(std::abs(smooth(x)) <= std::abs(x));
  }
  // A tiny band: s₂ = s₁ + one ulp.
  const Scalar s1 = Scalar(1);
  REQUIRE_FALSE(smooth.configure({s1, std::nextafter(s1, Scalar(2))}));
  CHECK(std::isfinite(smooth.derivative(s1)));
  CHECK(std::isfinite(smooth.derivative(std::nextafter(s1, Scalar(2)))));
  // Parameters whose constants overflow are rejected.
  CHECK(smooth.configure({Scalar(1), max}));
  CHECK(std::string(smooth.configure({Scalar(1), max}).parameter) == "s2");

  rcac::Deadzone<Scalar> dz;
  typename rcac::Deadzone<Scalar>::Params p;
  p.kind = rcac::DeadzoneKind::smooth;
  p.smooth = {Scalar(1), max / Scalar(8)};
  REQUIRE_FALSE(dz.configure(p));
  CHECK(std::isfinite(dz(max / Scalar(16))));
  CHECK(std::isfinite(dz.derivative(max / Scalar(16))));

  rcac::CubicDeadzone<Scalar> cubic;
  REQUIRE_FALSE(cubic.configure({std::numeric_limits<Scalar>::min(), max / Scalar(4)}));
  const Scalar inside = cubic.params().s1 + cubic.d() / Scalar(2);
  CHECK(std::isfinite(cubic.derivative(inside)));
  CHECK(std::isfinite(cubic(inside)));

  // Randomised over parameters and inputs spanning the exponent range.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> e(-1.0, 1.0);
  const double emax = std::log10(static_cast<double>(max));
  auto any = [&] { return static_cast<Scalar>(std::pow(10.0, emax * e(rng))); };
  long bad = 0, configured = 0;
  for (int k = 0; k < 20000; ++k) {
    const Scalar a = any(), b = any(), x = (k % 2 ? -1 : 1) * any();
    rcac::SmoothDeadzone<Scalar> s;
    if (!s.configure({std::min(a, b), std::max(a, b)})) {
      ++configured;
      if (!std::isfinite(s(x)) || !std::isfinite(s.derivative(x))) ++bad;
    }
    rcac::CubicDeadzone<Scalar> c3;
    if (!c3.configure({a, b})) {
      ++configured;
      if (!std::isfinite(c3(x)) || !std::isfinite(c3.derivative(x))) ++bad;
    }
  }
  CHECK(configured > 10000);
  CHECK(bad == 0);
}

TEMPLATE_TEST_CASE("the ellipsoid projection and the covariance bound survive huge states", "[robust][protection]",
                   float, double) {
  using Scalar = TestType;
  using Vec = Eigen::Matrix<Scalar, 2, 1>;
  using Mat = Eigen::Matrix<Scalar, 2, 2>;
  const Scalar max = std::numeric_limits<Scalar>::max();
  // (θ − c)ᵀW(θ − c) overflows: the projection must still land on the boundary, not on c.
  rcac::EllipsoidProjection<Scalar, 2> ell;
  typename rcac::EllipsoidProjection<Scalar, 2>::Params ep;
  ep.radius = Scalar(2);
  REQUIRE_FALSE(ell.configure(ep));
  Vec theta(max / Scalar(4), -max / Scalar(4));
  Mat P = Mat::Identity();
  const Vec zero = Vec::Zero();
  const Mat eye = Mat::Identity();
  ell(theta, P, zero, eye, Scalar(0));
  CHECK(theta.allFinite());
  CHECK(theta.norm() == Approx(2.0).epsilon(1e-5));
  CHECK(ell.contains(theta));
  // tr P overflows: the rescale must still bring it under max.
  rcac::CovarianceBound<Scalar> bound;
  typename rcac::CovarianceBound<Scalar>::Params bp;
  bp.max = Scalar(10);
  REQUIRE_FALSE(bound.configure(bp));
  Mat big = Mat::Identity() * (max / Scalar(1.5));
  Vec t = Vec::Zero();
  bound(t, big, zero, eye, Scalar(0));
  CHECK(big.allFinite());
  CHECK(big.trace() <= Scalar(10));
  CHECK(big.trace() > Scalar(9));
}

// configure() (P₀) and adjust() (a protection's P) accept only what a step's test accepts. A plain
// float Cholesky accepted P₀ = A·Aᵀ for a nearly rank-deficient A (lθ = 3) that is not positive
// definite in exact arithmetic. Randomised over such A, at several distances from rank 2.
TEMPLATE_TEST_CASE("configure and adjust accept no P that is indefinite in exact arithmetic", "[robust][pd]",
                   float, double) {
  using Scalar = TestType;
  using R = rcac::Rcac<Scalar, 3, 2>;
  using Mat = Eigen::Matrix<Scalar, 3, 3>;
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  long accepted = 0, rejected = 0, bad = 0, adjusted = 0, bad_adjust = 0;
  const double eps = static_cast<double>(std::numeric_limits<Scalar>::epsilon());
  for (int k = 0; k < 20000; ++k) {
    // Columns c0, c1 and c2 = a·c0 + b·c1 + δ·w, δ from 1e-3 to 1e3 times √ε.
    Mat A;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j) A(i, j) = static_cast<Scalar>(n01(rng));
    const double a = n01(rng), b = n01(rng), delta = std::sqrt(eps) * std::pow(10.0, -3.0 + 6.0 * u01(rng));
    for (int i = 0; i < 3; ++i)
      A(i, 2) = static_cast<Scalar>(a * double(A(i, 0)) + b * double(A(i, 1)) + delta * n01(rng));
    const Mat P0 = A * A.transpose();
    const Mat sym = Scalar(0.5) * P0 + Scalar(0.5) * Mat(P0.transpose());
    auto cfg = flown_config<Scalar, 3>();
    cfg.p0 = P0;
    R r;
    if (r.configure(cfg)) {
      ++rejected;
    } else {
      ++accepted;
      if (!finite_symmetric_pd(r.covariance())) ++bad;
    }
    R s;
    REQUIRE_FALSE(s.configure(flown_config<Scalar, 3>()));
    if (s.adjust([&](auto&, auto& p) { p = sym; })) {
      ++adjusted;
      if (!finite_symmetric_pd(s.covariance())) ++bad_adjust;
    }
  }
  INFO("accepted " << accepted << ", rejected " << rejected << ", adjusted " << adjusted);
  CHECK(bad == 0);
  CHECK(bad_adjust == 0);
  CHECK(accepted > 2000);  // the test is not vacuous: both outcomes occur
  CHECK(rejected > 2000);
}

// The ellipsoid projection lands inside by its own contains() in the corners the fuzz target found:
// a subnormal weight with a huge offset (w·(θ − c)² overflowed on the way though the level is
// finite), and a centre so large that c + f·(θ − c) rounds outside the radius.
TEMPLATE_TEST_CASE("the ellipsoid projection lands inside despite overflow on the way and rounding at c",
                   "[robust][protection]", float, double) {
  using Scalar = TestType;
  using Vec = Eigen::Matrix<Scalar, 2, 1>;
  using Mat = Eigen::Matrix<Scalar, 2, 2>;
  const Mat eye = Mat::Identity();
  const Vec zero = Vec::Zero();
  {
    rcac::EllipsoidProjection<Scalar, 2> ell;
    typename rcac::EllipsoidProjection<Scalar, 2>::Params p;
    const int e = std::numeric_limits<Scalar>::max_exponent;
    p.weights << std::numeric_limits<Scalar>::denorm_min(), Scalar(7);
    p.radius = std::ldexp(Scalar(1), e / 3);
    REQUIRE_FALSE(ell.configure(p));
    // θ₀'s level is √w₀·2^(e−2) squared: finite, far beyond r², although (2^(e−2))² overflows.
    Vec theta(std::ldexp(Scalar(1), e - 2), Scalar(-0.5));
    REQUIRE(std::isfinite(ell.level(theta)));
    REQUIRE_FALSE(ell.contains(theta));
    Mat P = eye;
    ell(theta, P, zero, eye, Scalar(0));
    CHECK(theta.allFinite());
    CHECK(ell.contains(theta));
    CHECK(ell.level(theta) > Scalar(0.9) * p.radius * p.radius);  // on the boundary, not at c
  }
  {
    rcac::EllipsoidProjection<Scalar, 2> ell;
    typename rcac::EllipsoidProjection<Scalar, 2>::Params p;
    const Scalar c = std::ldexp(Scalar(1), std::numeric_limits<Scalar>::max_exponent / 4);
    const Scalar ulp = c * std::numeric_limits<Scalar>::epsilon();
    p.center << c, Scalar(0);
    p.radius = Scalar(0.8) * ulp;  // the nearest representable θ_0 beyond c is outside
    REQUIRE_FALSE(ell.configure(p));
    Vec theta(c + Scalar(64) * ulp, Scalar(0));
    Mat P = eye;
    ell(theta, P, zero, eye, Scalar(0));
    CHECK(ell.contains(theta));
    CHECK(std::fpclassify(theta(1)) == FP_ZERO);
  }
  {
    // The covariance bound refuses a bound too small for P's products (a subnormal one made P_00·P_11
    // underflow to 0), naming it, and accepts the smallest it documents.
    using CB = rcac::CovarianceBound<Scalar>;
    CB bound;
    typename CB::Params bp;
    bp.max = CB::min_bound() / Scalar(2);
    const auto err = bound.configure(bp);
    CHECK(err);
    CHECK(std::string(err.parameter) == "max");
    bp.max = std::numeric_limits<Scalar>::denorm_min();
    CHECK(bound.configure(bp));
    bp.max = CB::min_bound();
    CHECK_FALSE(bound.configure(bp));
  }
}
