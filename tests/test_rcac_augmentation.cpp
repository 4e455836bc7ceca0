// The RCAC augmentation of one loop axis (control/rcac_augmentation.hpp) and the adaptive
// autopilot's configuration (autopilot/adaptive_autopilot.hpp): the step equals a hand-driven core
// pipeline, the applied adaptive share reaches the cost, and a disabled augmentation is the
// fixed-gain loop bit for bit (axis loop and closed loop).
#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <string>

#include "rcac/control/rcac_augmentation.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/sim/sim.hpp"

using namespace rcac;
using namespace rcac::control;

namespace {

template <class S>
typename RcacAugmentation<S, RegressorKind::PI>::Params rate_params() {
  typename RcacAugmentation<S, RegressorKind::PI>::Params p;
  p.updater.set_p0(S(1e-2));
  p.updater.ru = S(0.1);
  p.updater.filter << S(0), S(-10);
  p.regressor.dt = S(0.0025);
  p.deadzone.kind = DeadzoneKind::hard;
  p.deadzone.hard.s = S(0.05);
  p.normalization.kind = NormalizationKind::erf;
  p.normalization.nu = S(1.1);
  return p;
}

AxisLoopParams<double> rate_loop_params() {
  AxisLoopParams<double> p;
  p.kp = 0.15;
  p.ki = 0.2;
  p.kd = 0.003;
  p.integrator_limit = 0.3;
  p.output_min = -0.2;
  p.output_max = 0.2;
  p.alpha = 0.5;
  p.dt = 0.0025;
  return p;
}

// Bitwise equality (the float-equal warning is an error in this project).
template <class T>
bool same(T a, T b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Records the adaptive share of the applied control the loop hands over.
struct ShareProbe {
  static constexpr bool takes_adaptive_share = true;
  double value = 0.0, last_share = -99;
  double step_adaptive(double, double, double share) {
    last_share = share;
    return value;
  }
  void reset() {}
};

}  // namespace

TEMPLATE_TEST_CASE("rcac augmentation: a step is the core pipeline driven by hand", "[rcac_aug]",
                   float, double) {
  using S = TestType;
  for (const bool in_regressor : {true, false}) {
    auto p = rate_params<S>();
    p.deadzone_in_regressor = in_regressor;
    RcacAugmentation<S, RegressorKind::PI> aug;
    REQUIRE(aug.configure(p).ok());
    Rcac<S, 2, 2> rcac;
    REQUIRE(rcac.configure(p.updater).ok());
    PidRegressor<S, RegressorKind::PI> reg;
    REQUIRE(reg.configure(p.regressor).ok());
    Deadzone<S> dz;
    REQUIRE(dz.configure(p.deadzone).ok());
    Normalization<S> g;
    REQUIRE(g.configure(p.normalization).ok());
    std::mt19937 rng(7);
    std::normal_distribution<double> n(0.0, 0.3);
    S v_prev = S(0);
    for (int k = 0; k < 500; ++k) {
      const S e = S(n(rng));
      const S share = S(0.9) * v_prev;  // as if a limiter cut 10 % of the adaptive part
      const S u = aug.step_adaptive(e, S(0), share);
      const auto phi = reg.step(in_regressor ? dz(e) : e);
      const auto r = rcac.step(g(dz(e)), phi, share);
      REQUIRE(same(u, r.u));
      REQUIRE(same(aug.output(), r.u));
      REQUIRE(aug.status() == r.status);
      v_prev = u;
    }
    CHECK(aug.theta() == rcac.theta());
    CHECK(aug.theta().norm() > S(0));  // it adapted
    aug.reset();  // take-off: theta = theta0, P = P0
    CHECK(aug.theta().isZero());
    CHECK(aug.updater().covariance() == p.updater.p0);
    CHECK(same(aug.regressor().integral(), S(0)));
  }
}

TEST_CASE("rcac augmentation: configure names the rejected parameter and keeps the old one",
          "[rcac_aug]") {
  RcacAugmentation<double, RegressorKind::PI> aug;
  auto p = rate_params<double>();
  REQUIRE(aug.configure(p).ok());
  auto bad = p;
  bad.updater.filter.setZero();
  CHECK(std::string(aug.configure(bad).parameter) == "filter");
  bad = p;
  bad.regressor.dt = -1;
  CHECK(std::string(aug.configure(bad).parameter) == "dt");
  bad = p;
  bad.deadzone.hard.s = 0;
  CHECK(std::string(aug.configure(bad).parameter) == "s");
  bad = p;
  bad.deadzone.kind = DeadzoneKind::smooth;
  bad.deadzone.smooth.s2 = bad.deadzone.smooth.s1;
  CHECK(aug.configure(bad).code == ErrorCode::inconsistent);
  bad = p;
  bad.normalization.mu = -1;
  CHECK(std::string(aug.configure(bad).parameter) == "mu");
  CHECK(aug.params().updater.filter(1) == Approx(-10));  // unchanged
  // Unconfigured (or disabled): contributes exactly zero.
  RcacAugmentation<double, RegressorKind::P> fresh;
  CHECK(same(fresh.step_adaptive(1.0, 0.0, 0.0), 0.0));
}

TEST_CASE("axis loop: the augmentation gets the adaptive share of what was applied",
          "[rcac_aug]") {
  AxisLoop<double, ShareProbe> loop;
  REQUIRE(loop.configure(rate_loop_params()).ok());
  loop.augmentation().value = 0.05;
  loop.step(0.2, 0.0);  // y_fixed = 0.03, raw = 0.015 + 0.05, not clipped
  loop.step(0.2, 0.0);
  CHECK(same(loop.augmentation().last_share, 0.05));  // exactly u_adaptive when nothing clipped
  loop.augmentation().value = 0.5;
  loop.step(0.2, 0.0);  // raw > 0.2: clipped at 0.2
  const double fixed = loop.state().fixed;
  CHECK(loop.state().applied == Approx(0.2));  // the total applied, in the loop's state
  loop.step(0.2, 0.0);
  CHECK(loop.augmentation().last_share == Approx(0.2 - 0.5 * fixed));
  loop.report_applied(0.1);  // a later limiter
  const double fixed2 = loop.state().fixed;
  loop.step(0.2, 0.0);
  CHECK(loop.augmentation().last_share == Approx(0.1 - 0.5 * fixed2));
}

TEST_CASE("axis loop: a disabled RCAC augmentation is the fixed-gain loop bit for bit",
          "[rcac_aug]") {
  AxisLoop<double> fixed;
  AxisLoop<double, RcacAugmentation<double, RegressorKind::PI>> off;
  REQUIRE(fixed.configure(rate_loop_params()).ok());
  REQUIRE(off.configure(rate_loop_params()).ok());
  auto p = rate_params<double>();
  p.enabled = false;
  REQUIRE(off.augmentation().configure(p).ok());
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const double sp = n(rng), y = n(rng), d = 10 * n(rng);
    const double a = fixed.step(sp, y, d, 0.0, k < 10);
    const double b = off.step(sp, y, d, 0.0, k < 10);
    REQUIRE(std::memcmp(&a, &b, sizeof a) == 0);
    if (k % 7 == 0) {
      fixed.report_applied(0.5 * a);
      off.report_applied(0.5 * b);
    }
    REQUIRE(same(fixed.state().integrator, off.state().integrator));
  }
}

TEST_CASE("adaptive autopilot: defaults are docs/algorithm.md §9 and validate", "[rcac_aug]") {
  using namespace rcac::vehicle;
  AutopilotParams<float> ap;
  const auto p = default_adaptive_params(ap);
  CHECK(same(p.rate[1].updater.filter(0), 0.0f));
  CHECK(same(p.rate[1].updater.filter(1), -10.0f));
  CHECK(p.rate[1].updater.p0(0, 0) == Approx(1.1e-3));
  CHECK(p.rate[1].regressor.dt == Approx(0.0025));
  CHECK(p.velocity[0].regressor.dt == Approx(0.01));
  CHECK(p.velocity[0].normalization.kind == NormalizationKind::erf);
  CHECK(p.attitude[2].updater.filter(1) == Approx(-0.1));
  CHECK(p.position[0].normalization.kind == NormalizationKind::none);
  AdaptiveAutopilot<float> a;
  REQUIRE(configure_adaptive(a, p).ok());
  auto bad = p;
  bad.velocity[2].updater.ru = -1;
  CHECK(std::string(configure_adaptive(a, bad).parameter) == "ru");
}

TEST_CASE("adaptive autopilot: every loop switched off is the fixed-gain autopilot bit for bit",
          "[rcac_aug]") {
  using namespace rcac::vehicle;
  AutopilotParams<float> ap;
  set_alpha(ap, 0.6f);
  Simulation<Autopilot<float>> fixed;
  Simulation<AdaptiveAutopilot<float>> off;
  REQUIRE(fixed.configure(SimulationParams{}, ap).ok());
  REQUIRE(off.configure(SimulationParams{}, ap).ok());
  auto p = default_adaptive_params(ap);
  p.enable(false, false, false, false);
  REQUIRE(configure_adaptive(off.autopilot(), p).ok());
  fixed.reset();
  off.reset();
  TrajectorySetpoint<double> sp;
  sp.position = Vec3<double>(2, -1, -3);
  for (int k = 0; k < 400 * 8; ++k) {
    const auto a = fixed.step(sp);
    const auto b = off.step(sp);
    REQUIRE(std::memcmp(a.command.data(), b.command.data(), sizeof(double) * 4) == 0);
  }
  CHECK(fixed.plant().state().position == off.plant().state().position);
  CHECK((fixed.plant().state().position - sp.position).norm() < 0.5);  // it flew
}
