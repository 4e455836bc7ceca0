// The per-step helpers of core/numeric.hpp: all_finite, clamp_abs and clamp_abs_ordered, whose
// minNum/maxNum form (detail::clamp_abs_minmax, what the Cortex-M7 runs) is checked here directly,
// since on this host clamp_abs_ordered is clamp_abs itself.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "rcac/core/numeric.hpp"

TEMPLATE_TEST_CASE("clamp_abs and its minNum/maxNum form agree on every non-NaN input", "[numeric]", float,
                   double) {
  using S = TestType;
  const S inf = std::numeric_limits<S>::infinity();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 2000; ++i) {
    const S x = static_cast<S>(u(rng)), limit = static_cast<S>(std::abs(u(rng)));
    const S a = rcac::clamp_abs(x, limit), b = rcac::detail::clamp_abs_minmax(x, limit);
    const S c = rcac::clamp_abs_ordered(x, limit);
    CAPTURE(x, limit);
    CHECK((!(a < b) && !(b < a)));
    CHECK((!(a < c) && !(c < a)));
    CHECK(std::abs(a) <= limit);
    if (std::abs(x) <= limit) CHECK((!(a < x) && !(x < a)));
  }
  for (S x : {inf, -inf, S(0), -S(0), std::numeric_limits<S>::max()}) {
    CAPTURE(x);
    CHECK(!(rcac::detail::clamp_abs_minmax(x, S(2)) < rcac::clamp_abs(x, S(2))));
    CHECK(!(rcac::clamp_abs(x, S(2)) < rcac::detail::clamp_abs_minmax(x, S(2))));
  }
  CHECK(rcac::detail::clamp_abs_minmax(inf, S(2)) <= S(2));
  CHECK(rcac::detail::clamp_abs_minmax(-inf, S(2)) >= S(-2));
  CHECK(rcac::detail::clamp_abs_minmax(S(5), inf) > S(4));  // an infinite limit clamps nothing
  // clamp_abs passes NaN through (callers rely on it to see a failed input downstream).
  CHECK(std::isnan(rcac::clamp_abs(std::numeric_limits<S>::quiet_NaN(), S(1))));
}

TEMPLATE_TEST_CASE("all_finite: one NaN test covers NaN and both infinities", "[numeric]", float, double) {
  using S = TestType;
  const S inf = std::numeric_limits<S>::infinity(), nan = std::numeric_limits<S>::quiet_NaN();
  CHECK(rcac::all_finite(S(1)));
  CHECK(rcac::all_finite(std::numeric_limits<S>::max()));
  CHECK(!rcac::all_finite(inf));
  CHECK(!rcac::all_finite(-inf));
  CHECK(!rcac::all_finite(nan));
  Eigen::Matrix<S, 3, 1> v(S(1), std::numeric_limits<S>::max(), -std::numeric_limits<S>::max());
  CHECK(rcac::all_finite(v));  // the products are 0: no overflow in the sum
  v(1) = inf;
  CHECK(!rcac::all_finite(v));
}
