// Digital PID regressors (docs/algorithm.md §6.3): hand-computed sequences per kind with and without feedforward,
// integrator clamp, reset, and non-finite inputs that must leave the state untouched.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>

#include "rcac/core/regressor.hpp"

using rcac::ErrorCode;
using rcac::PidRegressor;
using rcac::RegressorKind;

namespace {

template <class S>
bool same_value(S a, S b) {
  return !(a < b) && !(b < a);
}

// Sizes and entry order are part of the interface: θ's meaning depends on them.
using P = PidRegressor<float, RegressorKind::P>;
using PI = PidRegressor<float, RegressorKind::PI>;
using PD = PidRegressor<float, RegressorKind::PD>;
using PID = PidRegressor<float, RegressorKind::PID>;
using PIDff = PidRegressor<double, RegressorKind::PID, true>;
using PIff = PidRegressor<double, RegressorKind::PI, true>;
static_assert(P::size == 1 && PI::size == 2 && PD::size == 2 && PID::size == 3, "sizes");
static_assert(PidRegressor<float, RegressorKind::P, true>::size == 2 && PIff::size == 3 && PIDff::size == 4,
              "sizes with feedforward");
static_assert(PID::index_error == 0 && PID::index_integral == 1 && PID::index_derivative == 2, "PID order");
static_assert(PD::index_derivative == 1 && PD::index_integral == -1, "PD order");
static_assert(PIDff::index_feedforward == 3 && PIff::index_feedforward == 2, "feedforward is last");
static_assert(P::index_feedforward == -1, "no feedforward entry");
static_assert(PID::Row::ColsAtCompileTime == 3 && PID::Row::RowsAtCompileTime == 1, "phi is a row");

// Δt = 0.5 and small integers keep every value exact in float, so sequences compare exactly.
constexpr double kE[] = {1, 2, -1, 4};
constexpr double kR[] = {10, 20, 30, 40};
// By hand: γ = 0, 0 + 1·0.5, 0.5 + 2·0.5, 1.5 − 1·0.5; Δe = 0 (start-up), 1, −3, 5.
constexpr double kGamma[] = {0, 0.5, 1.5, 1.0};
constexpr double kDelta[] = {0, 1, -3, 5};

template <class Reg>
void check_sequence(bool with_integral, bool with_derivative) {
  using S = typename Reg::scalar_type;
  Reg reg;
  REQUIRE(reg.configure({S(0.5), S(10)}).ok());
  for (int k = 0; k < 4; ++k) {
    typename Reg::Row phi;
    if constexpr (Reg::has_feedforward) {
      phi = reg.step(static_cast<S>(kE[k]), static_cast<S>(kR[k]));
    } else {
      phi = reg.step(static_cast<S>(kE[k]));
    }
    CAPTURE(k, phi);
    // Expected row, assembled independently of the index constants.
    S expect[4];
    int n = 0;
    expect[n++] = static_cast<S>(kE[k]);
    if (with_integral) expect[n++] = static_cast<S>(kGamma[k]);
    if (with_derivative) expect[n++] = static_cast<S>(kDelta[k]);
    if (Reg::has_feedforward) expect[n++] = static_cast<S>(kR[k]);
    REQUIRE(n == Reg::size);
    for (int i = 0; i < n; ++i) CHECK(same_value(phi(i), expect[i]));
  }
}

}  // namespace

TEST_CASE("regressor sequences by hand, every kind, with and without feedforward", "[regressor]") {
  check_sequence<PidRegressor<float, RegressorKind::P>>(false, false);
  check_sequence<PidRegressor<float, RegressorKind::PI>>(true, false);
  check_sequence<PidRegressor<float, RegressorKind::PD>>(false, true);
  check_sequence<PidRegressor<float, RegressorKind::PID>>(true, true);
  check_sequence<PidRegressor<double, RegressorKind::P>>(false, false);
  check_sequence<PidRegressor<double, RegressorKind::PI>>(true, false);
  check_sequence<PidRegressor<double, RegressorKind::PD>>(false, true);
  check_sequence<PidRegressor<double, RegressorKind::PID>>(true, true);
  check_sequence<PidRegressor<float, RegressorKind::P, true>>(false, false);
  check_sequence<PidRegressor<float, RegressorKind::PI, true>>(true, false);
  check_sequence<PidRegressor<double, RegressorKind::PD, true>>(false, true);
  check_sequence<PidRegressor<double, RegressorKind::PID, true>>(true, true);
}

TEMPLATE_TEST_CASE("regressor integrator uses dt and the previous error", "[regressor]", float, double) {
  using S = TestType;
  PidRegressor<S, RegressorKind::PI> reg;
  REQUIRE(reg.configure({S(0.01), S(100)}).ok());
  double gamma = 0, prev = 0;
  for (int k = 0; k < 200; ++k) {
    const double e = std::sin(0.1 * k);
    const auto phi = reg.step(static_cast<S>(e));
    gamma += prev * 0.01;  // γ_k = γ_{k−1} + e_{k−1}Δt, in double
    prev = static_cast<double>(static_cast<S>(e));
    CAPTURE(k);
    CHECK(static_cast<double>(phi(1)) == Approx(gamma).margin(1e-5));
    CHECK(static_cast<double>(reg.integral()) == Approx(gamma).margin(1e-5));
  }
}

TEMPLATE_TEST_CASE("regressor integrator is clamped to +-integrator_limit without windup", "[regressor]",
                   float, double) {
  using S = TestType;
  PidRegressor<S, RegressorKind::PID> reg;
  REQUIRE(reg.configure({S(1), S(1.25)}).ok());
  const double e[] = {1, 1, 1, 1, -5, -5, 0.5, 0.5};
  // γ = 0, 1, clamp(2), clamp(2.25), clamp(2.25), clamp(−3.75), clamp(−6.25), −1.25 + 0.5.
  const double gamma[] = {0, 1, 1.25, 1.25, 1.25, -1.25, -1.25, -0.75};
  for (int k = 0; k < 8; ++k) {
    const auto phi = reg.step(static_cast<S>(e[k]));
    CAPTURE(k);
    CHECK(same_value(phi(1), static_cast<S>(gamma[k])));
    CHECK(std::abs(reg.integral()) <= S(1.25));
  }
}

TEMPLATE_TEST_CASE("regressor reset returns to the start-up state", "[regressor]", float, double) {
  using S = TestType;
  PidRegressor<S, RegressorKind::PID, true> reg, fresh;
  REQUIRE(reg.configure({S(0.5), S(10)}).ok());
  REQUIRE(fresh.configure({S(0.5), S(10)}).ok());
  for (int k = 0; k < 5; ++k) (void)reg.step(S(3), S(1));
  CHECK(reg.integral() > S(0));
  reg.reset();
  CHECK(same_value(reg.integral(), S(0)));
  CHECK(same_value(reg.previous_error(), S(0)));
  for (int k = 0; k < 4; ++k) {
    const auto a = reg.step(static_cast<S>(kE[k]), S(2));
    const auto b = fresh.step(static_cast<S>(kE[k]), S(2));
    for (int i = 0; i < 4; ++i) CHECK(same_value(a(i), b(i)));
  }
  reg.reset();
  const auto first = reg.step(S(7), S(0));
  CHECK(same_value(first(1), S(0)));           // γ₀ = 0
  CHECK(same_value(first(2), S(0)));           // Δe₀ = 0: no derivative kick after reset
  CHECK(same_value(reg.params().dt, S(0.5)));  // reset keeps the configuration
}

TEMPLATE_TEST_CASE("regressor: non-finite input is passed on and leaves the state untouched", "[regressor]",
                   float, double) {
  using S = TestType;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();

  PidRegressor<S, RegressorKind::PID> reg, twin;
  REQUIRE(reg.configure({S(0.5), S(10)}).ok());
  REQUIRE(twin.configure({S(0.5), S(10)}).ok());
  (void)reg.step(S(1));
  (void)twin.step(S(1));
  (void)reg.step(S(2));
  (void)twin.step(S(2));
  const S gamma = reg.integral(), prev = reg.previous_error();
  for (S bad : {nan, inf, -inf}) {
    const auto phi = reg.step(bad);
    CAPTURE(bad, phi);
    CHECK_FALSE(rcac::all_finite(phi));
    CHECK_FALSE(rcac::all_finite(phi(0)));
    CHECK(same_value(reg.integral(), gamma));
    CHECK(same_value(reg.previous_error(), prev));
  }
  // The bad samples are skipped: the sequence continues exactly as the twin's, which never saw them.
  for (S e : {S(-1), S(4)}) {
    const auto a = reg.step(e), b = twin.step(e);
    for (int i = 0; i < 3; ++i) CHECK(same_value(a(i), b(i)));
  }

  // A non-finite first sample: e carries it although Δe₀ is 0 by convention.
  PidRegressor<S, RegressorKind::PD> pd;
  CHECK_FALSE(rcac::all_finite(pd.step(nan)));
  const auto after = pd.step(S(3));
  CHECK(same_value(after(1), S(0)));  // still the start-up step

  // Feedforward: a non-finite set point is rejected the same way.
  PidRegressor<S, RegressorKind::PI, true> ff;
  REQUIRE(ff.configure({S(0.5), S(10)}).ok());
  (void)ff.step(S(2), S(1));
  const S g = ff.integral();
  const auto phi = ff.step(S(1), nan);
  CHECK(std::isnan(phi(2)));
  CHECK(same_value(ff.integral(), g));
  CHECK(same_value(ff.previous_error(), S(2)));
  const auto next = ff.step(S(1), S(1));
  CHECK(same_value(next(1), S(1)));  // γ = 0 + 2·0.5, as if the bad sample never came
}

TEMPLATE_TEST_CASE("regressor parameters are validated and named", "[regressor]", float, double) {
  using S = TestType;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  PidRegressor<S, RegressorKind::PI> reg;
  CHECK(reg.configure({}).ok());  // the defaults are valid
  REQUIRE(reg.configure({S(0.5), S(2)}).ok());
  struct Bad {
    S dt, limit;
    ErrorCode code;
    const char* name;
  };
  const Bad bads[] = {
      {S(0), S(1), ErrorCode::not_positive, "dt"},
      {S(-0.01), S(1), ErrorCode::not_positive, "dt"},
      {nan, S(1), ErrorCode::non_finite, "dt"},
      {inf, S(1), ErrorCode::non_finite, "dt"},
      {S(0.01), S(0), ErrorCode::not_positive, "integrator_limit"},
      {S(0.01), S(-1), ErrorCode::not_positive, "integrator_limit"},
      {S(0.01), inf, ErrorCode::non_finite, "integrator_limit"},
      {S(0.01), nan, ErrorCode::non_finite, "integrator_limit"},
  };
  for (const Bad& b : bads) {
    const auto err = reg.configure({b.dt, b.limit});
    CAPTURE(b.dt, b.limit);
    CHECK(err.code == b.code);
    CHECK(std::strcmp(err.parameter, b.name) == 0);
  }
  CHECK(std::strcmp(reg.configure({S(0), S(1)}).message, "must be > 0") == 0);
  CHECK(same_value(reg.params().dt, S(0.5)));
  CHECK(same_value(reg.params().integrator_limit, S(2)));
}
