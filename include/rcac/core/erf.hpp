// erf for the per-step paths: the erf normalisation (docs/algorithm.md §6.2) flown on the rate and velocity
// loops. In single precision and for |x| < 1, which is where a loop's normalised error spends most of
// its time, rcac evaluates its own polynomial: no division and no libm call, where newlib's erff
// spends its time around a division (docs/benchmarks.md). Beyond |x| = 1 and in double precision,
// std::erf.
//
//     |x| < 1    erf(x) = x + x · R(x²),   R = P − 1,  P of degree 6 ≈ erf(√t)/√t on t ∈ [0, 1]
//
// P is the Chebyshev interpolant computed to 40 digits by scripts/fit_erf.py (fit error 1.2e−9,
// relative); the −1 keeps the rounding of the small R far below the spacing of erf's floats, and R
// is evaluated in Estrin's scheme (a dependency chain three multiply-adds deep instead of six).
// Against std::erf in double over every 97th float in [0, 1) and their negatives
// (tests/test_erf.cpp): within 2 units in the last place (over every float below 1: at most 1.28
// with SSE2, 1.04 with FMA contraction), odd bit for bit, NaN gives NaN. Not monotone float by float
// (one float can round up and the next down); monotone on test_normalization's grid.
//
// Not used beyond |x| = 1: a polynomial for erf there has to sum terms ≈ 10⁵ times larger than the
// tail's erfc, and its rounding noise then makes the map non-monotone where erf nears 1 (a polynomial
// of degree 14 on [1, 3.92] was tried: it failed test_normalization's monotonicity check at 3.8).
#pragma once

#include <cmath>

namespace rcac {

namespace detail {
// R(t) = P(t) − 1, t = x², lowest degree first (scripts/fit_erf.py).
inline constexpr float kErfR[7] = {1.283791658e-01f,  -3.761262667e-01f, 1.128359472e-01f,
                                   -2.685421201e-02f, 5.189087423e-03f,  -8.016864287e-04f,
                                   7.875875063e-05f};
}  // namespace detail

/// erf in single precision (see the header comment).
inline float erf(float x) noexcept {
  if (!(std::fabs(x) < 1.0f)) return std::erf(x);  // also ±inf and NaN
  const float* r = detail::kErfR;
  const float t = x * x, t2 = t * t, t4 = t2 * t2;
  const float rt = (r[0] + r[1] * t) + t2 * (r[2] + r[3] * t) + t4 * ((r[4] + r[5] * t) + t2 * r[6]);
  return x + x * rt;
}

/// std::erf: the double-precision paths keep libm's.
inline double erf(double x) noexcept { return std::erf(x); }

}  // namespace rcac
