// Deadzones 𝒩₁, 𝒩₂, 𝒩₃ (docs/algorithm.md §6.1): hand values, continuity and slope at the knots, odd symmetry,
// the paper's typos shown and not reproduced, parameter validation.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "rcac/core/deadzone.hpp"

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
