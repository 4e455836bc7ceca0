// The linearised rate loop (analysis/rate_margin.hpp) against closed forms, and against the
// simulated vehicle: a fixed-gain flight with K_p just above the predicted limit oscillates near
// the predicted frequency, one just below does not.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <memory>
#include <vector>

#include "rcac/analysis/rate_margin.hpp"
#include "rcac/sim/sim.hpp"

using namespace rcac::vehicle;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// A rate loop reduced to P control of an integrator: G = b T q/(1 - q), b = M/J.
RateLoopModel bare_integrator(int latency) {
  RateLoopModel m;
  m.motor_time_constant = 0.0;
  m.ki = 0.0;
  m.kd = 0.0;
  m.attitude_p = 0.0;
  m.gyro_cutoff_hz = 0.0;
  m.notch_hz = 0.0;
  m.latency = latency;
  return m;
}

}  // namespace

TEST_CASE("rate margin: P control of an integrator loses stability where the closed form says",
          "[rate_margin]") {
  // d = 0: 1 - q + K b T q = 0 -> z = 1 - K b T, unstable for K > 2/(bT), at Nyquist.
  RateLoopModel m = bare_integrator(0);
  const double bT = m.max_moment / m.inertia / m.rate_hz;
  RateKpLimit l = rate_kp_limit(m, 0.1);
  REQUIRE(l.found);
  CHECK(l.kp == Approx(2.0 / bT).epsilon(1e-6));
  CHECK(l.frequency_hz == Approx(m.rate_hz / 2).epsilon(1e-6));
  // d = 1: z^2 - z + K b T = 0; the roots reach |z| = 1 at K b T = 1, at z = exp(+-j pi/3).
  m = bare_integrator(1);
  l = rate_kp_limit(m, 0.1);
  REQUIRE(l.found);
  CHECK(l.kp == Approx(1.0 / bT).epsilon(1e-6));
  CHECK(l.frequency_hz == Approx(m.rate_hz / 6).epsilon(1e-6));
  // The open loop at a frequency: K b T q/(1 - q) q^d with q = exp(-j w T).
  for (const double f : {1.0, 10.0, 77.0}) {
    const std::complex<double> q = std::polar(1.0, -2 * kPi * f / m.rate_hz);
    const std::complex<double> expected = 0.5 * bT * q / (1.0 - q) * q;
    const std::complex<double> got = rate_open_loop(m, 0.5, f);
    CHECK(got.real() == Approx(expected.real()).epsilon(1e-9));
    CHECK(got.imag() == Approx(expected.imag()).epsilon(1e-9));
  }
  // Margins of the d = 0 loop at K: |L| = 1 where K b T = 2 sin(w T/2), phase -90 - wT/2 there.
  m = bare_integrator(0);
  const double K = 0.3 / bT;
  const RateMargins r = rate_margins(m, K);
  const double wT = 2.0 * std::asin(0.5 * K * bT);
  CHECK(r.gain_crossover_hz == Approx(wT * m.rate_hz / (2 * kPi)).epsilon(1e-6));
  CHECK(r.phase_margin_deg == Approx(90.0 - wT / 2 * 180.0 / kPi).epsilon(1e-6));
}

TEST_CASE("rate margin: the describing function of a symmetric lag is the lag", "[rate_margin]") {
  for (const double f : {2.0, 10.0, 30.0})
    CHECK(equivalent_time_constant(0.02, 0.02, f) == Approx(0.02).epsilon(2e-3));
  // The X500's 12.5 ms up / 25 ms down lag acts between the two.
  const double t = equivalent_time_constant(0.0125, 0.025, 10.0);
  CHECK(t > 0.0125);
  CHECK(t < 0.025);
}

TEST_CASE("rate margin: the filters and the latency lower the limit", "[rate_margin]") {
  const PlantParams plant = x500();
  AttitudeControlParams<double> ap;
  const RateLoopModel full = rate_loop_model(plant, ap, 1, 400.0, 2);
  ap.gyro_cutoff_hz = 0.0;
  const RateLoopModel ideal = rate_loop_model(plant, ap, 1, 400.0, 0);
  const RateKpLimit a = rate_kp_limit(full), b = rate_kp_limit(ideal);
  REQUIRE(a.found);
  REQUIRE(b.found);
  CHECK(a.kp < 0.5 * b.kp);
  CHECK(a.frequency_hz < b.frequency_hz);
  // The PX4 default K_p = 0.15 has margin to spare on the default path.
  const RateMargins r = rate_margins(full, 0.15);
  CHECK(r.gain_margin > 2.0);
  CHECK(r.phase_margin_deg > 45.0);
}

namespace {

/// RMS of the pitch rate's deviation from its mean over [t0, t1), and the frequency of its
/// largest DFT bin (above 2 Hz), of a fixed-gain hover with MC_PITCHRATE_P = kp, no noise,
/// started with a small pitch-rate kick.
struct Hover {
  double rms_early = 0, rms_late = 0, peak_hz = 0;
};

Hover hover_with_pitch_gain(double kp, bool px4 = false, const PlantParams& plant = x500(),
                            double rate_hz = 400.0) {
  SimulationParams sp;
  sp.plant = plant;
  sp.sensors.gyro_noise = 0.0;
  sp.sensors.attitude_noise = 0.0;
  sp.sensors.position_noise = 0.0;
  sp.sensors.velocity_noise = 0.0;
  sp.sensors.acceleration_noise = 0.0;
  AutopilotParams<double> ap;
  if (px4) follow_px4_rate_control(ap.attitude);
  ap.step_rate_hz = ap.attitude_rate_hz = ap.rate_rate_hz = rate_hz;
  ap.attitude.rate_p[1] = kp;
  auto sim = std::make_unique<Simulation<Autopilot<double>>>();
  REQUIRE(sim->configure(sp, ap).ok());
  PlantState s0;
  s0.position = Vec3<double>(0, 0, -10);
  s0.rates = Vec3<double>(0, 0.005, 0);
  sim->reset(s0);
  TrajectorySetpoint<double> set;
  set.position = s0.position;
  std::vector<double> q;
  const int per_s = int(rate_hz), n = 10 * per_s;  // 10 s
  for (int k = 0; k < n; ++k) q.push_back(sim->step(set).truth.rates[1]);
  const auto rms = [&](int a, int b) {
    double m = 0, v = 0;
    for (int k = a; k < b; ++k) m += q[std::size_t(k)];
    m /= double(b - a);
    for (int k = a; k < b; ++k) v += (q[std::size_t(k)] - m) * (q[std::size_t(k)] - m);
    return std::sqrt(v / double(b - a));
  };
  Hover h;
  h.rms_early = rms(per_s / 2, 2 * per_s);  // 0.5-2 s
  h.rms_late = rms(8 * per_s, n);           // 8-10 s
  double best = 0;
  for (int bin = 1; bin < 400; ++bin) {  // 0.5 Hz bins over the last 2 s, up to 200 Hz
    const double f = 0.5 * bin;
    if (f < 2.0) continue;
    std::complex<double> acc = 0;
    for (int k = 8 * per_s; k < n; ++k)
      acc += q[std::size_t(k)] * std::polar(1.0, -2 * kPi * f * double(k) / rate_hz);
    if (std::abs(acc) > best) {
      best = std::abs(acc);
      h.peak_hz = f;
    }
  }
  return h;
}

}  // namespace

TEST_CASE("rate margin: the simulated vehicle oscillates just above the predicted K_p, not below",
          "[rate_margin]") {
  const PlantParams plant = x500();
  AttitudeControlParams<double> ap;
  RateLoopModel m = rate_loop_model(plant, ap, 1, 400.0, 2);
  RateKpLimit l = rate_kp_limit(m);
  REQUIRE(l.found);
  m = rate_loop_model(plant, ap, 1, 400.0, 2, 1.0, 0.0, l.frequency_hz);
  l = rate_kp_limit(m);
  REQUIRE(l.found);
  const Hover above = hover_with_pitch_gain(1.08 * l.kp);
  const Hover below = hover_with_pitch_gain(0.92 * l.kp);
  INFO("limit K_p " << l.kp << " at " << l.frequency_hz << " Hz; above: " << above.rms_early
                    << " -> " << above.rms_late << " peak " << above.peak_hz
                    << " Hz; below: " << below.rms_early << " -> " << below.rms_late);
  CHECK(above.rms_late > 10.0 * above.rms_early);
  CHECK(above.peak_hz == Approx(l.frequency_hz).epsilon(0.1));
  CHECK(below.rms_late < 0.5 * below.rms_early);
}

TEST_CASE("rate margin: on PX4's D path too the prediction holds in the simulation", "[rate_margin]") {
  // D from the notched and low-passed gyro through PX4's AlphaFilter, 40 Hz gyro low-pass, PX4's
  // integration and anti-windup (linear behaviour: nothing saturates near the limit at first).
  const PlantParams plant = x500();
  AttitudeControlParams<double> ap;
  follow_px4_rate_control(ap);
  RateLoopModel m = rate_loop_model(plant, ap, 1, 400.0, 2);
  CHECK(m.derivative_of_filtered);
  CHECK(m.alpha_derivative_filter);
  RateKpLimit l = rate_kp_limit(m);
  REQUIRE(l.found);
  m = rate_loop_model(plant, ap, 1, 400.0, 2, 1.0, 0.0, l.frequency_hz);
  l = rate_kp_limit(m);
  REQUIRE(l.found);
  // The paper-era path's limit differs: the test compares the right model.
  AttitudeControlParams<double> paper;
  paper.gyro_cutoff_hz = 40.0;
  RateLoopModel mp = rate_loop_model(plant, paper, 1, 400.0, 2, 1.0, 0.0, l.frequency_hz);
  const RateKpLimit lp = rate_kp_limit(mp);
  REQUIRE(lp.found);
  CHECK(std::abs(lp.kp - l.kp) > 0.01 * l.kp);
  const Hover above = hover_with_pitch_gain(1.08 * l.kp, true);
  const Hover below = hover_with_pitch_gain(0.92 * l.kp, true);
  INFO("PX4 path: limit K_p " << l.kp << " at " << l.frequency_hz << " Hz (paper-era path at 40 Hz: "
                              << lp.kp << "); above: " << above.rms_early << " -> " << above.rms_late
                              << " peak " << above.peak_hz << " Hz; below: " << below.rms_early
                              << " -> " << below.rms_late);
  CHECK(above.rms_late > 10.0 * above.rms_early);
  CHECK(above.peak_hz == Approx(l.frequency_hz).epsilon(0.1));
  CHECK(below.rms_late < 0.5 * below.rms_early);
}

TEST_CASE("rate margin: on the default reference loop (PX4 v1.15 at 800 Hz, x500-gz) the prediction "
          "holds in the simulation",
          "[rate_margin]") {
  // The programs' default loop: PX4's rate controller at 800 Hz on PX4's Gazebo X500, whose
  // thrust is quadratic in the command (the model takes the local thrust gain at hover).
  const PlantParams plant = x500_gz();
  AttitudeControlParams<double> ap;
  follow_px4_rate_control(ap);
  RateLoopModel m = rate_loop_model(plant, ap, 1, 800.0, 2);
  RateKpLimit l = rate_kp_limit(m);
  REQUIRE(l.found);
  m = rate_loop_model(plant, ap, 1, 800.0, 2, 1.0, 0.0, l.frequency_hz);
  l = rate_kp_limit(m);
  REQUIRE(l.found);
  // Not the x500's limit at the same rate: the thrust gain enters the model.
  RateLoopModel mx = rate_loop_model(x500(), ap, 1, 800.0, 2, 1.0, 0.0, l.frequency_hz);
  const RateKpLimit lx = rate_kp_limit(mx);
  REQUIRE(lx.found);
  CHECK(lx.kp > 1.1 * l.kp);
  const Hover above = hover_with_pitch_gain(1.08 * l.kp, true, plant, 800.0);
  const Hover below = hover_with_pitch_gain(0.92 * l.kp, true, plant, 800.0);
  INFO("default loop: limit K_p " << l.kp << " at " << l.frequency_hz << " Hz (x500 at 800 Hz: " << lx.kp
                                  << "); above: " << above.rms_early << " -> " << above.rms_late << " peak "
                                  << above.peak_hz << " Hz; below: " << below.rms_early << " -> "
                                  << below.rms_late);
  // At 13 Hz the growth 8 % above the limit is fast enough that the mixer's saturation bounds the
  // oscillation (a limit cycle near 0.7 rad/s) before the early window ends, so the growth is
  // measured against the 0.005 rad/s kick the hover starts with: a loop at or below its limit
  // cannot exceed it.
  CHECK(above.rms_late > 10.0 * 0.005);
  CHECK(above.rms_late > above.rms_early);
  CHECK(above.peak_hz == Approx(l.frequency_hz).epsilon(0.1));
  CHECK(below.rms_late < 0.5 * below.rms_early);
}
