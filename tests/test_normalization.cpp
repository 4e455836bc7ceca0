// Error normalisations (docs/algorithm.md §6.2): slope ν at 0, bound μ, odd, monotone, agreement with the formulas
// evaluated directly in double, composition with a deadzone, parameter validation.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "rcac/core/deadzone.hpp"
#include "rcac/core/normalization.hpp"

using namespace rcac;

namespace {

template <class S>
bool same_value(S a, S b) {
  return !(a < b) && !(b < a);
}

constexpr double kPi = 3.14159265358979323846;

// The formulas as written in docs/algorithm.md §6.2 (atan: corrected prefactor 2μ/π), straight from μ, ν, in double:
// an evaluation independent of the k/c factoring in the header.
template <class S>
double reference(const RationalNormalization<S>&, double mu, double nu, double z) {
  return mu * nu * z / (mu + nu * std::abs(z));
}
template <class S>
double reference(const AtanNormalization<S>&, double mu, double nu, double z) {
  return 2.0 * mu / kPi * std::atan(kPi * nu * z / (2.0 * mu));
}
template <class S>
double reference(const AlgebraicNormalization<S>&, double mu, double nu, double z) {
  return mu * nu * z / std::sqrt(mu * mu + nu * nu * z * z);
}
template <class S>
double reference(const TanhNormalization<S>&, double mu, double nu, double z) {
  return mu * std::tanh(nu * z / mu);
}
template <class S>
double reference(const ErfNormalization<S>&, double mu, double nu, double z) {
  return mu * std::erf(std::sqrt(kPi) * nu * z / (2.0 * mu));
}

struct MuNu {
  double mu, nu;
};
const MuNu kParams[] = {{1.0, 1.1}, {0.2, 5.0}, {3.0, 0.5}, {1.0, 1.0}};

template <class Map>
Map make(double mu, double nu) {
  using S = typename Map::scalar_type;
  Map g;
  const auto err = g.configure({static_cast<S>(mu), static_cast<S>(nu)});
  REQUIRE(err.ok());
  return g;
}

template <class Map>
double eval(const Map& g, double z) {
  using S = typename Map::scalar_type;
  return static_cast<double>(g(static_cast<S>(z)));
}

}  // namespace

// (TEMPLATE_PRODUCT_TEST_CASE trips -Wsign-conversion inside Catch2 2.13, so the product is spelled out.)
#define RCAC_NORMALIZATIONS                                                                     \
  RationalNormalization<float>, RationalNormalization<double>, AtanNormalization<float>,        \
      AtanNormalization<double>, AlgebraicNormalization<float>, AlgebraicNormalization<double>, \
      TanhNormalization<float>, TanhNormalization<double>, ErfNormalization<float>, ErfNormalization<double>
#define RCAC_NORMALIZATIONS_DOUBLE                                                          \
  RationalNormalization<double>, AtanNormalization<double>, AlgebraicNormalization<double>, \
      TanhNormalization<double>, ErfNormalization<double>

TEMPLATE_TEST_CASE("normalisation has slope nu at 0", "[normalization]", RCAC_NORMALIZATIONS) {
  for (const MuNu& p : kParams) {
    const TestType g = make<TestType>(p.mu, p.nu);
    // The rational map's curvature jumps at 0, so the central quotient is only O(h) there: keep h small.
    const double h = 1e-5 * p.mu / p.nu;
    const double q = (eval(g, h) - eval(g, -h)) / (2.0 * h);
    CAPTURE(p.mu, p.nu, q);
    CHECK(q == Approx(p.nu).epsilon(2e-4));
    CHECK(static_cast<double>(g.derivative(0)) == Approx(p.nu).epsilon(1e-6));
  }
}

TEMPLATE_TEST_CASE("normalisation matches its formula", "[normalization]", RCAC_NORMALIZATIONS) {
  using S = typename TestType::scalar_type;
  const double rel = std::is_same<S, float>::value ? 2e-6 : 1e-13;
  for (const MuNu& p : kParams) {
    const TestType g = make<TestType>(p.mu, p.nu);
    for (double w : {-40.0, -3.0, -1.0, -0.3, -1e-3, 0.0, 1e-4, 0.05, 0.5, 1.0, 2.0, 7.0, 100.0}) {
      const double z = static_cast<double>(static_cast<S>(w * p.mu / p.nu));
      CAPTURE(p.mu, p.nu, z);
      const double expect = reference(g, p.mu, p.nu, z);
      CHECK(eval(g, z) == Approx(expect).epsilon(rel).margin(rel * p.mu));
    }
  }
}

TEMPLATE_TEST_CASE("normalisation is bounded by mu and tends to it", "[normalization]", RCAC_NORMALIZATIONS) {
  using S = typename TestType::scalar_type;
  const S inf = std::numeric_limits<S>::infinity();
  for (const MuNu& p : kParams) {
    const TestType g = make<TestType>(p.mu, p.nu);
    const S mu = static_cast<S>(p.mu);
    CAPTURE(p.mu, p.nu);
    // Strictly inside the bound while the output is still resolvable from μ.
    for (int i = 0; i <= 300; ++i) {
      const double z = 0.01 * i * p.mu / p.nu;
      CAPTURE(z);
      CHECK(std::abs(g(static_cast<S>(z))) < mu);
      CHECK(std::abs(g(static_cast<S>(-z))) < mu);
    }
    // Never beyond it, however large z (including values whose square or product overflows).
    for (S z : {S(1e3), S(1e8), S(1e19), S(1e30), std::numeric_limits<S>::max()}) {
      CAPTURE(z);
      CHECK(std::abs(g(z)) <= mu);
      CHECK(std::abs(g(-z)) <= mu);
      CHECK(g(z) > S(0.99) * mu);
    }
    // → μ: the rational map is the slowest, with μ − g = μ/(1 + w).
    const double far = 1e6 * p.mu / p.nu;
    CHECK(std::abs(eval(g, far) - p.mu) <= 2e-6 * p.mu);
    CHECK(std::abs(eval(g, -far) + p.mu) <= 2e-6 * p.mu);
    (void)inf;
  }
}

TEMPLATE_TEST_CASE("normalisation is odd and monotone", "[normalization]", RCAC_NORMALIZATIONS) {
  using S = typename TestType::scalar_type;
  const TestType g = make<TestType>(1.0, 1.1);
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  for (int i = 0; i < 3000; ++i) {
    const S z = static_cast<S>(u(rng));
    CAPTURE(z);
    CHECK(same_value(g(-z), -g(z)));
  }
  S prev = g(S(-8));
  for (int i = -7999; i <= 8000; ++i) {
    const S z = S(0.001) * static_cast<S>(i);
    const S y = g(z);
    CAPTURE(z);
    CHECK(y >= prev);
    prev = y;
  }
  CHECK(g(S(0.5)) > g(S(0.25)));  // strictly increasing where it is resolvable
}

TEMPLATE_TEST_CASE("normalisation derivative matches difference quotients", "[normalization]",
                   RCAC_NORMALIZATIONS_DOUBLE) {
  const TestType g = make<TestType>(0.7, 2.0);
  for (double z : {-1.0, -0.2, 0.1, 0.35, 2.0}) {
    const double h = 1e-6;
    CAPTURE(z);
    CHECK(g.derivative(z) == Approx((g(z + h) - g(z - h)) / (2 * h)).epsilon(1e-6).margin(1e-8));
  }
}

TEMPLATE_TEST_CASE("normalisation passes non-finite input through", "[normalization]", RCAC_NORMALIZATIONS) {
  using S = typename TestType::scalar_type;
  const TestType g = make<TestType>(1.0, 1.1);
  const S inf = std::numeric_limits<S>::infinity();
  CHECK(std::isnan(g(std::numeric_limits<S>::quiet_NaN())));
  CHECK(same_value(g(inf), inf));  // not μ: the updater must see the failed input
  CHECK(same_value(g(-inf), -inf));
}

TEMPLATE_TEST_CASE("normalisation parameters are validated and named", "[normalization]",
                   RCAC_NORMALIZATIONS) {
  using S = typename TestType::scalar_type;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  TestType g = make<TestType>(2.0, 0.5);
  struct Bad {
    S mu, nu;
    ErrorCode code;
    const char* name;
  };
  const S big = static_cast<S>(std::sqrt(static_cast<double>(std::numeric_limits<S>::max())) * 10.0);
  const Bad bads[] = {
      {S(0), S(1), ErrorCode::not_positive, "mu"},      {S(-1), S(1), ErrorCode::not_positive, "mu"},
      {nan, S(1), ErrorCode::non_finite, "mu"},         {inf, S(1), ErrorCode::non_finite, "mu"},
      {S(1), S(0), ErrorCode::not_positive, "nu"},      {S(1), S(-2), ErrorCode::not_positive, "nu"},
      {S(1), nan, ErrorCode::non_finite, "nu"},         {S(1), -inf, ErrorCode::non_finite, "nu"},
      {S(1) / big, big, ErrorCode::out_of_range, "nu"},  // ν/μ overflows
  };
  for (const Bad& b : bads) {
    CAPTURE(b.mu, b.nu);
    const auto err = g.configure({b.mu, b.nu});
    CHECK(err.code == b.code);
    CHECK(std::strcmp(err.parameter, b.name) == 0);
  }
  const auto err = g.configure({S(-1), S(1)});
  CHECK(std::strcmp(err.message, "must be > 0") == 0);
  // Rejections leave the last valid map in place.
  CHECK(same_value(g.params().mu, S(2)));
  CHECK(std::abs(eval(g, 0.001) - 0.0005) < 1e-6);
}

TEMPLATE_TEST_CASE("normalisation default state is valid", "[normalization]", RCAC_NORMALIZATIONS) {
  using S = typename TestType::scalar_type;
  const TestType g;  // μ = ν = 1
  CHECK(std::abs(eval(g, 1e-5) - 1e-5) < 1e-8);
  CHECK(std::abs(g(S(1e6))) <= S(1));
  CHECK(g(S(1e6)) > S(0.99));
}

TEST_CASE("the arctangent form as first printed has the wrong slope and bound", "[normalization]") {
  const double mu = 0.5, nu = 2.0, h = 1e-6;
  auto printed = [&](double z) { return 2.0 * nu / kPi * std::atan(kPi * nu * z / (2.0 * mu)); };
  const double printed_slope = (printed(h) - printed(-h)) / (2 * h);
  CHECK(printed_slope == Approx(nu * nu / mu).epsilon(1e-6));  // 8, not ν = 2
  CHECK(printed(1e12) == Approx(nu).epsilon(1e-6));            // bound ν, not μ
  AtanNormalization<double> g;
  REQUIRE(g.configure({mu, nu}).ok());
  CHECK((g(h) - g(-h)) / (2 * h) == Approx(nu).epsilon(1e-6));
  CHECK(g(1e12) == Approx(mu).epsilon(1e-6));
}

TEMPLATE_TEST_CASE("normalisation composes with a deadzone", "[normalization]", float, double) {
  using S = TestType;
  ErfNormalization<S> g;
  SmoothDeadzone<S> n3;
  REQUIRE(g.configure({S(1), S(1.1)}).ok());
  REQUIRE(n3.configure({S(0.02), S(0.05)}).ok());
  const auto gn = compose(g, n3);
  static_assert(std::is_same<typename decltype(gn)::scalar_type, S>::value, "");
  for (S z : {S(0), S(0.01), S(-0.02), S(0.03), S(-0.045), S(0.2), S(-3), S(40)}) {
    CAPTURE(z);
    CHECK(same_value(gn(z), g(n3(z))));
  }
  CHECK(same_value(gn(S(0.015)), S(0)));  // the deadzone acts first
  CHECK(std::abs(gn(S(40))) <= S(1));     // then the bound
  // Chain rule at a point on the cubic band.
  const double z = 0.04, h = 1e-6;
  const Composed<ErfNormalization<double>, SmoothDeadzone<double>> gd(
      make<ErfNormalization<double>>(1.0, 1.1), [] {
        SmoothDeadzone<double> d;
        (void)d.configure({0.02, 0.05});
        return d;
      }());
  CHECK(gd.derivative(z) == Approx((gd(z + h) - gd(z - h)) / (2 * h)).epsilon(1e-6));
  // Element-wise over a vector.
  const Eigen::Matrix<S, 4, 1> v(S(0.01), S(0.03), S(-0.5), S(5));
  const Eigen::Matrix<S, 4, 1> w = gn(v);
  // Within an ulp or two, not bit-equal: the compiler may fold erf of a constant with correct rounding
  // while the library's run-time erf is not correctly rounded.
  const double ulps = 4.0 * static_cast<double>(std::numeric_limits<S>::epsilon());
  for (int i = 0; i < 4; ++i)
    CHECK(static_cast<double>(w(i)) == Approx(static_cast<double>(gn(v(i)))).epsilon(ulps));
  // Configurable in place.
  auto gn2 = gn;
  REQUIRE(gn2.outer().configure({S(0.5), S(1)}).ok());
  CHECK(std::abs(gn2(S(40))) <= S(0.5));
}

TEMPLATE_TEST_CASE("run-time normalisation selection matches the concrete maps", "[normalization]", float,
                   double) {
  using S = TestType;
  Normalization<S> n;
  CHECK(n.kind() == NormalizationKind::none);
  CHECK(same_value(n(S(7)), S(7)));
  const S mu = S(0.8), nu = S(1.5);
  const auto rational = make<RationalNormalization<S>>(0.8, 1.5);
  const auto atan = make<AtanNormalization<S>>(0.8, 1.5);
  const auto algebraic = make<AlgebraicNormalization<S>>(0.8, 1.5);
  const auto tanh = make<TanhNormalization<S>>(0.8, 1.5);
  const auto erf = make<ErfNormalization<S>>(0.8, 1.5);
  for (S z : {S(-2), S(-0.1), S(0.3), S(9)}) {
    CAPTURE(z);
    REQUIRE(n.configure({NormalizationKind::rational, mu, nu}).ok());
    CHECK(same_value(n(z), rational(z)));
    REQUIRE(n.configure({NormalizationKind::arctangent, mu, nu}).ok());
    CHECK(same_value(n(z), atan(z)));
    REQUIRE(n.configure({NormalizationKind::algebraic, mu, nu}).ok());
    CHECK(same_value(n(z), algebraic(z)));
    REQUIRE(n.configure({NormalizationKind::tanh, mu, nu}).ok());
    CHECK(same_value(n(z), tanh(z)));
    REQUIRE(n.configure({NormalizationKind::erf, mu, nu}).ok());
    CHECK(same_value(n(z), erf(z)));
  }
  const auto err = n.configure({NormalizationKind::tanh, S(0), nu});
  CHECK(std::strcmp(err.parameter, "mu") == 0);
  CHECK(n.kind() == NormalizationKind::erf);
}
