// The oscillation measure of the quadcopter program (examples/quadcopter/oscillation.hpp) on
// synthetic signals at the rate loop's 400 Hz: white and coloured noise hold no sustained peak; a
// sinusoid appearing at t0 in noise is found at its frequency with onset near t0, and one too weak
// for the threshold is not; a chirp, a short burst, a low-frequency sinusoid and a frequency that
// hops are not sustained peaks.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "oscillation.hpp"

using quadcopter::detect_oscillation;
using quadcopter::Oscillation;
using quadcopter::OscillationParams;

namespace {

constexpr double kFs = 400.0;

std::vector<double> noise(double seconds, unsigned seed, double sigma = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  std::vector<double> x(std::size_t(seconds * kFs));
  for (double& v : x) v = n(rng);
  return x;
}

/// Adds a sinusoid a sin(2 pi f t) over [t0, t1).
void add_sine(std::vector<double>& x, double a, double f, double t0, double t1 = 1e300) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = double(i) / kFs;
    if (t >= t0 && t < t1) x[i] += a * std::sin(2 * M_PI * f * t + 0.3);
  }
}

}  // namespace

TEST_CASE("oscillation measure: white and coloured noise hold no sustained peak", "[oscillation]") {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto white = noise(300, seed);
    const Oscillation o = detect_oscillation(white, kFs);
    INFO("seed " << seed << ": largest window ratio " << o.peak_to_floor);
    CHECK_FALSE(o.detected);
    CHECK(o.peak_to_floor > 1.0);  // it measured something
    // Coloured: first-order low-pass at 15 Hz plus a large slow "manoeuvre" below 2 Hz.
    std::vector<double> c(white.size());
    const double a = std::exp(-2 * M_PI * 15 / kFs);
    double y = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      y = a * y + (1 - a) * white[i];
      c[i] = y + 5.0 * std::sin(2 * M_PI * 0.25 * double(i) / kFs);
    }
    CHECK_FALSE(detect_oscillation(c, kFs).detected);
  }
}

TEST_CASE("oscillation measure: a sinusoid appearing at t0 is found at its frequency, onset near t0",
          "[oscillation]") {
  const OscillationParams p;
  for (const double f : {3.1, 9.3, 47.0, 150.2}) {
    for (const double t0 : {40.0, 231.5}) {
      auto x = noise(300, unsigned(f * 10 + t0));
      add_sine(x, 1.5, f, t0);
      const Oscillation o = detect_oscillation(x, kFs, p);
      INFO("f " << f << " Hz, t0 " << t0 << " s: detected " << o.detected << " at " << o.frequency_hz
                << " Hz, onset " << o.onset_s << " s, ratio " << o.peak_to_floor);
      REQUIRE(o.detected);
      CHECK(std::abs(o.frequency_hz - f) < 0.1);
      CHECK(std::abs(o.onset_s - t0) <= 0.75 * p.window_s);
      CHECK(o.peak_to_floor >= p.threshold);
    }
  }
  // Too weak for the threshold (per-window ratio ~ 190 (a/sigma)^2 ~ 17 < 30): not detected,
  // though it is the largest peak of most windows; a lower threshold finds it.
  auto weak = noise(300, 77);
  add_sine(weak, 0.3, 9.3, 50.0);
  const Oscillation w = detect_oscillation(weak, kFs, p);
  INFO("weak: ratio " << w.peak_to_floor);
  CHECK_FALSE(w.detected);
  OscillationParams low = p;
  low.threshold = 3.0;
  const Oscillation wl = detect_oscillation(weak, kFs, low);
  CHECK(wl.detected);
  CHECK(std::abs(wl.frequency_hz - 9.3) < 0.1);
}

TEST_CASE("oscillation measure: noise through a resonance is flagged only when it is lightly damped",
          "[oscillation]") {
  // y'' + 2 zeta w0 y' + w0^2 y = w0^2 u, u white, w0 = 2 pi 9 Hz (semi-implicit Euler at 400 Hz).
  const auto resonance = [](double zeta, unsigned seed) {
    auto u = noise(300, seed);
    const double w0 = 2 * M_PI * 9.0, dt = 1 / kFs;
    double y = 0, v = 0;
    for (double& s : u) {
      v += dt * (-2 * zeta * w0 * v - w0 * w0 * y + w0 * w0 * s);
      y += dt * v;
      s = y;
    }
    return u;
  };
  for (unsigned seed = 1; seed <= 3; ++seed) {
    CHECK_FALSE(detect_oscillation(resonance(0.3, seed), kFs).detected);  // a healthy loop
    const Oscillation o = detect_oscillation(resonance(0.03, seed), kFs);  // near its limit
    CHECK(o.detected);
    CHECK(std::abs(o.frequency_hz - 9.0) < 0.5);
    CHECK(o.onset_s < 10.0);  // from the start
  }
}

TEST_CASE("oscillation measure: a chirp, a short burst, a low-frequency sine and a hopping tone are not "
          "sustained", "[oscillation]") {
  const OscillationParams p;
  SECTION("chirp 2 -> 100 Hz over 60 s (1.6 Hz/s)") {
    auto x = noise(120, 5);
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double t = double(i) / kFs;
      if (t >= 30 && t < 90) x[i] += 2.0 * std::sin(2 * M_PI * (2.0 * (t - 30) + 0.5 * (98.0 / 60) * (t - 30) * (t - 30)));
    }
    const Oscillation o = detect_oscillation(x, kFs, p);
    INFO("largest window ratio " << o.peak_to_floor);
    CHECK_FALSE(o.detected);
    CHECK(o.peak_to_floor > p.threshold);  // every window sees the tone; none holds it
  }
  SECTION("a 4 s burst at 9 Hz") {
    auto x = noise(120, 6);
    add_sine(x, 1.5, 9.0, 60.0, 64.0);
    const Oscillation o = detect_oscillation(x, kFs, p);
    CHECK_FALSE(o.detected);
    CHECK(o.peak_to_floor > p.threshold);
  }
  SECTION("a large 1 Hz sine (below the low-frequency limit)") {
    auto x = noise(120, 7);
    add_sine(x, 5.0, 1.0, 0.0);
    CHECK_FALSE(detect_oscillation(x, kFs, p).detected);
  }
  SECTION("a tone that hops between 8 and 12 Hz every 5 s") {
    auto x = noise(120, 8);
    for (int k = 0; k < 24; ++k) add_sine(x, 1.0, k % 2 ? 12.0 : 8.0, 5.0 * k, 5.0 * (k + 1));
    CHECK_FALSE(detect_oscillation(x, kFs, p).detected);
  }
  SECTION("the same tone held for 12 s is sustained") {
    auto x = noise(120, 9);
    add_sine(x, 1.5, 9.0, 60.0, 72.0);
    const Oscillation o = detect_oscillation(x, kFs, p);
    CHECK(o.detected);
    CHECK(std::abs(o.frequency_hz - 9.0) < 0.1);
  }
}
