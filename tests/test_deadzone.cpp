// Deadzones 𝒩₁, 𝒩₂, 𝒩₃ (docs/algorithm.md §6.1): hand values, continuity and slope at the knots, odd symmetry,
// the paper's typos shown and not reproduced, parameter validation.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "rcac/core/deadzone.hpp"
#include "rcac/core/noise_floor.hpp"
#include "rcac/core/params_schema.hpp"

using rcac::CubicDeadzone;
using rcac::Deadzone;
using rcac::DeadzoneKind;
using rcac::ErrorCode;
using rcac::HardDeadzone;
using rcac::IdentityDeadzone;
using rcac::SmoothDeadzone;

namespace {

template <class S>
bool same_value(S a, S b) {
  return !(a < b) && !(b < a);
}

// Tolerance for values that are a few roundings of numbers of order `scale`.
template <class S>
double tol(double scale) {
  return 64.0 * static_cast<double>(std::numeric_limits<S>::epsilon()) * scale;
}

template <class F, class S>
double at(const F& f, double x) {
  return static_cast<double>(f(static_cast<S>(x)));
}

// Continuity and C¹ at knot k: values from both sides agree to O(h·|f′|), the one-sided difference
// quotients agree to O(h·|f″|) plus rounding. Returns the two quotients for the caller's checks.
template <class S, class F>
void check_c1_at(const F& f, double k, double h, double slope_tol) {
  CAPTURE(k, h);
  const double left = at<F, S>(f, k - h), mid = at<F, S>(f, k), right = at<F, S>(f, k + h);
  const double q_left = (mid - left) / h, q_right = (right - mid) / h;
  CAPTURE(left, mid, right, q_left, q_right);
  CHECK(std::abs(right - left) < 3.0 * h);  // slopes are ≤ 1, so a jump would show here
  CHECK(std::abs(q_left - q_right) < slope_tol);
  CHECK(std::abs(q_left - static_cast<double>(f.derivative(static_cast<S>(k)))) < slope_tol);
}

}  // namespace

TEMPLATE_TEST_CASE("identity deadzone passes everything through", "[deadzone]", float, double) {
  using S = TestType;
  IdentityDeadzone<S> id;
  CHECK(id.configure({}).ok());
  CHECK(same_value(id(S(0.0123)), S(0.0123)));
  CHECK(same_value(id(S(-7)), S(-7)));
}

TEMPLATE_TEST_CASE("hard deadzone N1: hand values and the jump at +-s", "[deadzone]", float, double) {
  using S = TestType;
  HardDeadzone<S> n1;
  REQUIRE(n1.configure({S(0.1)}).ok());
  CHECK(same_value(n1(S(0)), S(0)));
  CHECK(same_value(n1(S(0.05)), S(0)));
  CHECK(same_value(n1(S(-0.1)), S(0)));  // the band is closed
  CHECK(same_value(n1(S(0.1001)), S(0.1001)));
  CHECK(same_value(n1(S(-0.3)), S(-0.3)));
  CHECK(same_value(n1(S(4)), S(4)));

  // Just outside ±s the output is ±s: a jump of height s, not a continuous ramp.
  const S above = std::nextafter(S(0.1), S(1));
  CHECK(n1(above) - n1(S(0.1)) > S(0.099));
  CHECK(n1(-S(0.1)) - n1(-above) > S(0.099));
  CHECK(same_value(n1.derivative(S(0.05)), S(0)));
  CHECK(same_value(n1.derivative(S(0.5)), S(1)));
}

TEMPLATE_TEST_CASE("cubic deadzone N2: hand values and its outer bias", "[deadzone]", float, double) {
  using S = TestType;
  CubicDeadzone<S> n2;
  // a = 100/3 makes d = 1/sqrt(3a) = 0.1, so s2 = 0.2.
  REQUIRE(n2.configure({S(0.1), S(100.0 / 3.0)}).ok());
  CHECK(static_cast<double>(n2.d()) == Approx(0.1).epsilon(1e-6));
  CHECK(static_cast<double>(n2.s2()) == Approx(0.2).epsilon(1e-6));
  CHECK(same_value(n2(S(0.1)), S(0)));
  CHECK(same_value(n2(S(-0.05)), S(0)));
  // a(x − s1)³ = (100/3)(0.05)³ = 1/240.
  CHECK(at<CubicDeadzone<S>, S>(n2, 0.15) == Approx(1.0 / 240.0).epsilon(1e-5));
  CHECK(at<CubicDeadzone<S>, S>(n2, -0.15) == Approx(-1.0 / 240.0).epsilon(1e-5));
  // At s2: a d³ = 1/30.
  CHECK(at<CubicDeadzone<S>, S>(n2, 0.2) == Approx(1.0 / 30.0).epsilon(1e-5));
  // Outer branch, in the paper's form a d³ + 3ad²(x − s2) = 1/30 + (0.5 − 0.2).
  CHECK(at<CubicDeadzone<S>, S>(n2, 0.5) == Approx(1.0 / 30.0 + 0.3).epsilon(1e-5));
  CHECK(at<CubicDeadzone<S>, S>(n2, -0.5) == Approx(-(1.0 / 30.0 + 0.3)).epsilon(1e-5));
}

TEMPLATE_TEST_CASE("cubic deadzone N2: outer branch is x - sign(x)(s1 + 2d/3)", "[deadzone]", float, double) {
  using S = TestType;
  for (double s1 : {0.02, 0.1, 1.0}) {
    for (double a : {10.0, 1000.0, 1e5}) {
      CubicDeadzone<S> n2;
      REQUIRE(n2.configure({static_cast<S>(s1), static_cast<S>(a)}).ok());
      const double d = 1.0 / std::sqrt(3.0 * a);
      const double s2 = s1 + d;
      for (double x : {s2 * 1.0001, s2 * 1.5, s2 * 10.0, 3.0, 250.0}) {
        CAPTURE(s1, a, x);
        // Paper's form, evaluated in double from the raw parameters.
        const double paper = a * d * d * d + 3.0 * a * d * d * (x - s2);
        const double bias_form = x - (s1 + 2.0 * d / 3.0);
        CHECK(paper == Approx(bias_form).margin(1e-12 * x));
        CHECK(at<CubicDeadzone<S>, S>(n2, x) == Approx(bias_form).margin(tol<S>(x)));
        CHECK(at<CubicDeadzone<S>, S>(n2, -x) == Approx(-bias_form).margin(tol<S>(x)));
      }
    }
  }
}

TEMPLATE_TEST_CASE("cubic deadzone N2 is C1 at +-s1 and +-s2", "[deadzone]", float, double) {
  using S = TestType;
  CubicDeadzone<S> n2;
  REQUIRE(n2.configure({S(0.02), S(1000)}).ok());
  const double s1 = 0.02, s2 = static_cast<double>(n2.s2());
  // |N2''| ≤ 6a·d ≈ 110; h = 1e-5 gives a truncation error of ≈ 6e-4 and float rounding of ≈ 1e-3.
  const double h = 1e-5;
  for (double k : {s1, -s1, s2, -s2}) check_c1_at<S>(n2, k, h, 5e-3);
  CHECK(std::abs(static_cast<double>(n2.derivative(static_cast<S>(s2))) - 1.0) < 1e-5);
}

TEMPLATE_TEST_CASE("smooth deadzone N3: hand values, identity beyond s2", "[deadzone]", float, double) {
  using S = TestType;
  SmoothDeadzone<S> n3;
  REQUIRE(n3.configure({S(0.1), S(0.3)}).ok());
  CHECK(same_value(n3(S(0.1)), S(0)));
  CHECK(same_value(n3(S(-0.07)), S(0)));
  // t = 0.1, d = 0.2: (0.1 + 0.6)(0.01)/0.04 − (0.4)(0.001)/0.008 = 0.175 − 0.05.
  CHECK(at<SmoothDeadzone<S>, S>(n3, 0.2) == Approx(0.125).epsilon(1e-5));
  CHECK(at<SmoothDeadzone<S>, S>(n3, -0.2) == Approx(-0.125).epsilon(1e-5));
  // Exactly the identity from s2 on: bit-equal, not just close.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.3, 100.0);
  for (int i = 0; i < 1000; ++i) {
    const S x = static_cast<S>(u(rng));
    if (x < S(0.3)) continue;
    CHECK(same_value(n3(x), x));
    CHECK(same_value(n3(-x), -x));
  }
  CHECK(same_value(n3(S(0.3)), S(0.3)));
}

TEMPLATE_TEST_CASE("smooth deadzone N3 is C1 at +-s1 and +-s2", "[deadzone]", float, double) {
  using S = TestType;
  SmoothDeadzone<S> n3;
  REQUIRE(n3.configure({S(0.02), S(0.05)}).ok());
  // |N3''| ≤ 2(s1 + 2s2)/d² ≈ 270; h = 1e-5 → truncation ≈ 1.4e-3.
  const double h = 1e-5;
  for (double k : {0.02, -0.02, 0.05, -0.05}) check_c1_at<S>(n3, k, h, 1e-2);
}

TEST_CASE("the paper's N3 coefficient matrix typo is not reproduced", "[deadzone]") {
  const double s1 = 0.02, s2 = 0.05;
  // c_l = M⁻¹ [0 0 −s2 1]ᵀ, rows: p(−s1) = 0, p′(−s1) = 0, p(−s2) = −s2, p′(−s2) = 1; p = Σ c_i xⁱ.
  auto solve = [&](double row1_last) {
    Eigen::Matrix4d m;
    m << 1, -s1, s1 * s1, -s1 * s1 * s1,  //
        0, 1, -2 * s1, row1_last,         //
        1, -s2, s2 * s2, -s2 * s2 * s2,   //
        0, 1, -2 * s2, 3 * s2 * s2;
    const Eigen::Vector4d rhs(0, 0, -s2, 1);
    return Eigen::Vector4d(m.fullPivLu().solve(rhs));
  };
  auto slope = [](const Eigen::Vector4d& c, double x) { return c(1) + 2 * c(2) * x + 3 * c(3) * x * x; };
  auto value = [](const Eigen::Vector4d& c, double x) { return c(0) + x * (c(1) + x * (c(2) + x * c(3))); };

  const Eigen::Vector4d typo = solve(3 * s1 * s1 * s1);  // as printed
  const Eigen::Vector4d fixed = solve(3 * s1 * s1);      // docs/algorithm.md §6.1
  CHECK(slope(typo, -s1) == Approx(9.9).margin(0.1));    // the paper's map kinks at −s1
  CHECK(std::abs(slope(fixed, -s1)) < 1e-9);

  SmoothDeadzone<double> n3;
  REQUIRE(n3.configure({s1, s2}).ok());
  CHECK(std::abs(n3.derivative(-s1)) < 1e-12);
  CHECK(std::abs((n3(-s1) - n3(-s1 - 1e-7)) / 1e-7) < 1e-4);  // numerically flat, not 9.9
  // Our closed form agrees with the corrected linear solve across the lower cubic band, and not with the
  // typo'd one.
  double worst_typo = 0;
  for (int i = 1; i < 30; ++i) {
    const double x = -s1 - (s2 - s1) * i / 30.0;
    CAPTURE(x);
    CHECK(n3(x) == Approx(value(fixed, x)).margin(1e-12));
    worst_typo = std::max(worst_typo, std::abs(n3(x) - value(typo, x)));
  }
  CHECK(worst_typo > 1e-3);
}

TEST_CASE("the paper's N2 first case (x < s2) is not reproduced", "[deadzone]") {
  // Printed: N2(x) = −a d³ + 3a d²(x + s2) for x < s2, which would cover x = 0 and give a nonzero value
  // inside the deadzone. Ours is 0 there and uses that branch only for x < −s2.
  CubicDeadzone<double> n2;
  REQUIRE(n2.configure({0.02, 1000.0}).ok());
  const double a = 1000, d = n2.d(), s2 = n2.s2();
  const double printed_at_0 = -a * d * d * d + 3 * a * d * d * (0 + s2);
  CHECK(std::abs(printed_at_0) > 0.01);
  CHECK(std::abs(n2(0.0)) < 1e-300);
  const double x = -3 * s2;
  CHECK(n2(x) == Approx(-a * d * d * d + 3 * a * d * d * (x + s2)).epsilon(1e-12));
}

TEMPLATE_TEST_CASE("deadzones are odd over random inputs", "[deadzone]", float, double) {
  using S = TestType;
  HardDeadzone<S> n1;
  CubicDeadzone<S> n2;
  SmoothDeadzone<S> n3;
  REQUIRE(n1.configure({S(0.03)}).ok());
  REQUIRE(n2.configure({S(0.03), S(500)}).ok());
  REQUIRE(n3.configure({S(0.03), S(0.08)}).ok());
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 5000; ++i) {
    const S x = static_cast<S>(u(rng));
    CAPTURE(x);
    CHECK(same_value(n1(-x), -n1(x)));
    CHECK(same_value(n2(-x), -n2(x)));
    CHECK(same_value(n3(-x), -n3(x)));
  }
}

TEMPLATE_TEST_CASE("deadzones are monotone and never exceed the input", "[deadzone]", float, double) {
  using S = TestType;
  CubicDeadzone<S> n2;
  SmoothDeadzone<S> n3;
  REQUIRE(n2.configure({S(0.02), S(1000)}).ok());
  REQUIRE(n3.configure({S(0.02), S(0.05)}).ok());
  S prev2 = n2(S(0)), prev3 = n3(S(0));
  for (int i = 1; i <= 2000; ++i) {
    const S x = S(0.0001) * static_cast<S>(i);
    CAPTURE(x);
    CHECK(n2(x) >= prev2);
    CHECK(n3(x) >= prev3);
    // N3's cubic meets y = x tangentially at s2, so rounding may put it an ulp above there.
    const S slack = S(4) * std::numeric_limits<S>::epsilon() * x;
    CHECK(n2(x) <= x);
    CHECK(n3(x) <= x + slack);
    prev2 = n2(x);
    prev3 = n3(x);
  }
}

TEMPLATE_TEST_CASE("deadzones propagate non-finite inputs", "[deadzone]", float, double) {
  using S = TestType;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  HardDeadzone<S> n1;
  CubicDeadzone<S> n2;
  SmoothDeadzone<S> n3;
  CHECK(std::isnan(n1(nan)));
  CHECK(std::isnan(n2(nan)));
  CHECK(std::isnan(n3(nan)));
  CHECK(same_value(n1(-inf), -inf));
  CHECK(same_value(n2(inf), inf));
  CHECK(same_value(n3(-inf), -inf));
}

TEMPLATE_TEST_CASE("deadzones map fixed-size matrices element-wise", "[deadzone]", float, double) {
  using S = TestType;
  SmoothDeadzone<S> n3;
  CubicDeadzone<S> n2;
  REQUIRE(n3.configure({S(0.1), S(0.3)}).ok());
  Eigen::Matrix<S, 3, 2> m;
  m << S(0.05), S(-0.2), S(0.25), S(1), S(-0.12), S(-3);
  const Eigen::Matrix<S, 3, 2> y = n3(m);
  const Eigen::Array<S, 3, 2> ya = n2(m.array());
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 3; ++i) {
      CHECK(same_value(y(i, j), n3(m(i, j))));
      CHECK(same_value(ya(i, j), n2(m(i, j))));
    }
  }
  const Eigen::Matrix<S, 3, 1> v(S(0.2), S(0.05), S(-0.5));
  const Eigen::Matrix<S, 3, 1> w = n3(v);
  CHECK(same_value(w(2), S(-0.5)));
}

TEMPLATE_TEST_CASE("deadzone parameters are validated and named", "[deadzone]", float, double) {
  using S = TestType;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();

  HardDeadzone<S> n1;
  REQUIRE(n1.configure({S(0.1)}).ok());
  for (S bad : {S(0), S(-0.1)}) {
    const auto err = n1.configure({bad});
    CHECK(err.code == ErrorCode::not_positive);
    CHECK(std::strcmp(err.parameter, "s") == 0);
    CHECK(std::strcmp(err.message, "must be > 0") == 0);
  }
  for (S bad : {nan, inf}) {
    const auto err = n1.configure({bad});
    CHECK(err.code == ErrorCode::non_finite);
    CHECK(std::strcmp(err.parameter, "s") == 0);
  }
  CHECK(same_value(n1.params().s, S(0.1)));  // a rejected configure changes nothing
  CHECK(same_value(n1(S(0.05)), S(0)));

  CubicDeadzone<S> n2;
  auto e2 = n2.configure({S(0), S(10)});
  CHECK(e2.code == ErrorCode::not_positive);
  CHECK(std::strcmp(e2.parameter, "s1") == 0);
  e2 = n2.configure({S(0.1), S(-1)});
  CHECK(e2.code == ErrorCode::not_positive);
  CHECK(std::strcmp(e2.parameter, "a") == 0);
  e2 = n2.configure({S(0.1), inf});
  CHECK(e2.code == ErrorCode::non_finite);
  CHECK(std::strcmp(e2.parameter, "a") == 0);
  e2 = n2.configure({nan, S(1)});
  CHECK(e2.code == ErrorCode::non_finite);
  CHECK(std::strcmp(e2.parameter, "s1") == 0);
  e2 = n2.configure({S(1e30), S(1)});  // s2 = s1 + d rounds to s1: no cubic band left
  CHECK(e2.code == ErrorCode::out_of_range);
  CHECK(std::strcmp(e2.parameter, "a") == 0);
  CHECK(same_value(n2.params().s1, S(0.02)));  // still the valid default

  SmoothDeadzone<S> n3;
  auto e3 = n3.configure({S(0.05), S(0.05)});
  CHECK(e3.code == ErrorCode::inconsistent);
  CHECK(std::strcmp(e3.parameter, "s2") == 0);
  CHECK(std::strcmp(e3.message, "must be > s1") == 0);
  e3 = n3.configure({S(0.05), S(0.01)});
  CHECK(e3.code == ErrorCode::inconsistent);
  e3 = n3.configure({S(-0.05), S(0.01)});
  CHECK(e3.code == ErrorCode::not_positive);
  CHECK(std::strcmp(e3.parameter, "s1") == 0);
  e3 = n3.configure({S(0.05), nan});
  CHECK(e3.code == ErrorCode::non_finite);
  CHECK(std::strcmp(e3.parameter, "s2") == 0);
  const S tiny = std::numeric_limits<S>::min();
  e3 = n3.configure({tiny, std::nextafter(tiny, S(1))});  // d = 1 denormal ulp: 1/d overflows
  CHECK(e3.code == ErrorCode::out_of_range);
  CHECK(same_value(n3.params().s2, S(0.05)));
}

TEMPLATE_TEST_CASE("run-time deadzone selection matches the concrete maps", "[deadzone]", float, double) {
  using S = TestType;
  Deadzone<S> dz;
  typename Deadzone<S>::Params p;
  p.hard.s = S(0.04);
  p.cubic = {S(0.03), S(200)};
  p.smooth = {S(0.02), S(0.06)};
  HardDeadzone<S> n1;
  CubicDeadzone<S> n2;
  SmoothDeadzone<S> n3;
  REQUIRE(n1.configure(p.hard).ok());
  REQUIRE(n2.configure(p.cubic).ok());
  REQUIRE(n3.configure(p.smooth).ok());
  const S xs[] = {S(0.01), S(0.035), S(0.05), S(-0.07), S(0.2)};
  for (DeadzoneKind k : {DeadzoneKind::none, DeadzoneKind::hard, DeadzoneKind::cubic, DeadzoneKind::smooth}) {
    p.kind = k;
    REQUIRE(dz.configure(p).ok());
    CHECK(dz.kind() == k);
    for (S x : xs) {
      CAPTURE(rcac::to_string(k), x);
      const S expect = k == DeadzoneKind::hard     ? n1(x)
                       : k == DeadzoneKind::cubic  ? n2(x)
                       : k == DeadzoneKind::smooth ? n3(x)
                                                   : x;
      CHECK(same_value(dz(x), expect));
    }
  }
  p.kind = DeadzoneKind::smooth;
  p.smooth.s2 = S(0.01);
  const auto err = dz.configure(p);
  CHECK(err.code == ErrorCode::inconsistent);
  CHECK(dz.kind() == DeadzoneKind::smooth);  // unchanged from the last valid configure
  CHECK(same_value(dz(S(0.05)), n3(S(0.05))));
}

// ---------------------------------------------------------------------------------------------
// The noise-floor estimator (core/noise_floor.hpp) that sets a deadzone's width while flying.


using rcac::ConfigError;
using rcac::NoiseFloor;
using rcac::NoiseFloorParams;
namespace schema = rcac::schema;

namespace {
// Feeds n samples of N(0, sigma) error with a quiet set-point; returns the estimator's sigma().
template <class S>
S feed_gaussian(NoiseFloor<S>& nf, std::mt19937& rng, double sigma, int n) {
  std::normal_distribution<double> g(0.0, sigma);
  for (int i = 0; i < n; ++i) nf.update(static_cast<S>(g(rng)), S(0.01));
  return nf.sigma();
}
}  // namespace

TEST_CASE("NoiseFloor: Gaussian error of known sigma gives sigma within the stated tolerance",
          "[noise_floor]") {
  // 15 blocks of 64: one block mean of |e| has a relative sd of sqrt(pi/2 - 1)/8 = 9.4 %, the median
  // of 15 about 3 %. Over 400 seeds each estimate must lie within 15 % (5 sd) and their mean within
  // 1 % of sigma, at three noise levels two decades apart.
  for (const double sigma : {0.005, 0.05, 0.5}) {
    CAPTURE(sigma);
    double sum = 0.0, worst = 0.0;
    const int seeds = 400;
    for (int seed = 0; seed < seeds; ++seed) {
      std::mt19937 rng(static_cast<unsigned>(1000 + seed));
      NoiseFloor<double> nf;
      NoiseFloorParams<double> p;
      p.width_max = 10.0;
      p.width_min = 1e-4;
      REQUIRE(nf.configure(p).ok());
      const double s = feed_gaussian(nf, rng, sigma, 15 * 64 + 5);
      REQUIRE(nf.ready());
      sum += s / sigma;
      worst = std::max(worst, std::abs(s / sigma - 1.0));
      REQUIRE(same_value(nf.width(), std::min(std::max(3.0 * s, p.width_min), p.width_max)));
    }
    CHECK(sum / seeds == Approx(1.0).epsilon(0.01));
    CHECK(worst < 0.15);
  }
}

TEST_CASE("NoiseFloor: the width is c sigma within its bounds, initial_width before it is ready",
          "[noise_floor]") {
  NoiseFloorParams<double> p;
  p.block_samples = 4;
  p.blocks_needed = 3;
  p.hold_samples = 0;
  p.initial_width = 0.03;
  NoiseFloor<double, 5> nf;
  REQUIRE(nf.configure(p).ok());
  // |e| = 0.01 constant: every block mean 0.01, sigma = sqrt(pi/2) 0.01 exactly.
  for (int i = 0; i < 11; ++i) {
    nf.update(i % 2 ? 0.01 : -0.01, 0.0);
    CHECK_FALSE(nf.ready());
    CHECK(same_value(nf.width(), 0.03));
  }
  nf.update(0.01, 0.0);  // the third block
  REQUIRE(nf.ready());
  CHECK(nf.sigma() == Approx(0.01 * std::sqrt(M_PI / 2.0)).epsilon(1e-14));
  CHECK(nf.width() == Approx(3.0 * 0.01 * std::sqrt(M_PI / 2.0)).epsilon(1e-14));
  // Tiny error: the width stops at width_min; large: at width_max.
  for (int i = 0; i < 40; ++i) nf.update(1e-6, 0.0);
  CHECK(same_value(nf.width(), p.width_min));
  for (int i = 0; i < 40; ++i) nf.update(10.0, 0.0);
  CHECK(same_value(nf.width(), p.width_max));
  // The median of an even count is the mean of the middle two: blocks 1, 2, 3, 4 (count 4 of 5).
  nf.reset();
  for (double m : {4.0, 1.0, 3.0, 2.0})
    for (int i = 0; i < 4; ++i) nf.update(m * 1e-3, 0.0);
  CHECK(nf.blocks() == 4);
  CHECK(nf.sigma() == Approx(2.5e-3 * std::sqrt(M_PI / 2.0)).epsilon(1e-14));
}

TEST_CASE("NoiseFloor: outliers and a step manoeuvre do not move it", "[noise_floor]") {
  std::mt19937 rng(5);
  NoiseFloor<double> a, b;
  REQUIRE(a.configure({}).ok());
  REQUIRE(b.configure({}).ok());
  std::normal_distribution<double> g(0.0, 0.05);
  for (int i = 0; i < 2000; ++i) {
    const double e = g(rng);
    a.update(e, 0.0);
    b.update(e, 0.0);
  }
  REQUIRE(a.ready());
  const double sigma0 = a.sigma();
  // Outliers: one sample of 50 sigma in each of 5 of the next 15 blocks. The 5 blocks' means grow
  // by 2.5/64 = 0.039 (about the floor itself); the median of 15 moves by less than two blocks'
  // spread.
  for (int i = 0; i < 15 * 64; ++i) a.update(g(rng) + (i % 192 == 7 ? 2.5 : 0.0), 0.0);
  CHECK(a.sigma() == Approx(sigma0).epsilon(0.12));
  CHECK(a.sigma() < 1.3 * 0.05);
  // A step manoeuvre: 2 s at 800 Hz of a 1 rad/s set-point with a large error, then its decay.
  // While the set-point is not quiet nothing moves (bit for bit); the hold skips the start of the
  // decay, and the estimate after is that of the noise.
  const double before_sigma = b.sigma(), before_width = b.width();
  for (int i = 0; i < 1600; ++i) {
    b.update(0.8 * std::exp(-i / 80.0) + g(rng), 1.0);
    REQUIRE(same_value(b.sigma(), before_sigma));
    REQUIRE(same_value(b.width(), before_width));
  }
  for (int i = 0; i < 4000; ++i) b.update(0.3 * std::exp(-i / 16.0) + g(rng), 0.0);
  CHECK(b.sigma() == Approx(0.05).epsilon(0.12));
  // The same manoeuvre misread as noise (always quiet) moves it far: the test can fail.
  NoiseFloor<double> c;
  NoiseFloorParams<double> always;
  always.quiet_setpoint = std::numeric_limits<double>::infinity();
  REQUIRE(c.configure(always).ok());
  for (int i = 0; i < 1600; ++i) c.update(0.8 * std::exp(-i / 800.0) + g(rng), 1.0);
  CHECK(c.sigma() > 3.0 * 0.05);
}

TEST_CASE("NoiseFloor: a non-finite sample leaves the state bit-identical", "[noise_floor]") {
  std::mt19937 rng(9);
  std::normal_distribution<float> g(0.f, 0.05f);
  NoiseFloor<float> a, b;
  REQUIRE(a.configure({}).ok());
  REQUIRE(b.configure({}).ok());
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < 5000; ++i) {
    const float e = g(rng);
    if (i % 37 == 3) {
      const NoiseFloor<float> copy = b;
      b.update(i % 2 ? nan : inf, 0.f);
      b.update(0.01f, i % 3 ? nan : -inf);
      REQUIRE(std::memcmp(&copy, &b, sizeof b) == 0);
    }
    a.update(e, 0.f);
    b.update(e, 0.f);
    REQUIRE(std::memcmp(&a, &b, sizeof a) == 0);
  }
  CHECK(a.ready());
}

TEST_CASE("NoiseFloor: bad parameters are rejected by name and change nothing", "[noise_floor]") {
  const auto rejects = [](auto change, const char* field) {
    CAPTURE(field);
    NoiseFloor<double> nf;
    NoiseFloorParams<double> good;
    good.c = 2.0;
    REQUIRE(nf.configure(good).ok());
    NoiseFloorParams<double> p = good;
    change(p);
    const ConfigError e = nf.configure(p);
    CHECK_FALSE(e.ok());
    CHECK(std::string(e.parameter) == field);
    CHECK(same_value(nf.params().c, 2.0));
    const auto inv = schema::validate(p);
    if (inv) CHECK(std::string(inv.path.c_str()) == field);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rejects([](auto& p) { p.c = 0.0; }, "c");
  rejects([=](auto& p) { p.c = nan; }, "c");
  rejects([](auto& p) { p.width_min = 0.0; }, "width_min");
  rejects([](auto& p) { p.width_max = 0.001; }, "width_max");  // below width_min 0.005
  rejects([](auto& p) { p.initial_width = 1.0; }, "initial_width");
  rejects([](auto& p) { p.quiet_setpoint = -1.0; }, "quiet_setpoint");
  rejects([=](auto& p) { p.quiet_setpoint = nan; }, "quiet_setpoint");
  rejects([](auto& p) { p.block_samples = 0; }, "block_samples");
  rejects([](auto& p) { p.hold_samples = -1; }, "hold_samples");
  rejects([](auto& p) { p.blocks_needed = 0; }, "blocks_needed");
  rejects([](auto& p) { p.blocks_needed = 16; }, "blocks_needed");  // more than Blocks = 15
  CHECK_FALSE(schema::validate(NoiseFloorParams<double>{}));
}
