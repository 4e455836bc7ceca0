// The measurement-path filters (core/biquad.hpp, core/delay_line.hpp) against closed forms: the
// Butterworth magnitude of the bilinear design, the notch's zero and its -3 dB width, the response
// of the running recursion against the transfer function of its coefficients, settling, non-finite
// samples, validation; the delay line's exact delay. And the gyro path inside G_omega.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "rcac/core/biquad.hpp"
#include "rcac/core/delay_line.hpp"
#include "rcac/autopilot/attitude_control.hpp"

using namespace rcac;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Bit-for-bit equality (the filters' promises are exact, not approximate).
template <class T>
bool same(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

template <class S>
std::complex<double> response(const BiquadCoefficients<S>& c, double f, double fs) {
  const std::complex<double> q = std::polar(1.0, -2.0 * kPi * f / fs);
  return (double(c.b0) + double(c.b1) * q + double(c.b2) * q * q) /
         (1.0 + double(c.a1) * q + double(c.a2) * q * q);
}

/// Steady-state gain and phase of the running filter for a sinusoid of frequency f (least squares
/// fit of a sin + b cos over whole periods after the transient).
template <class S>
std::complex<double> measured(Biquad<S>& b, double f, double fs) {
  b.reset();
  const int n = int(fs * 4.0);
  double ss = 0, sc = 0, ys = 0, yc = 0, cs = 0;
  for (int k = 0; k < n; ++k) {
    const double w = 2.0 * kPi * f * double(k) / fs;
    const double y = double(b.apply(S(std::sin(w))));
    if (k >= n / 2) {
      ss += std::sin(w) * std::sin(w);
      sc += std::cos(w) * std::cos(w);
      cs += std::sin(w) * std::cos(w);
      ys += y * std::sin(w);
      yc += y * std::cos(w);
    }
  }
  // y = A sin + B cos; normal equations.
  const double det = ss * sc - cs * cs;
  const double A = (ys * sc - yc * cs) / det, B = (yc * ss - ys * cs) / det;
  // A sin(w) + B cos(w) = Re[(A - jB)... ] relative to sin: gain (A + jB) as phasor of sin input.
  return {A, B};
}

}  // namespace

TEMPLATE_TEST_CASE("biquad: Butterworth low-pass magnitude, -3 dB at the cutoff, unity DC gain",
                   "[signal_path]", float, double) {
  using S = TestType;
  for (const double fs : {400.0, 1000.0}) {
    for (const double fc : {10.0, 30.0, 80.0}) {
      Biquad<S> b;
      REQUIRE(b.configure(Biquad<S>::lowpass(S(fs), S(fc))).ok());
      const auto c = b.coefficients();
      // Bilinear transform of the analog Butterworth with pre-warping:
      // |H|^2 = 1 / (1 + (tan(pi f/fs) / tan(pi fc/fs))^4).
      for (const double f : {0.0, 0.3 * fc, fc, 1.7 * fc, 0.45 * fs}) {
        const double r = std::tan(kPi * f / fs) / std::tan(kPi * fc / fs);
        const double expected = 1.0 / std::sqrt(1.0 + r * r * r * r);
        CHECK(std::abs(response(c, f, fs)) == Approx(expected).margin(2e-6));
      }
      CHECK(std::abs(response(c, fc, fs)) == Approx(std::sqrt(0.5)).margin(2e-6));
      // The running recursion has the frequency response of its coefficients.
      for (const double f : {0.2 * fc, fc, 2.0 * fc}) {
        const std::complex<double> h = response(c, f, fs);
        const std::complex<double> m = measured(b, f, fs);
        // Input sin(wk): output |H| sin(wk + arg H) = |H|cos(arg) sin + |H| sin(arg) cos.
        CHECK(m.real() == Approx(h.real()).margin(1e-4));
        CHECK(m.imag() == Approx(h.imag()).margin(1e-4));
      }
    }
  }
}

TEMPLATE_TEST_CASE("biquad: notch has a zero at its centre, unity gain away from it, -3 dB width B",
                   "[signal_path]", float, double) {
  using S = TestType;
  const double fs = 400.0, f0 = 60.0, bw = 20.0;
  Biquad<S> b;
  REQUIRE(b.configure(Biquad<S>::notch(S(fs), S(f0), S(bw))).ok());
  const auto c = b.coefficients();
  CHECK(std::abs(response(c, f0, fs)) < 1e-6);
  CHECK(std::abs(response(c, 0.0, fs)) == Approx(1.0).margin(1e-6));
  CHECK(std::abs(response(c, 0.5 * fs, fs)) == Approx(1.0).margin(1e-6));
  // Find both -3 dB frequencies by bisection on the analytic response; their distance is B.
  const auto gain = [&](double f) { return std::abs(response(c, f, fs)); };
  const auto cross = [&](double lo, double hi) {
    const bool above = gain(lo) > std::sqrt(0.5);
    for (int k = 0; k < 80; ++k) {
      const double mid = 0.5 * (lo + hi);
      if ((gain(mid) > std::sqrt(0.5)) == above) lo = mid; else hi = mid;
    }
    return 0.5 * (lo + hi);
  };
  const double f1 = cross(1.0, f0), f2 = cross(f0, 199.0);
  // The digital design keeps the width in the warped frequency tan(w/2); 2 pi B/fs = w2 - w1.
  CHECK((f2 - f1) == Approx(bw).epsilon(2e-3));
  const std::complex<double> m = measured(b, 20.0, fs);
  CHECK(m.real() == Approx(response(c, 20.0, fs).real()).margin(1e-4));
  CHECK(m.imag() == Approx(response(c, 20.0, fs).imag()).margin(1e-4));
}

TEMPLATE_TEST_CASE("biquad: settles on the first sample, cutoff 0 passes through", "[signal_path]",
                   float, double) {
  using S = TestType;
  Biquad<S, 3> b;
  REQUIRE(b.configure(Biquad<S, 3>::lowpass(S(400), S(30))).ok());
  const Eigen::Matrix<S, 3, 1> x(S(0.3), S(-1.25), S(4));
  for (int k = 0; k < 50; ++k) {
    const auto y = b.apply(x);
    for (int i = 0; i < 3; ++i) CHECK(double(y[i]) == Approx(double(x[i])).epsilon(1e-6));
  }
  b.reset();
  const Eigen::Matrix<S, 3, 1> x2(S(-2), S(0), S(1));
  for (int i = 0; i < 3; ++i) CHECK(double(b.apply(x2)[i]) == Approx(double(x2[i])).margin(1e-6));

  Biquad<S> off;
  REQUIRE(off.configure(Biquad<S>::lowpass(S(400), S(0))).ok());
  CHECK(off.passes_through());
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    const S v = S(n(rng));
    CHECK(same(off.apply(v), v));
  }
}

TEMPLATE_TEST_CASE("biquad: a non-finite sample passes out and leaves the state as it was",
                   "[signal_path]", float, double) {
  using S = TestType;
  Biquad<S> a, b;
  REQUIRE(a.configure(Biquad<S>::lowpass(S(400), S(30))).ok());
  REQUIRE(b.configure(Biquad<S>::lowpass(S(400), S(30))).ok());
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const S v = S(n(rng));
    if (k == 100) {
      CHECK(std::isnan(double(b.apply(std::numeric_limits<S>::quiet_NaN()))));
      CHECK(std::isinf(double(b.apply(std::numeric_limits<S>::infinity()))));
    }
    // b saw two bad samples more, which must not have entered its state: bit-identical.
    CHECK(same(a.apply(v), b.apply(v)));
  }
  // A huge finite sample overflows the recursion: the filter settles on it, the output is finite.
  Biquad<S> c;
  REQUIRE(c.configure(Biquad<S>::lowpass(S(400), S(30))).ok());
  c.apply(S(-1) * std::numeric_limits<S>::max());
  const S big = std::numeric_limits<S>::max();
  CHECK(std::isfinite(double(c.apply(big))));
  CHECK(std::isfinite(double(c.apply(S(1)))));
}

TEMPLATE_TEST_CASE("biquad: invalid parameters are rejected, naming the field", "[signal_path]",
                   float, double) {
  using S = TestType;
  Biquad<S> b;
  REQUIRE(b.configure(Biquad<S>::lowpass(S(400), S(30))).ok());
  const auto coeff = b.coefficients().b0;
  const auto rejects = [&](const typename Biquad<S>::Params& p, const char* name) {
    const ConfigError e = b.configure(p);
    CHECK_FALSE(e.ok());
    CHECK(std::string(e.parameter) == name);
    CHECK(same(b.coefficients().b0, coeff));  // unchanged
  };
  rejects(Biquad<S>::lowpass(S(0), S(30)), "sample_rate_hz");
  rejects(Biquad<S>::lowpass(S(400), S(200)), "frequency_hz");
  rejects(Biquad<S>::lowpass(S(400), S(-1)), "frequency_hz");
  rejects(Biquad<S>::lowpass(S(400), std::numeric_limits<S>::quiet_NaN()), "frequency_hz");
  rejects(Biquad<S>::notch(S(400), S(60), S(0)), "bandwidth_hz");
  rejects(Biquad<S>::notch(S(400), S(60), S(250)), "bandwidth_hz");
  CHECK(b.configure(Biquad<S>::notch(S(400), S(0), S(0))).ok());  // notch off: width unused
}

TEST_CASE("delay line: push returns the sample of d pushes ago, the fill before that",
          "[signal_path]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int d = 0; d <= 6; ++d) {
    DelayLine<double, 6> line;
    REQUIRE(line.configure(d, 0.5).ok());
    std::vector<double> in;
    for (int k = 0; k < 40; ++k) {
      in.push_back(u(rng));
      const double out = line.push(in.back());
      CHECK(same(out, k >= d ? in[std::size_t(k - d)] : 0.5));
    }
  }
  DelayLine<double, 4> line;
  CHECK(std::string(line.configure(5).parameter) == "delay");
  CHECK(std::string(line.configure(-1).parameter) == "delay");
}

TEST_CASE("gyro path: G_omega sees the low-passed gyro, cutoff 0 is the unfiltered loop",
          "[signal_path]") {
  using namespace rcac::vehicle;
  AttitudeControlParams<double> p;
  p.rate_dt = 0.0025;
  AttitudeControl<double> filtered, plain;
  REQUIRE(filtered.configure(p).ok());
  p.gyro_cutoff_hz = 0.0;
  REQUIRE(plain.configure(p).ok());
  Biquad<double> ref;
  REQUIRE(ref.configure(Biquad<double>::lowpass(400.0, 30.0)).ok());
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.2);
  for (int k = 0; k < 200; ++k) {
    const Vec3<double> gyro(n(rng), n(rng), n(rng));
    const Vec3<double> sp(0.1, -0.2, 0.0);
    filtered.update_rate(sp, gyro, false);
    plain.update_rate(sp, gyro, false);
    CHECK(same(filtered.filtered_rates()[1], ref.apply(gyro[1])));
    CHECK(same(plain.filtered_rates(), gyro));
    // The error the loop (and its RCAC) works on is set-point minus the filtered gyro.
    CHECK(same(filtered.rate_loop().axis(1).state().error, sp[1] - filtered.filtered_rates()[1]));
  }
  AttitudeControlParams<double> bad;
  bad.rate_dt = 0.0025;
  bad.gyro_cutoff_hz = 250.0;
  CHECK(std::string(AttitudeControl<double>::validate(bad).parameter) == "gyro_cutoff_hz");
  bad.gyro_cutoff_hz = 30.0;
  bad.gyro_notch_hz = 60.0;
  bad.gyro_notch_bandwidth_hz = 0.0;
  CHECK(std::string(AttitudeControl<double>::validate(bad).parameter) == "gyro_notch_bandwidth_hz");
  bad.gyro_notch_hz = 210.0;
  bad.gyro_notch_bandwidth_hz = 20.0;
  CHECK(std::string(AttitudeControl<double>::validate(bad).parameter) == "gyro_notch_hz");
}
