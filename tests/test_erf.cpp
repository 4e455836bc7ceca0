// rcac::erf(float) (include/rcac/core/erf.hpp) against std::erf in double: the error in units in the
// last place of the float nearest to the true value, over every 97th float in [0, 1) and their
// negatives (the polynomial's range), plus the floats below the seam at |x| = 1, where std::erf takes
// over, and the special values.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "rcac/core/erf.hpp"

namespace {

float from_bits(std::uint32_t b) {
  float x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}
std::uint32_t to_bits(float x) {
  std::uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// |f − r| in units of the spacing of floats at r (the spacing above |float(r)|).
double ulp_error(float f, double r) {
  const float rf = std::fabs(static_cast<float>(r));
  const double spacing = static_cast<double>(std::nextafter(rf, 2.0f) - rf);
  return std::fabs(static_cast<double>(f) - r) / spacing;
}

}  // namespace

TEST_CASE("float erf below 1: within 2 ulp of erf, odd bit for bit", "[erf]") {
  double worst = 0.0;
  float worst_x = 0.0f;
  int not_odd = 0;
  const std::uint32_t last = to_bits(std::nextafter(1.0f, 0.0f));
  for (std::uint32_t b = 0; b <= last; b += 97) {
    const float x = from_bits(b);
    const float f = rcac::erf(x);
    const double e = ulp_error(f, std::erf(static_cast<double>(x)));
    if (e > worst) {
      worst = e;
      worst_x = x;
    }
    not_odd += to_bits(rcac::erf(-x)) != to_bits(-f);
  }
  CAPTURE(worst_x);
  CHECK(worst <= 2.0);
  CHECK(not_odd == 0);
  // Small arguments keep their relative accuracy down to the subnormals; erf(±0) = ±0.
  for (float x : {1e-30f, 1e-20f, 1e-10f, 1e-5f, std::numeric_limits<float>::denorm_min()}) {
    CAPTURE(x);
    CHECK(ulp_error(rcac::erf(x), std::erf(static_cast<double>(x))) <= 2.0);
  }
  CHECK(to_bits(rcac::erf(0.0f)) == to_bits(0.0f));
  CHECK(to_bits(rcac::erf(-0.0f)) == to_bits(-0.0f));
}

TEST_CASE("float erf from 1 on is std::erf", "[erf]") {
  for (float x : {1.0f, std::nextafter(1.0f, 2.0f), 1.7f, 3.0f, 3.92f, 5.0f, 1e10f,
                  std::numeric_limits<float>::max(), std::numeric_limits<float>::infinity()}) {
    CAPTURE(x);
    CHECK(to_bits(rcac::erf(x)) == to_bits(std::erf(x)));
    CHECK(to_bits(rcac::erf(-x)) == to_bits(std::erf(-x)));
  }
  // The 64 floats below the seam: within 2 ulp (the sweep above takes every 97th), so the change of
  // method at 1 moves erf by no more than that. (Neither method is monotone float by float: each can
  // round one way at one float and the other way at the next; the maps' monotonicity on a grid is
  // tested in test_normalization.)
  float x = 1.0f;
  for (int i = 0; i < 64; ++i) {
    x = std::nextafter(x, 0.0f);
    CAPTURE(x);
    CHECK(ulp_error(rcac::erf(x), std::erf(static_cast<double>(x))) <= 2.0);
  }
}

TEST_CASE("float erf: special values", "[erf]") {
  CHECK(std::isnan(rcac::erf(std::numeric_limits<float>::quiet_NaN())));
  CHECK(std::isnan(rcac::erf(-std::numeric_limits<float>::quiet_NaN())));
  CHECK(to_bits(rcac::erf(-std::numeric_limits<float>::infinity())) == to_bits(-1.0f));
}

TEST_CASE("double erf is std::erf", "[erf]") {
  for (double x : {-3.0, -0.5, 0.0, 1e-9, 0.7, 2.5, 6.0}) {
    const double a = rcac::erf(x), b = std::erf(x);
    CHECK(std::memcmp(&a, &b, sizeof a) == 0);
  }
}
