// The adaptation's supervisor (control/supervisor.hpp), the augmentation's supervision hooks
// (share, suspend, checkpoints; control/rcac_augmentation.hpp), the gyro consistency monitor
// (autopilot/rate_consistency.hpp) and, in closed loop, the property the supervisor exists for: a
// gyro fault the gate cannot see is detected and the adapted gains never keep what they learned
// from it (docs/robustness.md "The supervisor").
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "hover_start.hpp"
#include "rcac/control/rcac_augmentation.hpp"
#include "rcac/control/supervisor.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/autopilot/rate_consistency.hpp"
#include "rcac/sim/sim.hpp"

using namespace rcac;
using namespace rcac::vehicle;

namespace {

template <class T>
bool same(T a, T b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

using Aug = control::RcacAugmentation<double, RegressorKind::PI>;

// The rate loop's hyperparameters without its gate (random test errors jump more than its slew
// bound allows, and the gate would keep adaptation frozen).
Aug::Params rate_params() {
  AutopilotParams<double> ap;
  Aug::Params p = default_adaptive_params(ap).rate[1];
  p.gate.enabled = false;
  return p;
}

}  // namespace

TEST_CASE("supervisor: parameters are rejected under their names", "[supervisor]") {
  control::AdaptationSupervisor<double> s;
  control::SupervisorParams<double> p;
  p.enabled = true;
  REQUIRE(s.configure(p, 0.0025).ok());
  p.checkpoint_s = 0.0;
  CHECK(std::string(s.configure(p, 0.0025).parameter) == "supervisor.checkpoint_s");
  p = {};
  p.fade_in_s = -1.0;
  CHECK(std::string(s.configure(p, 0.0025).parameter) == "supervisor.fade_in_s");
  RateConsistency<double> c;
  RateConsistencyParams<double> q;
  q.threshold = 0.0;
  CHECK(std::string(c.configure(q, 0.0025).parameter) == "consistency.threshold");
  q = {};
  q.tau = 0.001;
  CHECK(std::string(c.configure(q, 0.0025).parameter) == "consistency.tau");
  q = {};
  q.stale_samples = -1;
  CHECK(std::string(c.configure(q, 0.0025).parameter) == "consistency.stale_samples");
}

TEST_CASE("supervisor: checkpoints, one restore per alarm, fades and resumes", "[supervisor]") {
  control::AdaptationSupervisor<double> s;
  control::SupervisorParams<double> p;
  p.enabled = true;
  p.checkpoint_s = 0.01;  // 4 ticks
  p.fade_out_s = 0.01;    // 4 ticks
  p.clear_s = 0.02;       // 8 ticks
  p.fade_in_s = 0.02;     // 8 ticks
  REQUIRE(s.configure(p, 0.0025).ok());
  int checkpoints = 0;
  for (int k = 0; k < 12; ++k) checkpoints += s.update(false).checkpoint ? 1 : 0;
  CHECK(checkpoints == 3);
  // The alarm: a restore on its first tick only, the share falls to 0 in 4 ticks and stays.
  int restores = 0;
  for (int k = 0; k < 10; ++k) {
    const auto a = s.update(true);
    restores += a.restore ? 1 : 0;
    CHECK_FALSE(a.checkpoint);
    if (k >= 3) CHECK(same(s.share(), 0.0));
  }
  CHECK(restores == 1);
  CHECK(s.alarms() == 1);
  CHECK(s.state() == control::AdaptationSupervisor<double>::State::alarm);
  // Clear for 8 ticks (still alarm, share 0), then 8 ticks of fade-in, then resume.
  int k = 0;
  bool resumed = false;
  double last = 0.0;
  while (!resumed && k < 40) {
    const auto a = s.update(false);
    CHECK(s.share() >= last);
    last = s.share();
    resumed = a.resume;
    ++k;
  }
  CHECK(resumed);
  CHECK(k >= 8 + 8);
  CHECK(k <= 8 + 8 + 2);
  CHECK(same(s.share(), 1.0));
  CHECK(s.state() == control::AdaptationSupervisor<double>::State::nominal);
  // An alarm during the fade-in goes back to alarm without a second restore.
  for (int i = 0; i < 12; ++i) s.update(i < 1);
  int j = 0;
  while (s.state() != control::AdaptationSupervisor<double>::State::recovering && j < 40) {
    s.update(false);
    ++j;
  }
  REQUIRE(s.state() == control::AdaptationSupervisor<double>::State::recovering);
  s.update(false);
  CHECK_FALSE(s.update(true).restore);
  CHECK(s.alarms() == 2);
  // Disabled: no action at all.
  control::AdaptationSupervisor<double> off;
  REQUIRE(off.configure(control::SupervisorParams<double>{}, 0.0025).ok());
  const auto a = off.update(true);
  CHECK_FALSE((a.restore || a.checkpoint || a.share_changed || a.resume));
}

TEST_CASE("supervisor: the augmentation's share, suspension and checkpoints", "[supervisor]") {
  Aug a, b;
  REQUIRE(a.configure(rate_params()).ok());
  REQUIRE(b.configure(rate_params()).ok());
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.3);
  double va = 0.0, vb = 0.0;
  // Share 1 set explicitly is the unsupervised step bit for bit.
  b.set_share(1.0);
  for (int k = 0; k < 400; ++k) {
    const double e = n(rng), r = n(rng);
    const double ua = a.step_adaptive(e, r, va), ub = b.step_adaptive(e, r, vb);
    REQUIRE(same(ua, ub));
    va = ua;
    vb = ub;
    if (k == 200) {
      a.checkpoint();
      b.checkpoint();
    }
  }
  const Aug::Vector saved = a.updater().theta();
  a.checkpoint();  // the slots: theta at step 200 (older), now (newer)
  REQUIRE(a.restore_checkpoint());
  // The restored state is the one saved at step 200, not the current one.
  CHECK_FALSE((a.updater().theta() - saved).isZero(0.0));
  CHECK((a.checkpoint_theta() - a.updater().theta()).isZero(0.0));
  // Suspended: theta does not move; the hold and the gate do not release it.
  a.suspend(true);
  const Aug::Vector frozen = a.updater().theta();
  for (int k = 0; k < 200; ++k) {
    va = a.step_adaptive(n(rng), n(rng), va);
    a.hold(k % 2 == 0);
  }
  a.hold(false);
  CHECK((a.updater().theta() - frozen).isZero(0.0));
  a.suspend(false);
  for (int k = 0; k < 200; ++k) va = a.step_adaptive(n(rng), n(rng), va);
  CHECK_FALSE((a.updater().theta() - frozen).isZero(0.0));
  // Share: u scales, 0 is exactly the fixed-gain loop's nothing, clamped, NaN ignored.
  Aug c = a;
  c.set_share(0.25);
  Aug d = a;
  const double e = 0.2, r = 0.1;
  const double full = d.step_adaptive(e, r, va);
  const double quarter = c.step_adaptive(e, r, va);
  CHECK(quarter == Approx(0.25 * full).epsilon(1e-12));
  c.set_share(-3.0);
  CHECK(same(c.share(), 0.0));
  c.set_share(std::nan(""));
  CHECK(same(c.share(), 0.0));
  CHECK_FALSE(std::abs(c.step_adaptive(e, r, 0.0)) > 0.0);
  c.reset();
  CHECK(same(c.share(), 1.0));
  CHECK_FALSE(c.suspended());
}

namespace {
// A body turning with a known rate profile: truth attitude integrated exactly per step, the gyro
// and the attitude estimate as the simulation's sensors make them.
struct Body {
  Quat<double> q = Quat<double>::Identity();
  std::mt19937 rng{11};
  std::normal_distribution<double> n{0.0, 1.0};
  Vec3<double> rate(double t) const {
    return Vec3<double>(1.0 * std::sin(2.0 * t), 0.6 * std::cos(3.0 * t), 0.3 * std::sin(t));
  }
  Vec3<double> noise(double s) { return Vec3<double>(s * n(rng), s * n(rng), s * n(rng)); }
};

// The check with its defaults (enabled), stale test after `stale` samples, at 400 Hz.
RateConsistencyParams<double> check_params(int stale = 20) {
  RateConsistencyParams<double> p;
  p.enabled = true;
  p.stale_samples = stale;
  return p;
}
}  // namespace

TEST_CASE("rate consistency: silent on a healthy gyro, the gyro's error as the residual",
          "[supervisor]") {
  const double dt = 0.0025;
  RateConsistency<double> c;
  const RateConsistencyParams<double> p = check_params();
  REQUIRE(c.configure(p, dt).ok());
  Body b;
  double worst = 0.0;
  const Vec3<double> bias(0.2, -0.1, 0.05);
  double t = 0.0;
  for (int k = 0; k < 40000; ++k, t += dt) {  // 100 s, 1 rad/s manoeuvres, gyro sigma 0.05
    const Vec3<double> w = b.rate(t);
    const Vec3<double> gyro = w + b.noise(0.05) + (k >= 20000 ? bias : Vec3<double>::Zero());
    const Quat<double> est = (b.q * Sensors::small_rotation(b.noise(0.002))).normalized();
    const bool suspect = c.update(gyro, est);
    if (k < 20000) {
      CHECK_FALSE(suspect);
      if (k > 400) worst = std::max(worst, c.residual().cwiseAbs().maxCoeff());
    }
    b.q = (b.q * rotation_exp<double>(w * dt)).normalized();
  }
  // Healthy: the residual's peak is a small fraction of the threshold.
  CHECK(worst < 0.25 * p.threshold);
  // A constant gyro error b leaves r = -b (the truth minus the reading), to the noise.
  for (int i = 0; i < 3; ++i) CHECK(c.residual()[i] == Approx(-bias[i]).margin(0.03));
}

TEST_CASE("rate consistency: a frozen or stuck axis is found, the stale test alone or the residual",
          "[supervisor]") {
  const double dt = 0.0025;
  for (int stale : {20, 0}) {
    RateConsistency<double> c;
    const RateConsistencyParams<double> p = check_params(stale);
    REQUIRE(c.configure(p, dt).ok());
    Body b;
    double t = 0.0, stuck = 0.0;
    int found = -1, apart = -1;
    for (int k = 0; k < 4000; ++k, t += dt) {
      const Vec3<double> w = b.rate(t);
      Vec3<double> gyro = w + b.noise(0.01);
      if (k == 2000) stuck = gyro[0];
      if (k >= 2000) gyro[0] = stuck;  // the roll axis freezes
      // When the true rate has moved 0.1 rad/s past the threshold from the frozen reading.
      if (k >= 2000 && apart < 0 && std::abs(w[0] - stuck) > p.threshold + 0.1) apart = k;
      const Quat<double> est = (b.q * Sensors::small_rotation(b.noise(0.002))).normalized();
      const bool suspect = c.update(gyro, est);
      if (k < 2000) REQUIRE_FALSE(suspect);
      if (suspect && found < 0) {
        found = k;
        CHECK((c.suspect() & 1u) != 0);
      }
      b.q = (b.q * rotation_exp<double>(w * dt)).normalized();
    }
    REQUIRE(found >= 2000);
    if (stale > 0) CHECK(found - 2000 == stale - 1);  // the 20th equal reading
    else {
      // The residual: found once the true rate is that far off, within the filters' lag.
      REQUIRE(apart > 0);
      CHECK(found <= apart + 40);
    }
  }
}

TEST_CASE("rate consistency: an estimate that repeats (a slower estimator, a frozen one) is no "
          "evidence against the gyro",
          "[supervisor]") {
  const double dt = 0.0025;
  RateConsistency<double> c;
  const RateConsistencyParams<double> p = check_params();
  REQUIRE(c.configure(p, dt).ok());
  Body b;
  double t = 0.0;
  Quat<double> held = b.q;
  int suspects = 0;
  for (int k = 0; k < 12000; ++k, t += dt) {  // 30 s of 1 rad/s manoeuvres, healthy gyro
    const Vec3<double> w = b.rate(t);
    const Vec3<double> gyro = w + b.noise(0.01);
    const Quat<double> fresh = (b.q * Sensors::small_rotation(b.noise(0.002))).normalized();
    // 0-10 s: the estimate refreshed every third tick (133 Hz); 10-12 s: frozen for 2 s; then every
    // tick again.
    if (k < 4000 ? k % 3 == 0 : (k < 4800 ? k == 4000 : true)) held = fresh;
    suspects += c.update(gyro, held) ? 1 : 0;
    b.q = (b.q * rotation_exp<double>(w * dt)).normalized();
  }
  CHECK(suspects == 0);
  // The same frozen estimate without the repeat test would have made the gyro suspect: the
  // vehicle turns at up to 1 rad/s while the estimate stands still. Checked on the monitor with a
  // frozen estimate that is not bit-equal (1 ulp of jitter on w).
  RateConsistency<double> d;
  REQUIRE(d.configure(p, dt).ok());
  Body e;
  t = 0.0;
  int found = -1;
  Quat<double> frozen = e.q;
  for (int k = 0; k < 4800; ++k, t += dt) {
    const Vec3<double> w = e.rate(t);
    const Quat<double> fresh = (e.q * Sensors::small_rotation(e.noise(0.002))).normalized();
    if (k <= 4000) frozen = fresh;
    Quat<double> est = frozen;
    if (k > 4000) est.w() = std::nextafter(est.w(), (k % 2) ? 2.0 : 0.0);
    if (d.update(w + e.noise(0.01), est) && found < 0) found = k;
    e.q = (e.q * rotation_exp<double>(w * dt)).normalized();
  }
  CHECK(found > 4000);
}

namespace {
using SupervisedSim = Simulation<AdaptiveAutopilot<double>>;

// A slow 2 m circle 10 m up (so that the loops adapt), gyro sigma 0.02, seed 9; with `stuck`, the
// roll gyro frozen during [20, 21.5) s.
std::unique_ptr<SupervisedSim> circle_flight(bool stuck) {
  SimulationParams sp;
  sp.sensors.gyro_noise = 0.02;
  sp.sensors.seed = 9;
  if (stuck) {
    sp.faults.stuck.channel = SensorChannel::gyro_x;
    sp.faults.stuck.start_time = 20.0;
    sp.faults.stuck.end_time = 21.5;
  }
  AutopilotParams<double> ap;
  supervise_adaptation(ap);
  auto sim = std::make_unique<SupervisedSim>();
  REQUIRE(sim->configure(sp, ap).ok());
  auto p = default_adaptive_params(sim->autopilot().params());
  long_flight_protections(p);
  REQUIRE(configure_adaptive(sim->autopilot(), p).ok());
  return sim;
}

TrajectorySetpoint<double> circle(const TrajectorySetpoint<double>& hover, double t) {
  TrajectorySetpoint<double> s = hover;
  s.position.x() += 2.0 * std::sin(0.3 * t);
  s.position.y() += 2.0 * std::cos(0.3 * t) - 2.0;
  return s;
}
}  // namespace

TEST_CASE("supervisor in closed loop: a frozen roll gyro; the gains never keep the fault",
          "[supervisor]") {
  using State = control::AdaptationSupervisor<double>::State;
  // The flight without the fault: its largest tracking error.
  double nominal_error = 0.0;
  {
    auto sim = circle_flight(false);
    const TrajectorySetpoint<double> hover = rcac_test::start_hover(*sim);
    for (int k = 0; k < 14000; ++k) {
      const auto r = sim->step(circle(hover, sim->time()));
      nominal_error = std::max(nominal_error, (r.truth.position - r.setpoint.position).norm());
    }
    CHECK(sim->autopilot().supervisor().alarms() == 0);
  }
  auto sim = circle_flight(true);
  const TrajectorySetpoint<double> hover = rcac_test::start_hover(*sim);
  // The gains of every tick before the fault.
  std::vector<std::array<double, 18>> history;
  std::array<double, 18> held{};
  bool alarmed = false, resumed = false, moved = false;
  double alarm_time = -1.0, resume_time = -1.0, error = 0.0;
  for (int k = 0; k < 14000; ++k) {
    const double t = sim->time();
    const auto r = sim->step(circle(hover, t));
    REQUIRE(r.truth.position.allFinite());
    error = std::max(error, (r.truth.position - r.setpoint.position).norm());
    const auto g = adapted_gains(sim->autopilot());
    const State state = sim->autopilot().supervisor().state();
    if (t < 20.0) history.push_back(g);
    if (!alarmed && state == State::alarm) {
      alarmed = true;
      alarm_time = t;
      held = g;
      // Restored: exactly the gains of a tick before the fault began.
      bool found = false;
      for (const auto& h : history) found = found || h == g;
      CHECK(found);
      CHECK(g != history.back());  // and not what it had learned by the alarm
      CHECK(sim->autopilot().consistency().substituted() == 1u);  // roll on the observed rate
    }
    if (alarmed && !resumed) {
      if (state == State::nominal) {
        resumed = true;
        resume_time = t;
      } else {
        moved = moved || g != held;  // suspended through the alarm and the fade-in
      }
    }
  }
  REQUIRE(alarmed);
  CHECK(alarm_time >= 20.0);
  CHECK(alarm_time < 20.06);  // the 20th equal reading, 47.5 ms after the fault
  CHECK_FALSE(moved);
  REQUIRE(resumed);
  CHECK(resume_time > 21.5 + 1.9);  // the fault, 1 s clear, 1 s fade-in
  CHECK(sim->autopilot().supervisor().alarms() == 1);
  // The roll axis flew on the observed rate meanwhile: the fault costs at most a few centimetres
  // of tracking (without the check the vehicle is metres off, docs/robustness.md).
  CHECK(error < nominal_error + 0.05);
}
