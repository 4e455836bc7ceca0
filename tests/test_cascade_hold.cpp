// The cascade hold (AutopilotParams::cascade_hold, RcacAugmentation::hold) and the trim a loop
// outputs on a non-finite measurement (AxisLoop), in the closed loop: docs/robustness.md.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "bit_identical.hpp"
#include "hover_start.hpp"
#include "rcac/control/rcac_augmentation.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/sim/sim.hpp"

using namespace rcac;
using namespace rcac::vehicle;
using rcac_test::bit_identical;

namespace {

using Aug = control::RcacAugmentation<double, RegressorKind::PI>;

Aug::Params pi_params(bool gate) {
  Aug::Params p;
  p.updater.set_p0(1e-2);
  p.updater.ru = 0.1;
  p.updater.filter << 0.0, -10.0;
  p.regressor.dt = 0.0025;
  p.gate.enabled = gate;
  p.gate.max_measurement = 10.0;
  p.gate.hold = 5;
  return p;
}

using AP = AdaptiveAutopilot<double>;

// Hover at 10 m under gyro noise, with the pitch gyro NaN during [t0, t1): theta of G_q, G_v and
// G_r (pitch / x axes) sampled at every step.
struct HoverRun {
  std::vector<double> t, att, vel_p, vel_i, pos;
  double worst = 0.0;
};

HoverRun hover_with_nan_gyro(bool cascade_hold, double t0, double t1, double duration) {
  SimulationParams sp;
  sp.sensors.gyro_noise = 0.05;
  sp.faults.nan.channel = SensorChannel::gyro_y;
  sp.faults.nan.start_time = t0;
  sp.faults.nan.end_time = t1;
  AutopilotParams<double> ap;
  ap.cascade_hold = cascade_hold;
  auto sim = std::make_unique<Simulation<AP>>();
  REQUIRE(sim->configure(sp, ap).ok());
  auto p = default_adaptive_params(sim->autopilot().params());
  long_flight_protections(p);
  REQUIRE(configure_adaptive(sim->autopilot(), p).ok());
  const TrajectorySetpoint<double> hover = rcac_test::start_hover(*sim);
  HoverRun r;
  const int steps = static_cast<int>(duration * 400.0);
  for (int k = 0; k < steps; ++k) {
    sim->step(hover);
    AP& a = sim->autopilot();
    r.t.push_back(sim->time());
    r.att.push_back(a.attitude_loop().axis(1).augmentation().theta()(0));
    r.vel_p.push_back(a.velocity_loop().axis(0).augmentation().theta()(0));
    r.vel_i.push_back(a.velocity_loop().axis(0).augmentation().theta()(1));
    r.pos.push_back(a.position_loop().axis(0).augmentation().theta()(0));
    r.worst = std::max(r.worst, (sim->plant().state().position - hover.position).norm());
  }
  return r;
}

}  // namespace

TEST_CASE("cascade hold: hold() freezes adaptation, independently of the gate's own freeze",
          "[cascade_hold]") {
  Aug held, ref;
  REQUIRE(held.configure(pi_params(true)).ok());
  REQUIRE(ref.configure(pi_params(true)).ok());
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.05);
  double uh = 0.0, ur = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double e = 0.1 * std::sin(0.05 * k) + n(rng);
    uh = held.step_adaptive(e, 0.0, uh);
    ur = ref.step_adaptive(e, 0.0, ur);
  }
  REQUIRE(held.theta() == ref.theta());
  // Held: theta stays while the reference adapts; u still uses the held theta.
  held.hold(true);
  const Aug::Vector frozen = held.theta();
  for (int k = 0; k < 50; ++k) {
    const double e = 0.3 + n(rng);
    uh = held.step_adaptive(e, 0.0, uh);
    ur = ref.step_adaptive(e, 0.0, ur);
    REQUIRE(held.theta() == frozen);
    REQUIRE(held.status() == StepStatus::frozen);
  }
  CHECK((ref.theta() - frozen).norm() > 0.0);
  // An outlier while held: the gate's freeze outlasts the hold by its `hold` samples.
  uh = held.step_adaptive(-50.0, 0.0, uh);  // |y| = 50 > 10: implausible
  CHECK(held.gate_frozen());
  held.hold(false);
  for (int k = 0; k < 5; ++k) {
    uh = held.step_adaptive(0.1, 0.0, uh);
    REQUIRE(held.theta() == frozen);
  }
  uh = held.step_adaptive(0.1, 0.0, uh);  // the gate's hold is over: adapting again
  uh = held.step_adaptive(0.12, 0.0, uh);
  CHECK_FALSE(held.gate_frozen());
  CHECK(held.status() == StepStatus::updated);
  // The gate releasing its freeze does not release a hold.
  held.hold(true);
  const Aug::Vector frozen2 = held.theta();
  uh = held.step_adaptive(-50.0, 0.0, uh);
  for (int k = 0; k < 10; ++k) uh = held.step_adaptive(0.1, 0.0, uh);
  CHECK_FALSE(held.gate_frozen());
  CHECK(held.theta() == frozen2);
  // reset() releases it.
  held.reset();
  CHECK_FALSE(held.held());
}

TEST_CASE("cascade hold: a NaN pitch gyro holds G_q, G_v and G_r's adaptation over the fault and "
          "0.1 s after; without the hold G_q adapts on an error it cannot act on",
          "[cascade_hold]") {
  const double t0 = 6.0, t1 = 7.0;
  const HoverRun on = hover_with_nan_gyro(true, t0, t1, 9.0);
  const HoverRun off = hover_with_nan_gyro(false, t0, t1, 9.0);
  // The rate loop sees the first NaN at the step at t0; the outer loops hold from the next tick
  // until 0.1 s after the last NaN.
  std::size_t k0 = 0, k1 = 0, kr = 0;
  for (std::size_t k = 0; k < on.t.size(); ++k) {
    if (on.t[k] <= t0 + 0.0025) k0 = k;
    if (on.t[k] <= t1 + 0.0025) k1 = k;
    if (on.t[k] <= t1 + 0.1) kr = k;
  }
  for (std::size_t k = k0 + 1; k <= kr; ++k) {
    INFO("t = " << on.t[k]);
    REQUIRE(bit_identical(on.att[k], on.att[k0 + 1]));
    REQUIRE(bit_identical(on.vel_p[k], on.vel_p[k0 + 1]));
    REQUIRE(bit_identical(on.vel_i[k], on.vel_i[k0 + 1]));
    REQUIRE(bit_identical(on.pos[k], on.pos[k0 + 1]));
  }
  // Before the fault both flights are the same flight.
  CHECK(bit_identical(on.att[k0 - 1], off.att[k0 - 1]));
  // Without the hold G_q's theta moves during the fault; with it, it adapts again after.
  CHECK(std::abs(off.att[k1] - off.att[k0]) > 1e-3);
  CHECK(std::abs(on.att.back() - on.att[kr]) > 0.0);
  CHECK(on.worst < 1.0);
}

TEST_CASE("trim on a NaN measurement: a 1 s NaN pitch gyro in hover keeps the adaptive vehicle "
          "within a metre", "[cascade_hold]") {
  // Holding the last output instead held one noisy instant of the P, D and adaptive terms,
  // which drove the axis open-loop: metres off, and on the mission into the ground.
  for (const bool hold : {true, false}) {
    INFO("cascade hold " << hold);
    const HoverRun r = hover_with_nan_gyro(hold, 6.0, 7.0, 12.0);
    CHECK(r.worst < 1.0);
  }
}
