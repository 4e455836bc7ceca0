// Closed loop on the reference plant (X500 preset): hover, inner-loop step responses, the order-2
// Hilbert mission, large steps without windup, loop scheduling, dropout, the augmentation slot.
// Bounds and their justification: docs/quadcopter.md "Autopilot / Closed-loop checks".
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>

#include "rcac/sim/sim.hpp"

using namespace rcac;
using namespace rcac::vehicle;

namespace {

SimulationParams noiseless() {
  SimulationParams p;
  p.sensors.gyro_noise = p.sensors.attitude_noise = p.sensors.position_noise = 0.0;
  p.sensors.velocity_noise = p.sensors.acceleration_noise = 0.0;
  return p;
}

PlantState hovering_at(const Vec3<double>& p) {
  PlantState s;
  s.position = p;
  return s;
}

// Inner loop only (attitude control + mixer + plant, truth feedback), at hover thrust, 400 Hz:
// isolates G_q and G_omega from the position loops for the step responses.
struct InnerLoop {
  Plant plant;
  AttitudeControl<double> control;
  Mixer<double> mixer;
  int substeps = 3;
  static constexpr double period = 0.0025;

  explicit InnerLoop(const AttitudeControlParams<double>& p = AttitudeControlParams<double>{}) {
    PlantParams pp = x500();
    pp.dt = period / substeps;
    REQUIRE(plant.configure(pp).ok());
    REQUIRE(control.configure(p).ok());
    REQUIRE(mixer.configure(plant.geometry()).ok());
    PlantState s;
    s.position = Vec3<double>(0, 0, -100);
    s.rotors = plant.rotor_state_for(RotorCommand<double>::Constant(plant.hover_command()));
    plant.reset(s);
  }
  void rate_step(const Vec3<double>& rate_sp) {
    const Vec3<double> m = control.update_rate(rate_sp, plant.state().rates, false);
    const MixerOutput<double> out = mixer.mix(plant.hover_command(), m);
    if (out.saturated) control.report_applied_moment(out.moment);
    for (int i = 0; i < substeps; ++i) plant.step(out.rotors);
  }
  void attitude_step(const Quat<double>& q_sp) {
    rate_step(control.update_attitude(plant.state().attitude, q_sp, 0.0, false));
  }
};

struct StepStats {
  double peak = -1e9;
  double settle = 0.0;  // last time outside the 5 % band
};

template <class F>
StepStats step_response(double target, int steps, F&& sample) {
  StepStats s;
  for (int k = 0; k < steps; ++k) {
    const double y = sample();
    s.peak = std::max(s.peak, y);
    if (std::abs(y - target) > 0.05 * std::abs(target)) s.settle = (k + 1) * InnerLoop::period;
  }
  return s;
}

}  // namespace

TEMPLATE_TEST_CASE("closed loop: hover at trim without noise for 30 s", "[closed_loop]", float,
                   double) {
  using S = TestType;
  Simulation<Autopilot<S>> sim;
  REQUIRE(sim.configure(noiseless(), AutopilotParams<S>{}).ok());
  CHECK(sim.substeps() == 3);  // 2.5 ms autopilot period, plant at 0.833 ms <= 1 ms
  const Vec3<double> p0(3, -4, -10);
  sim.reset(hovering_at(p0));
  TrajectorySetpoint<double> sp;
  sp.position = p0;
  double worst = 0, worst_rotor = 0;
  for (int k = 0; k < 400 * 30; ++k) {
    const auto r = sim.step(sp);
    worst = std::max(worst, (r.truth.position - p0).norm());
    worst_rotor = std::max(worst_rotor, (r.command.array() - sim.plant().hover_command()).abs().maxCoeff());
  }
  // Trim is an equilibrium of the closed loop (hover thrust = m g / 4 T_max, level, at rest), so
  // only rounding moves it: float carries p ~ 10 m to 1e-6 m.
  CHECK(worst < 1e-5);
  CHECK(worst_rotor < 1e-4);
}

TEMPLATE_TEST_CASE("closed loop: hover in a steady wind, the integrators remove the drag",
                   "[closed_loop]", float, double) {
  using S = TestType;
  SimulationParams p = noiseless();
  p.wind.mean = Vec3<double>(3, -2, 0);
  Simulation<Autopilot<S>> sim;
  REQUIRE(sim.configure(p, AutopilotParams<S>{}).ok());
  const Vec3<double> p0(0, 0, -10);
  sim.reset(hovering_at(p0));
  TrajectorySetpoint<double> sp;
  sp.position = p0;
  double worst = 0, late = 0;
  for (int k = 0; k < 400 * 30; ++k) {
    const auto r = sim.step(sp);
    const double e = (r.truth.position - p0).norm();
    worst = std::max(worst, e);
    if (r.time > 20) late = std::max(late, e);
  }
  // Rotor drag in 3.6 m/s of wind: 8.06e-5 * 4 * 757 rad/s * 3.6 m/s = 0.88 N, 0.44 m/s^2. P alone
  // would hold e = 0.44 / (1.8 * 0.95) = 0.26 m; the velocity integrator (time constant
  // K_p / K_i = 4.5 s) removes it: after 20 s it is below 0.26 e^-4 < 0.01 m.
  CHECK(worst < 0.3);
  CHECK(late < 0.01);
}

TEST_CASE("closed loop: rate step responses", "[closed_loop]") {
  // Roll/pitch: tau_max / J = 2.975 / 0.02167 = 137 rad/s^2 per unit moment, so K_p = 0.15 gives
  // 20.6 1/s and the D term (K_d 137 = 0.41) slows it to ~14.6 1/s: a near first-order rise,
  // ~0.2 s. The PI zero at K_i / K_p = 1.33 rad/s leaves a slow tail: the integral of the error
  // during the rise (~1 / 14.6 rad) times K_i is ~0.014 of moment, worth ~0.09 rad/s / 1.41 of
  // overshoot, decaying with ~K_p / K_i = 0.75 s; out of the 5 % band after ~0.6 s.
  for (int axis = 0; axis < 2; ++axis) {
    InnerLoop in;
    Vec3<double> sp = Vec3<double>::Zero();
    sp[axis] = 1.0;
    const StepStats s = step_response(1.0, 400, [&] {
      in.rate_step(sp);
      return in.plant.state().rates[axis];
    });
    CHECK(s.peak < 1.12);
    CHECK(s.peak > 1.0);
    CHECK(s.settle < 0.8);
  }
}

TEST_CASE("closed loop: attitude step responses", "[closed_loop]") {
  // Pitch 0.3 rad: G_q (6.5 1/s) around the ~14.6 1/s rate loop is s^2 + 14.6 s + 95: zeta 0.75,
  // 3 % overshoot, settling ~ 4 / (zeta w_n) = 0.55 s to 2 % (less to 5 %).
  {
    InnerLoop in;
    const Quat<double> q_sp(Eigen::AngleAxisd(0.3, Vec3<double>::UnitY()));
    const StepStats s = step_response(0.3, 800, [&] {
      in.attitude_step(q_sp);
      return 2 * std::asin(in.plant.state().attitude.y());
    });
    CHECK(s.peak < 0.3 * 1.10);
    CHECK(s.settle < 0.5);
    CHECK(in.plant.state().attitude.angularDistance(q_sp) < 0.005);
  }
  // Yaw 1 rad: yaw authority is small (tau_max = 0.27 N m, J = 0.04: 6.8 rad/s^2 per unit), so
  // K_p = 0.2 gives a 1.37 1/s rate loop under a 2.8 1/s attitude P: s^2 + 1.37 s + 3.8, zeta 0.35,
  // 31 % overshoot, ~ 4 / (zeta w_n) = 5.8 s; the rate integrator adds ~15 %. PX4's gains are
  // this soft on this mixer's normalisation; the bound checks the analysis, not a wish.
  {
    InnerLoop in;
    const Quat<double> q_sp(Eigen::AngleAxisd(1.0, Vec3<double>::UnitZ()));
    const StepStats s = step_response(1.0, 400 * 10, [&] {
      in.attitude_step(q_sp);
      const Quat<double>& q = in.plant.state().attitude;
      return 2 * std::atan2(q.z(), q.w());
    });
    CHECK(s.peak < 1.55);
    CHECK(s.peak > 1.2);
    CHECK(s.settle < 8.0);
  }
}

TEMPLATE_TEST_CASE("closed loop: the order-2 Hilbert mission with sensor noise", "[closed_loop]",
                   float, double) {
  using S = TestType;
  HilbertParams<double> hp;  // 4 x 4 grid, 5 m spacing, 10 m altitude
  std::array<Vec3<double>, 16> wp{};
  int n = 0;
  REQUIRE(hilbert_waypoints(hp, wp.data(), 16, n).ok());
  Mission<double, 16> mission;
  REQUIRE(mission.configure(MissionParams<double>{}, Vec3<double>::Zero(), wp.data(), n).ok());
  Simulation<Autopilot<S>> sim;
  REQUIRE(sim.configure(SimulationParams{}, AutopilotParams<S>{}).ok());  // default noise
  sim.reset();  // on the ground at home
  double sum_sq = 0, worst = 0;
  long count = 0;
  std::array<double, 16> closest{};
  closest.fill(1e9);
  for (double t = 0; t < mission.duration() + 5.0; t += sim.period()) {
    const auto sp = mission.setpoint(t);
    const auto r = sim.step(sp);
    const double e = (r.truth.position - sp.position).norm();
    sum_sq += e * e;
    worst = std::max(worst, e);
    ++count;
    for (int i = 0; i < 16; ++i)
      closest[std::size_t(i)] = std::min(closest[std::size_t(i)], (r.truth.position - wp[std::size_t(i)]).norm());
    REQUIRE(r.command.allFinite());
  }
  const double J_r = std::sqrt(sum_sq / double(count));
  // During cruise at 2 m/s the rotor drag decelerates by 8.06e-5 * 4 * 757 * 2 / 2 kg =
  // 0.24 m/s^2, which G_v's P and G_r's P hold as e = 0.24 / (1.8 * 0.95) = 0.14 m (a leg is 4.5 s,
  // about the integrator's time constant). That caps the error of each leg; RMS over the
  // mission (take-off and landing are vertical, nearly drag-free) must be below it, + noise.
  INFO("J_r = " << J_r << " m, worst " << worst << " m");
  CHECK(J_r < 0.15);
  CHECK(worst < 0.3);
  for (int i = 0; i < 16; ++i) CHECK(closest[std::size_t(i)] < 0.2);
  CHECK((sim.plant().state().position - mission.end()).norm() < 0.05);
}

TEMPLATE_TEST_CASE("closed loop: large steps do not wind up the integrators", "[closed_loop]",
                   float, double) {
  using S = TestType;
  Simulation<Autopilot<S>> sim;
  REQUIRE(sim.configure(noiseless(), AutopilotParams<S>{}).ok());
  // 20 m north: the speed saturates at 12 m/s (G_r limit), the tilt at 45 deg. Without
  // conditional integration G_v's integrator would gain 0.4 * ~10 m/s per second of
  // saturation; it may only hold the drag at speed, 8.06e-5 * 3028 * 10 / 2 = 1.2 m/s^2.
  {
    const Vec3<double> p0(0, 0, -30);
    sim.reset(hovering_at(p0));
    TrajectorySetpoint<double> sp;
    sp.position = p0 + Vec3<double>(20, 0, 0);
    double overshoot = 0, max_i = 0, settle = 0;
    for (int k = 0; k < 400 * 25; ++k) {
      const auto r = sim.step(sp);
      overshoot = std::max(overshoot, r.truth.position.x() - sp.position.x());
      max_i = std::max(max_i, double(r.log.velocity.integrator.cwiseAbs().maxCoeff()));
      if ((r.truth.position - sp.position).norm() > 0.2) settle = r.time;
    }
    CHECK(max_i < 2.0);
    CHECK(overshoot < 1.5);
    CHECK(settle < 12.0);
  }
  // 20 m up: vertical speed limit 3 m/s; thrust stays within limits, no overshoot to speak of.
  {
    const Vec3<double> p0(0, 0, -30);
    sim.reset(hovering_at(p0));
    TrajectorySetpoint<double> sp;
    sp.position = p0 + Vec3<double>(0, 0, -20);
    double overshoot = 0, vmax = 0;
    for (int k = 0; k < 400 * 15; ++k) {
      const auto r = sim.step(sp);
      overshoot = std::max(overshoot, sp.position.z() - r.truth.position.z());
      vmax = std::max(vmax, -r.truth.velocity.z());
    }
    CHECK(overshoot < 0.1);
    CHECK(vmax < 3.3);
    CHECK((sim.plant().state().position - sp.position).norm() < 0.05);
  }
  // Rate loop: with the moment limited to 0.1 (13.7 rad/s^2), a 10 rad/s roll-rate demand keeps
  // G_omega saturated for the whole 0.3 s (the rate only reaches ~4 rad/s). Unprotected, the
  // integrator would reach its +-0.3 clamp (0.2 * ~8 rad/s * 0.3 s = 0.5); with conditional
  // integration it does not move, and the rate comes back without a reverse kick.
  {
    AttitudeControlParams<double> weak;
    weak.moment_limit = 0.1;
    InnerLoop in(weak);
    double max_i = 0;
    for (int k = 0; k < 120; ++k) {
      in.rate_step(Vec3<double>(10, 0, 0));
      max_i = std::max(max_i, std::abs(in.control.rate_loop().integrator()[0]));
    }
    double reverse = 0;
    for (int k = 0; k < 400; ++k) {
      in.rate_step(Vec3<double>::Zero());
      reverse = std::min(reverse, in.plant.state().rates.x());
    }
    CHECK(max_i < 0.01);
    CHECK(reverse > -0.5);
    CHECK(std::abs(in.plant.state().rates.x()) < 0.05);
  }
}

TEST_CASE("closed loop: loop rates are parameters and decimate as configured", "[closed_loop]") {
  Autopilot<float> ap;
  AutopilotParams<float> p;
  const RotorGeometry<double> g = geometry(x500());
  p.geometry.x = g.x.cast<float>();
  p.geometry.y = g.y.cast<float>();
  p.geometry.spin = g.spin.cast<float>();
  p.geometry.max_thrust = float(g.max_thrust);
  p.geometry.yaw_per_thrust = float(g.yaw_per_thrust);
  p.position_rate_hz = 50;
  p.velocity_rate_hz = 100;
  p.attitude_rate_hz = 200;
  REQUIRE(ap.configure(p).ok());
  CHECK(ap.position_loop().axis(0).params().dt == Approx(0.02f));
  CHECK(ap.rate_loop().axis(0).params().dt == Approx(0.0025f));
  Estimate<float> est;
  est.position = Vec3<float>(0, 0, -5);
  est.landed = false;
  TrajectorySetpoint<float> sp;
  sp.position = est.position;
  AutopilotLog<float> log;
  int counts[4] = {0, 0, 0, 0};
  for (int k = 0; k < 400; ++k) {
    ap.step(est, sp, &log);
    for (int b = 0; b < 4; ++b) counts[b] += (log.ran >> b) & 1;
  }
  CHECK(counts[0] == 50);
  CHECK(counts[1] == 100);
  CHECK(counts[2] == 200);
  CHECK(counts[3] == 400);
  p.position_rate_hz = 150;  // 400 / 150 is not an integer
  CHECK(std::string(ap.configure(p).parameter) == "position_rate_hz");
  p.position_rate_hz = 800;
  CHECK(std::string(ap.configure(p).parameter) == "position_rate_hz");
  p.position_rate_hz = 50;
  p.attitude.rate_p[0] = -1;
  CHECK(std::string(ap.configure(p).parameter) == "rate_p");
  CHECK(ap.position_loop().axis(0).params().dt == Approx(0.02f));  // the valid set is kept
}

TEST_CASE("closed loop: a sensor dropout is ridden out", "[closed_loop]") {
  SimulationParams p = noiseless();
  p.faults.dropout.start_time = 2.0;
  p.faults.dropout.end_time = 2.3;
  Simulation<Autopilot<float>> sim;
  REQUIRE(sim.configure(p, AutopilotParams<float>{}).ok());
  const Vec3<double> p0(0, 0, -10);
  sim.reset(hovering_at(p0));
  TrajectorySetpoint<double> sp;
  sp.position = p0;
  double worst = 0;
  for (int k = 0; k < 400 * 10; ++k) {
    const auto r = sim.step(sp);
    REQUIRE(r.command.allFinite());
    worst = std::max(worst, (r.truth.position - p0).norm());
  }
  // At trim the held commands are the hover commands, so 0.3 s blind costs almost nothing.
  CHECK(worst < 0.05);
  CHECK((sim.plant().state().position - p0).norm() < 0.01);
}

namespace {
// A stand-in for RCAC: adds a constant and counts resets.
struct ConstantAugmentation {
  float value = 0.01f;
  int resets = 0;
  float step(float, float, float) { return value; }
  void reset() { ++resets; }
};
}  // namespace

TEST_CASE("closed loop: an augmentation plugs into a loop and restarts at take-off",
          "[closed_loop]") {
  using AP = Autopilot<float, control::NoAugmentation<float>, control::NoAugmentation<float>,
                       control::NoAugmentation<float>, ConstantAugmentation>;
  Simulation<AP> sim;
  REQUIRE(sim.configure(noiseless(), AutopilotParams<float>{}).ok());
  sim.reset();  // on the ground
  const int resets_before = sim.autopilot().rate_loop().axis(1).augmentation().resets;
  TrajectorySetpoint<double> sp;
  sp.position = Vec3<double>(0, 0, -2);
  bool saw_ground = false, saw_air = false;
  for (int k = 0; k < 400 * 3; ++k) {
    const auto r = sim.step(sp);
    if (r.log.landed) {
      saw_ground = true;
      CHECK(r.log.rate.adaptive.isZero());  // not stepped on the ground
    } else if (saw_ground) {
      saw_air = true;
      CHECK(r.log.rate.adaptive[1] == Approx(0.01f));
    }
  }
  CHECK(saw_air);
  CHECK(sim.autopilot().rate_loop().axis(1).augmentation().resets == resets_before + 1);
}

TEST_CASE("closed loop: the autopilot step and the mission setpoint do not allocate",
          "[closed_loop]") {
  Simulation<Autopilot<float>> sim;
  REQUIRE(sim.configure(SimulationParams{}, AutopilotParams<float>{}).ok());
  Mission<float, 16> mission;
  HilbertParams<float> hp;
  std::array<Vec3<float>, 16> wp{};
  int n = 0;
  REQUIRE(hilbert_waypoints(hp, wp.data(), 16, n).ok());
  REQUIRE(mission.configure(MissionParams<float>{}, Vec3<float>::Zero(), wp.data(), n).ok());
  Estimate<float> est;
  est.landed = false;
  AutopilotLog<float> log;
  RotorCommand<float> u = RotorCommand<float>::Zero();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 4000; ++k) {
    est.position = Vec3<float>(0.001f * float(k), 0, -5);
    u += sim.autopilot().step(est, mission.setpoint(0.0025f * float(k)), &log);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(u.allFinite());
}

TEST_CASE("closed loop: a NaN yaw set-point keeps the last heading", "[closed_loop]") {
  // The autopilot computes the heading's cos/sin only when the yaw set-point changes; a NaN yaw
  // must neither reach the attitude set-point nor idle the rotors: the flight goes on exactly as if
  // the last yaw were still asked for.
  Simulation<Autopilot<float>> held, nan;
  REQUIRE(held.configure(noiseless(), AutopilotParams<float>{}).ok());
  REQUIRE(nan.configure(noiseless(), AutopilotParams<float>{}).ok());
  const Vec3<double> p0(0, 0, -10);
  held.reset(hovering_at(p0));
  nan.reset(hovering_at(p0));
  TrajectorySetpoint<double> sp;
  sp.position = p0;
  sp.yaw = 0.5;
  TrajectorySetpoint<double> sp_nan = sp;
  for (int k = 0; k < 400 * 6; ++k) {
    if (k == 400 * 2) sp_nan.yaw = std::numeric_limits<double>::quiet_NaN();
    const auto a = held.step(sp);
    const auto b = nan.step(sp_nan);
    REQUIRE(b.command.allFinite());
    REQUIRE(b.command.minCoeff() > 0.1);  // never idled
    REQUIRE(a.command == b.command);
  }
  CHECK(nan.plant().state().position == held.plant().state().position);
  const Quat<double> q = nan.plant().state().attitude;
  CHECK(2 * std::atan2(q.z(), q.w()) == Approx(0.5).margin(0.05));
}
