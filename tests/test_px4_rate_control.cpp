// The rate loop against PX4's rate controller and gyro path, as PX4 v1.15 defines them
// (PX4-Autopilot: src/lib/rate_control/rate_control.cpp, RateControl::update and
// updateIntegral; src/modules/sensors/vehicle_angular_velocity/VehicleAngularVelocity.cpp; the
// filters LowPassFilter2p, NotchFilter and AlphaFilter of src/lib/mathlib/math/filter/).
//
// The reference below is written here from those equations, in PX4's order of operations and
// in float, independently of rcac's Biquad, AxisLoop and AttitudeControl:
//   torque  = K P e + I - K D a + FF r            (e = r - w, a: filtered angular acceleration)
//   then, unless landed, per axis:
//     e <- min(e, 0) if the previous cycle saturated high, max(e, 0) if low,
//     f  = max(0, 1 - (e / 400 deg/s)^2),
//     I  <- clamp(I + f K I_gain e dt, -lim, lim) if finite.
//   gyro: notch (direct form I) -> 2nd-order Butterworth (PX4's LowPassFilter2p, direct form II)
//         -> difference quotient / dt -> AlphaFilter(alpha = dt / (dt + 1/(2 pi f_d))).
// rcac's AttitudeControl, with follow_px4_rate_control(), must agree at float rounding: the two
// implement the same arithmetic with different filter realisations.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>

#include "bit_identical.hpp"
#include "rcac/autopilot/attitude_control.hpp"

using namespace rcac;
using namespace rcac::vehicle;

namespace {

constexpr float kTwoPi = 6.28318530717958647692f;

// PX4's LowPassFilter2p (Butterworth, bilinear transform with pre-warping), direct form II.
struct RefLowPass2p {
  float b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0, d1 = 0, d2 = 0;
  RefLowPass2p(float fs, float fc) {
    const float fr = fs / fc;
    const float ohm = std::tan(3.14159265358979323846f / fr);
    const float c = 1.f + 2.f * std::cos(3.14159265358979323846f / 4.f) * ohm + ohm * ohm;
    b0 = ohm * ohm / c;
    b1 = 2.f * b0;
    b2 = b0;
    a1 = 2.f * (ohm * ohm - 1.f) / c;
    a2 = (1.f - 2.f * std::cos(3.14159265358979323846f / 4.f) * ohm + ohm * ohm) / c;
  }
  bool started = false;
  // PX4 resets the gyro filters to their first sample (LowPassFilter2p::reset(sample)).
  float apply(float x) {
    if (!started) {
      d1 = d2 = x / (b0 + b1 + b2);
      started = true;
    }
    const float d0 = x - d1 * a1 - d2 * a2;
    const float y = d0 * b0 + d1 * b1 + d2 * b2;
    d2 = d1;
    d1 = d0;
    return y;
  }
};

// PX4's NotchFilter, direct form I.
struct RefNotch {
  float b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0, x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  RefNotch(float fs, float f0, float bw) {
    const float alpha = std::tan(3.14159265358979323846f * bw / fs);
    const float beta = -std::cos(kTwoPi * f0 / fs);
    const float a0_inv = 1.f / (alpha + 1.f);
    b0 = a0_inv;
    b1 = 2.f * beta * a0_inv;
    b2 = a0_inv;
    a1 = b1;
    a2 = (1.f - alpha) * a0_inv;
  }
  bool started = false;
  // NotchFilter::reset(sample): the steady state of the first sample (unity DC gain).
  float apply(float x) {
    if (!started) {
      x1 = x2 = y1 = y2 = x;
      started = true;
    }
    const float y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = x;
    y2 = y1;
    y1 = y;
    return y;
  }
};

// PX4's AlphaFilter: y <- y + alpha (x - y), alpha = dt / (tau + dt), tau = 1 / (2 pi f).
struct RefAlpha {
  float alpha = 1, y = 0;
  RefAlpha(float dt, float fc) {
    const float tau = 1.f / (kTwoPi * fc);
    alpha = dt / (tau + dt);
  }
  float update(float x) { return y = y + alpha * (x - y); }
};

// PX4's RateControl on one axis.
struct RefRateAxis {
  float p, i, d, k = 1, ff = 0, lim = 0.3f;
  float integral = 0;
  bool sat_pos = false, sat_neg = false;
  float update(float rate, float rate_sp, float accel, float dt, bool landed) {
    float e = rate_sp - rate;
    const float torque = k * p * e + integral - k * d * accel + ff * rate_sp;
    if (!landed) {
      if (sat_pos) e = std::min(e, 0.f);
      if (sat_neg) e = std::max(e, 0.f);
      float f = e / (400.f * 3.14159265358979323846f / 180.f);
      f = std::max(0.f, 1.f - f * f);
      const float next = integral + f * (k * i) * e * dt;
      if (std::isfinite(next)) integral = std::min(std::max(next, -lim), lim);
    }
    return torque;
  }
};

// PX4's gyro path and rate controller on three axes, gains of PX4's defaults.
struct RefPx4 {
  float dt;
  std::array<RefNotch, 3> notch;
  std::array<RefLowPass2p, 3> lowpass;
  std::array<RefAlpha, 3> dfilter;
  std::array<RefRateAxis, 3> axis;
  std::array<float, 3> prev{};
  bool have_prev = false;
  RefPx4(float fs, float notch_hz, float notch_bw, float cutoff, float dcutoff)
      : dt(1.f / fs),
        notch{RefNotch(fs, notch_hz, notch_bw), RefNotch(fs, notch_hz, notch_bw),
              RefNotch(fs, notch_hz, notch_bw)},
        lowpass{RefLowPass2p(fs, cutoff), RefLowPass2p(fs, cutoff), RefLowPass2p(fs, cutoff)},
        dfilter{RefAlpha(dt, dcutoff), RefAlpha(dt, dcutoff), RefAlpha(dt, dcutoff)},
        axis{RefRateAxis{0.15f, 0.2f, 0.003f}, RefRateAxis{0.15f, 0.2f, 0.003f},
             RefRateAxis{0.2f, 0.1f, 0.f}} {}
  Vec3<float> step(const Vec3<float>& sp, const Vec3<float>& gyro, bool landed) {
    Vec3<float> out;
    for (std::size_t j = 0; j < 3; ++j) {
      const float w = lowpass[j].apply(notch[j].apply(gyro[int(j)]));
      float a = 0.f;
      if (have_prev) a = dfilter[j].update((w - prev[j]) / dt);
      prev[j] = w;
      out[int(j)] = axis[j].update(w, sp[int(j)], a, dt, landed);
    }
    have_prev = true;
    return out;
  }
};

AttitudeControlParams<float> px4_params(float fs, float notch_hz) {
  AttitudeControlParams<float> p;
  follow_px4_rate_control(p);
  p.gyro_notch_hz = notch_hz;
  p.gyro_notch_bandwidth_hz = 20.f;
  p.rate_dt = 1.f / fs;
  p.attitude_dt = 1.f / fs;
  return p;
}

struct Px4Rig {
  AttitudeControl<float> rcac_side;
  RefPx4 px4;
  Px4Rig(float fs, float notch_hz) : px4(fs, notch_hz > 0 ? notch_hz : 80.f, 20.f, 40.f, 30.f) {
    REQUIRE_FALSE(rcac_side.configure(px4_params(fs, notch_hz)));
    if (!(notch_hz > 0.f)) {
      // No notch on the rcac side: make the reference's an identity.
      for (auto& n : px4.notch) n = RefNotch(fs, 80.f, 20.f), n.b0 = 1, n.b1 = n.b2 = n.a1 = n.a2 = 0;
    }
  }
};

// configure() of PX4's rate control changed by `change` fails, naming `field`.
template <class Change>
void rejects(Change change, const char* field) {
  AttitudeControlParams<float> p;
  follow_px4_rate_control(p);
  change(p);
  AttitudeControl<float> c;
  const ConfigError e = c.configure(p);
  REQUIRE(e);
  CHECK(std::string(e.parameter) == field);
}

double max_abs_diff(const Vec3<float>& a, const Vec3<float>& b) {
  return double((a - b).cwiseAbs().maxCoeff());
}

}  // namespace

TEST_CASE("px4 rate control: defaults of follow_px4_rate_control", "[px4]") {
  AttitudeControlParams<float> p;
  follow_px4_rate_control(p);
  CHECK(double(p.gyro_cutoff_hz) == Approx(40.0));
  CHECK(double(p.angular_acceleration_cutoff_hz) == Approx(30.0));
  CHECK(p.angular_acceleration_input == AngularAccelerationInput::filtered_gyro);
  CHECK(p.angular_acceleration_filter == AngularAccelerationFilter::alpha);
  CHECK(p.rate_antiwindup == control::AntiWindup::previous_saturation);
  CHECK_FALSE(p.limit_moment);
  CHECK(double(p.rate_integrator_reduction) == Approx(400.0 * 3.14159265358979323846 / 180.0));
  // The gains stay PX4's defaults (MC_*RATE_P/I/D, K 1, FF 0).
  CHECK(double(p.rate_p[1]) == Approx(0.15));
  CHECK(p.rate_k == Vec3<float>::Ones());
  CHECK(p.rate_ff == Vec3<float>::Zero());
}

TEST_CASE("px4 rate control: a set-point step with a still gyro follows PX4's equations",
          "[px4]") {
  Px4Rig rig(400.f, 0.f);
  const Vec3<float> sp(0.5f, 1.0f, -0.4f);
  const Vec3<float> gyro = Vec3<float>::Zero();
  double worst = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3<float> a = rig.rcac_side.update_rate(sp, gyro, false);
    const Vec3<float> b = rig.px4.step(sp, gyro, false);
    worst = std::max(worst, max_abs_diff(a, b));
  }
  CHECK(worst < 1e-6);
  // The integral saturated at MC_*R_INT_LIM: the torque is P e + 0.3.
  const Vec3<float> last = rig.rcac_side.update_rate(sp, gyro, false);
  CHECK(double(last[1]) == Approx(0.15 * 1.0 + 0.3).epsilon(1e-5));
  CHECK(double(last[2]) == Approx(0.2 * -0.4 - 0.3).epsilon(1e-5));
}

TEST_CASE("px4 rate control: the integration shrinks with i_factor and stops at 400 deg/s",
          "[px4]") {
  Px4Rig rig(400.f, 0.f);
  // A rate error ramped from 0 to 9 rad/s, beyond 400 deg/s = 6.98 rad/s.
  double worst = 0;
  float integral_at_8 = 0;
  for (int k = 0; k <= 90; ++k) {
    const float e = 0.1f * float(k);
    const Vec3<float> sp(e, e, 0.f);
    const Vec3<float> a = rig.rcac_side.update_rate(sp, Vec3<float>::Zero(), false);
    const Vec3<float> b = rig.px4.step(sp, Vec3<float>::Zero(), false);
    worst = std::max(worst, max_abs_diff(a, b));
    if (k == 80) integral_at_8 = rig.rcac_side.rate_loop().axis(0).state().integrator;
  }
  CHECK(worst < 1e-6);
  // Closed form of the reduced integral below the limit: I = K_i dt sum e_j (1 - (e_j/e_r)^2).
  // Above e_r the factor is 0, so the integral stops growing.
  const float after = rig.rcac_side.rate_loop().axis(0).state().integrator;
  CHECK(rcac_test::bit_identical(after, integral_at_8));
  double closed = 0;
  const double er = 400.0 * 3.14159265358979323846 / 180.0;
  for (int k = 0; k < 80; ++k) {
    const double e = 0.1 * k;
    closed += std::max(0.0, 1.0 - (e / er) * (e / er)) * 0.2 * e * 0.0025;
  }
  REQUIRE(closed < 0.25);  // below MC_*R_INT_LIM: the reduction alone shapes it
  CHECK(double(integral_at_8) == Approx(closed).epsilon(1e-4));
  // Without the reduction the same ramp integrates sum K_i e dt; the reduction takes a large share.
  double plain = 0;
  for (int k = 0; k < 80; ++k) plain += 0.2 * (0.1 * k) * 0.0025;
  CHECK(closed < 0.6 * plain);
}

TEST_CASE("px4 rate control: saturation stops the next step's integration toward that side",
          "[px4]") {
  Px4Rig rig(400.f, 0.f);
  const Vec3<float> sp(1.f, -1.f, 0.f);
  const Vec3<float> gyro = Vec3<float>::Zero();
  for (int k = 0; k < 10; ++k) {
    const Vec3<float> a = rig.rcac_side.update_rate(sp, gyro, false);
    const Vec3<float> b = rig.px4.step(sp, gyro, false);
    CHECK(max_abs_diff(a, b) < 1e-6);
  }
  const float i0 = rig.rcac_side.rate_loop().axis(0).state().integrator;
  const float i1 = rig.rcac_side.rate_loop().axis(1).state().integrator;
  // The mixer achieved less than asked on roll (positive side) and on pitch (negative side).
  const Vec3<float> asked = rig.rcac_side.update_rate(sp, gyro, false);
  rig.px4.step(sp, gyro, false);
  // This step integrated as usual: PX4 acts on the saturation in the next cycle.
  CHECK(rig.rcac_side.rate_loop().axis(0).state().integrator > i0);
  CHECK(rig.rcac_side.rate_loop().axis(1).state().integrator < i1);
  rig.rcac_side.report_applied_moment(Vec3<float>(asked[0] - 0.1f, asked[1] + 0.1f, asked[2]));
  rig.px4.axis[0].sat_pos = true;
  rig.px4.axis[1].sat_neg = true;
  const float i0b = rig.rcac_side.rate_loop().axis(0).state().integrator;
  const float i1b = rig.rcac_side.rate_loop().axis(1).state().integrator;
  const Vec3<float> a = rig.rcac_side.update_rate(sp, gyro, false);
  const Vec3<float> b = rig.px4.step(sp, gyro, false);
  CHECK(max_abs_diff(a, b) < 1e-6);
  CHECK(rcac_test::bit_identical(rig.rcac_side.rate_loop().axis(0).state().integrator, i0b));
  CHECK(rcac_test::bit_identical(rig.rcac_side.rate_loop().axis(1).state().integrator, i1b));
  // The other side still integrates: an error of the other sign unwinds at once.
  rig.rcac_side.report_applied_moment(Vec3<float>(a[0] - 0.1f, a[1] + 0.1f, a[2]));
  rig.rcac_side.update_rate(-sp, gyro, false);
  CHECK(rig.rcac_side.rate_loop().axis(0).state().integrator < i0b);
  CHECK(rig.rcac_side.rate_loop().axis(1).state().integrator > i1b);
  // Nothing clipped in the controller itself: PX4's rate controller does not clamp.
  const Vec3<float> big = rig.rcac_side.update_rate(Vec3<float>(20.f, 0.f, 0.f), gyro, false);
  CHECK(big[0] > 1.f);
}

TEST_CASE("px4 rate control: landed, the integral holds and the output stays P + I - D", "[px4]") {
  Px4Rig rig(400.f, 0.f);
  const Vec3<float> sp(0.3f, 0.3f, 0.3f);
  for (int k = 0; k < 100; ++k) {
    rig.rcac_side.update_rate(sp, Vec3<float>::Zero(), false);
    rig.px4.step(sp, Vec3<float>::Zero(), false);
  }
  const float before = rig.rcac_side.rate_loop().axis(1).state().integrator;
  for (int k = 0; k < 100; ++k) {
    const Vec3<float> a = rig.rcac_side.update_rate(sp, Vec3<float>::Zero(), true);
    const Vec3<float> b = rig.px4.step(sp, Vec3<float>::Zero(), true);
    CHECK(max_abs_diff(a, b) < 1e-6);
  }
  CHECK(rcac_test::bit_identical(rig.rcac_side.rate_loop().axis(1).state().integrator, before));
  // Disarming resets the integral (PX4 resetIntegral; rcac's reset() at take-off).
  rig.rcac_side.reset();
  CHECK(rcac_test::bit_identical(rig.rcac_side.rate_loop().axis(1).state().integrator, 0.f));
}

TEST_CASE("px4 rate control: the whole gyro-to-torque path matches PX4's at float rounding",
          "[px4]") {
  for (const float notch : {0.f, 80.f}) {
    Px4Rig rig(400.f, notch);
    std::mt19937 gen(7);
    std::normal_distribution<float> noise(0.f, 0.05f);
    double worst = 0, rms_a = 0, rms_d = 0;
    const int n = 8000;
    for (int k = 0; k < n; ++k) {
      const float t = float(k) / 400.f;
      // A flown-like gyro: slow manoeuvres, an 80 Hz vibration line and white noise.
      const Vec3<float> gyro(0.4f * std::sin(2.f * t) + 0.05f * std::sin(kTwoPi * 80.f * t) + noise(gen),
                             0.3f * std::sin(3.f * t + 1.f) + 0.05f * std::sin(kTwoPi * 80.f * t) + noise(gen),
                             0.2f * std::sin(0.5f * t) + noise(gen));
      const Vec3<float> sp(0.4f * std::sin(2.f * t + 0.2f), 0.3f * std::sin(3.f * t + 1.2f), 0.1f);
      const Vec3<float> a = rig.rcac_side.update_rate(sp, gyro, false);
      const Vec3<float> b = rig.px4.step(sp, gyro, false);
      worst = std::max(worst, max_abs_diff(a, b));
      rms_a += double(a[1]) * double(a[1]);
      rms_d += double(a[1] - b[1]) * double(a[1] - b[1]);
    }
    INFO("notch " << notch << " Hz: max |torque difference| " << worst);
    // The torque is O(0.1); the filters differ in realisation (rcac's biquad against PX4's
    // direct forms), a few ulps of the gyro, amplified by 400 in the difference quotient.
    CHECK(worst < 1e-6);
    CHECK(std::sqrt(rms_d / n) < 1e-3 * std::sqrt(rms_a / n));
  }
}

TEST_CASE("px4 rate control: the paper-era D path is measurably not PX4's", "[px4]") {
  // The same rig with D from the notched gyro and the exponential discretisation (rcac's path
  // before PX4 conformance): the comparison above is able to tell the two apart.
  AttitudeControlParams<float> p = px4_params(400.f, 80.f);
  p.angular_acceleration_input = AngularAccelerationInput::notched_gyro;
  p.angular_acceleration_filter = AngularAccelerationFilter::exponential;
  AttitudeControl<float> c;
  REQUIRE_FALSE(c.configure(p));
  RefPx4 ref(400.f, 80.f, 20.f, 40.f, 30.f);
  std::mt19937 gen(7);
  std::normal_distribution<float> noise(0.f, 0.05f);
  double worst = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3<float> gyro(noise(gen), noise(gen), noise(gen));
    worst = std::max(worst, max_abs_diff(c.update_rate(Vec3<float>::Zero(), gyro, false),
                                         ref.step(Vec3<float>::Zero(), gyro, false)));
  }
  CHECK(worst > 1e-3);
}

TEST_CASE("px4 rate control: K, FF and the yaw torque low-pass", "[px4]") {
  AttitudeControlParams<float> p = px4_params(400.f, 0.f);
  p.rate_k = Vec3<float>(2.f, 0.5f, 1.f);
  p.rate_ff = Vec3<float>(0.1f, 0.f, 0.05f);
  p.yaw_torque_cutoff_hz = 2.f;
  AttitudeControl<float> c;
  REQUIRE_FALSE(c.configure(p));
  RefPx4 ref(400.f, 80.f, 20.f, 40.f, 30.f);
  for (auto& n : ref.notch) n.b0 = 1, n.b1 = n.b2 = n.a1 = n.a2 = 0;
  ref.axis[0].k = 2.f;
  ref.axis[1].k = 0.5f;
  ref.axis[0].ff = 0.1f;
  ref.axis[2].ff = 0.05f;
  RefAlpha yaw(0.0025f, 2.f);
  double worst = 0;
  for (int k = 0; k < 1200; ++k) {
    const float t = float(k) / 400.f;
    const Vec3<float> sp(0.5f * std::sin(t), 0.5f * std::cos(t), k < 400 ? 0.f : 0.6f);
    const Vec3<float> gyro(0.2f * std::sin(t - 0.3f), 0.2f * std::cos(t - 0.3f), 0.1f * t);
    const Vec3<float> a = c.update_rate(sp, gyro, false);
    Vec3<float> b = ref.step(sp, gyro, false);
    b[2] = yaw.update(b[2]);
    worst = std::max(worst, max_abs_diff(a, b));
  }
  CHECK(worst < 1e-6);
}

TEST_CASE("px4 rate control: the new fields are validated by name", "[px4]") {
  rejects([](auto& p) { p.rate_k[1] = -1.f; }, "rate_k");
  rejects([](auto& p) { p.rate_ff[0] = std::nanf(""); }, "rate_ff");
  rejects([](auto& p) { p.rate_integrator_reduction = 0.f; }, "rate_integrator_reduction");
  rejects([](auto& p) { p.yaw_torque_cutoff_hz = 250.f; }, "yaw_torque_cutoff_hz");
  rejects([](auto& p) { p.yaw_torque_cutoff_hz = -1.f; }, "yaw_torque_cutoff_hz");
  rejects([](auto& p) { p.rate_antiwindup = static_cast<control::AntiWindup>(7); }, "rate_antiwindup");
}

// PX4's GainCompression (src/lib/rate_control/gain_compression.cpp, 2025), written here from its
// equations in its order of operations: h = a_h h + a_h (u - u_prev), y += a_l (h^2 - y),
// k = clamp(k + (-200 max(k - k_min, 0) y + 0.1 (1 - k)) dt, k_min, 1).
struct RefGainCompression {
  float alpha_h, alpha_l, dt, k_min;
  float h = 0.f, y = 0.f, prev = 0.f, k = 1.f;
  bool seeded = false;
  RefGainCompression(float fs, float k_min_) : k_min(k_min_) {
    dt = 1.f / fs;
    alpha_h = fs / (fs + kTwoPi * 10.f);
    alpha_l = dt / (dt + 1.f / (kTwoPi * 5.f));
  }
  void update(float u) {
    if (!std::isfinite(u)) return;
    if (!seeded) prev = u, seeded = true;
    h = alpha_h * h + alpha_h * (u - prev);
    y = y + alpha_l * (h * h - y);
    prev = u;
    const float kdot = -200.f * std::max(k - k_min, 0.f) * y + 0.1f * (1.f - k);
    k = std::min(std::max(k + kdot * dt, k_min), 1.f);
  }
};

TEST_CASE("px4 rate control: gain compression multiplies the moment as PX4's does", "[px4]") {
  AttitudeControlParams<float> p = px4_params(800.f, 0.f);
  p.gain_compression = true;
  p.compression.gain_min = 0.4f;
  AttitudeControl<float> c;
  REQUIRE_FALSE(c.configure(p));
  RefPx4 ref(800.f, 80.f, 20.f, 40.f, 30.f);
  for (auto& n : ref.notch) n.b0 = 1, n.b1 = n.b2 = n.a1 = n.a2 = 0;
  RefGainCompression gc[3] = {{800.f, 0.4f}, {800.f, 0.4f}, {800.f, 0.4f}};
  double worst = 0, worst_k = 0;
  float k_low = 1.f;
  for (int k = 0; k < 8000; ++k) {
    const float t = float(k) / 800.f;
    // The gyro oscillates at 25 Hz on roll for 4 s (the compression falls), then not (it returns).
    const float osc = k < 3200 ? 0.3f * std::sin(kTwoPi * 25.f * t) : 0.f;
    const Vec3<float> sp(0.2f * std::sin(t), 0.2f * std::cos(t), 0.1f);
    const Vec3<float> gyro(0.1f * std::sin(t - 0.3f) + osc, 0.1f * std::cos(t - 0.3f), 0.05f);
    const Vec3<float> a = c.update_rate(sp, gyro, false);
    Vec3<float> b = ref.step(sp, gyro, false);
    for (int i = 0; i < 3; ++i) {
      b[i] *= gc[i].k;  // PX4: the gains of the previous update multiply, then update on the product
      gc[i].update(b[i]);
      worst_k = std::max(worst_k, double(std::abs(c.compression().gains()[i] - gc[i].k)));
    }
    worst = std::max(worst, max_abs_diff(a, b));
    k_low = std::min(k_low, c.compression_gain()[0]);
  }
  CHECK(worst < 1e-6);
  CHECK(worst_k < 1e-5);
  CHECK(k_low < 0.6f);                          // the oscillation compressed roll
  CHECK(c.compression_gain()[0] > k_low);       // and it recovers after
  CHECK(c.compression_gain()[1] > 0.999f);      // the quiet axes were left alone
}

TEST_CASE("px4 rate control: gain compression off leaves the output bit-identical", "[px4]") {
  AttitudeControlParams<float> p = px4_params(400.f, 0.f);
  AttitudeControlParams<float> q = p;
  q.compression.gain_min = 0.9f;  // configured but off
  q.compression.damping_gain = 1e4f;
  AttitudeControl<float> a, b;
  REQUIRE_FALSE(a.configure(p));
  REQUIRE_FALSE(b.configure(q));
  for (int k = 0; k < 2000; ++k) {
    const float t = float(k) / 400.f;
    const Vec3<float> sp(0.5f * std::sin(t), 0.5f * std::cos(t), 0.2f);
    const Vec3<float> gyro(0.2f * std::sin(40.f * t), 0.2f * std::cos(t - 0.3f), 0.1f);
    const Vec3<float> ma = a.update_rate(sp, gyro, false), mb = b.update_rate(sp, gyro, false);
    REQUIRE(rcac_test::bit_identical(ma, mb));
    if (k % 50 == 0) {
      a.report_applied_moment(0.5f * ma);
      b.report_applied_moment(0.5f * mb);
    }
  }
  CHECK(rcac_test::bit_identical(b.compression_gain(), Vec3<float>(Vec3<float>::Ones())));
}

TEST_CASE("px4 rate control: gain compression's fields are validated by name", "[px4]") {
  rejects([](auto& p) { p.compression.gain_min = 0.f; }, "compression.gain_min");
  rejects([](auto& p) { p.compression.highpass_hz = 300.f; }, "compression.highpass_hz");
  rejects([](auto& p) { p.compression.lowpass_hz = std::nanf(""); }, "compression.lowpass_hz");
  rejects([](auto& p) { p.compression.damping_gain = -1.f; }, "compression.damping_gain");
  rejects([](auto& p) { p.compression.leakage = -1.f; }, "compression.leakage");
}
