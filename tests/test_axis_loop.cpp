// Layer-2 loop block: hand-computed P / PI / PID sequences, alpha, anti-windup, landed, the
// augmentation slot, report_applied, validation.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "rcac/control/control.hpp"

using namespace rcac;
using namespace rcac::control;

namespace {

template <class S>
AxisLoopParams<S> pid(S kp, S ki, S kd, S dt) {
  AxisLoopParams<S> p;
  p.kp = kp;
  p.ki = ki;
  p.kd = kd;
  p.dt = dt;
  return p;
}

// Records what the loop hands to the augmentation and returns a fixed value.
template <class S>
struct FakeAugmentation {
  S value = S(0);
  S last_error = S(-99), last_setpoint = S(-99), last_applied = S(-99);
  int calls = 0, resets = 0;
  S step(S e, S r, S applied_prev) {
    last_error = e;
    last_setpoint = r;
    last_applied = applied_prev;
    ++calls;
    return value;
  }
  void reset() { ++resets; }
};

}  // namespace

TEMPLATE_TEST_CASE("axis loop: P output is K_p e, limited", "[axis_loop]", float, double) {
  using S = TestType;
  AxisLoop<S> loop;
  auto p = pid<S>(S(2), S(0), S(0), S(0.01));
  p.output_min = S(-3);
  p.output_max = S(1);
  REQUIRE(loop.configure(p).ok());
  CHECK(loop.step(S(0.25), S(0)) == Approx(0.5));
  CHECK(loop.step(S(1), S(1.5)) == Approx(-1.0));
  CHECK(loop.step(S(1), S(0)) == Approx(1.0));  // 2 clipped to output_max
  CHECK(loop.state().saturated);
  CHECK(loop.step(S(-5), S(0)) == Approx(-3.0));
  CHECK(loop.step(S(0), S(0.1), S(0), S(0.7)) == Approx(0.7 - 0.2));  // feedforward added
}

TEMPLATE_TEST_CASE("axis loop: PI sequence, integral of past errors", "[axis_loop]", float, double) {
  using S = TestType;
  AxisLoop<S> loop;
  REQUIRE(loop.configure(pid<S>(S(1), S(0.5), S(0), S(0.1))).ok());
  // u_k = e_k + I_k, I_{k+1} = I_k + 0.5 * 0.1 * e_k
  const S e[4] = {S(1), S(1), S(-2), S(0)};
  const double u[4] = {1.0, 1.05, -2.0 + 0.1, 0.0 + 0.1 - 0.1};
  for (int k = 0; k < 4; ++k) CHECK(loop.step(e[k], S(0)) == Approx(u[k]).margin(1e-6));
  CHECK(loop.state().integrator == Approx(0.0).margin(1e-6));
}

TEMPLATE_TEST_CASE("axis loop: PID with D on the measured derivative", "[axis_loop]", float,
                   double) {
  using S = TestType;
  AxisLoop<S> loop;
  REQUIRE(loop.configure(pid<S>(S(0.15), S(0.2), S(0.003), S(0.0025))).ok());
  // A setpoint step with zero measured derivative does not kick through D.
  CHECK(loop.step(S(1), S(0), S(0)) == Approx(0.15));
  // Second step: I = 0.2 * 0.0025 * 1 = 5e-4; D = -0.003 * 40.
  CHECK(loop.step(S(1), S(0.1), S(40)) == Approx(0.15 * 0.9 + 5e-4 - 0.12).epsilon(1e-5));
  // Third: I = 5e-4 + 0.2 * 0.0025 * 0.9.
  CHECK(loop.step(S(0), S(0), S(-10)) == Approx(5e-4 + 4.5e-4 + 0.03).epsilon(1e-5));
}

TEMPLATE_TEST_CASE("axis loop: alpha scales the fixed part only", "[axis_loop]", float, double) {
  using S = TestType;
  AxisLoop<S, FakeAugmentation<S>> loop;
  auto p = pid<S>(S(2), S(1), S(0.5), S(0.1));
  p.alpha = S(0.25);
  REQUIRE(loop.configure(p).ok());
  loop.augmentation().value = S(0.125);
  // fixed = 2 * 1 + 0 - 0.5 * 2 = 1; u = 0.25 * 1 + ff 0.5 + adaptive 0.125
  CHECK(loop.step(S(1), S(0), S(2), S(0.5)) == Approx(0.875));
  CHECK(loop.state().fixed == Approx(1.0));
  // alpha = 0 leaves feedforward + augmentation alone (docs/algorithm.md §1).
  REQUIRE(loop.set_alpha(S(0)).ok());
  CHECK(loop.step(S(3), S(0), S(0), S(0.5)) == Approx(0.625));
  CHECK(loop.set_alpha(S(-1)).parameter == std::string("alpha"));
}

TEMPLATE_TEST_CASE("axis loop: a large step does not wind up the integrator", "[axis_loop]", float,
                   double) {
  using S = TestType;
  AxisLoop<S> loop, unlimited;
  auto p = pid<S>(S(1), S(1), S(0), S(0.01));
  p.output_min = S(-1);
  p.output_max = S(1);
  REQUIRE(loop.configure(p).ok());
  REQUIRE(unlimited.configure(pid<S>(S(1), S(1), S(0), S(0.01))).ok());
  for (int k = 0; k < 1000; ++k) {
    CHECK(loop.step(S(10), S(0)) == Approx(1.0));
    unlimited.step(S(10), S(0));
  }
  // Without the limit the integral would hold 1 * 10 * 10 s = 100.
  CHECK(unlimited.state().integrator == Approx(100.0).epsilon(1e-4));
  CHECK(loop.state().integrator == Approx(0.0).margin(1e-12));
  // The step is over: the output follows the error at once instead of staying saturated.
  CHECK(loop.step(S(-0.1), S(0)) == Approx(-0.1));
  // Integration does continue when the error pulls the output back out of saturation.
  p.ki = S(10);
  REQUIRE(loop.configure(p).ok());
  loop.set_integrator(S(0.5));
  loop.step(S(-2), S(0));  // u = -2 + 0.5 -> clipped low, e < 0: winds up -> held
  CHECK(loop.state().integrator == Approx(0.5));
  loop.step(S(2), S(0));   // clipped high, e > 0: held
  CHECK(loop.state().integrator == Approx(0.5));
  loop.step(S(0.2), S(0));  // unsaturated: integrates
  CHECK(loop.state().integrator == Approx(0.52));
}

TEMPLATE_TEST_CASE("axis loop: integrator clamp", "[axis_loop]", float, double) {
  using S = TestType;
  AxisLoop<S> loop;
  auto p = pid<S>(S(0), S(1), S(0), S(0.1));
  p.integrator_limit = S(0.3);
  REQUIRE(loop.configure(p).ok());
  for (int k = 0; k < 10; ++k) loop.step(S(1), S(0));
  CHECK(loop.state().integrator == Approx(0.3));
  for (int k = 0; k < 20; ++k) loop.step(S(-1), S(0));
  CHECK(loop.state().integrator == Approx(-0.3));
}

TEMPLATE_TEST_CASE("axis loop: no integration and no adaptation while landed", "[axis_loop]",
                   float, double) {
  using S = TestType;
  AxisLoop<S, FakeAugmentation<S>> loop;
  REQUIRE(loop.configure(pid<S>(S(1), S(1), S(0), S(0.1))).ok());
  loop.augmentation().value = S(0.5);
  for (int k = 0; k < 10; ++k) CHECK(loop.step(S(1), S(0), S(0), S(0), true) == Approx(1.0));
  CHECK(loop.state().integrator == Approx(0.0).margin(1e-12));
  CHECK(loop.augmentation().calls == 0);
  CHECK(loop.step(S(1), S(0), S(0), S(0), false) == Approx(1.5));
  CHECK(loop.state().integrator == Approx(0.1));
  CHECK(loop.augmentation().calls == 1);
}

TEMPLATE_TEST_CASE("axis loop: augmentation is added before the limits and sees the applied output",
                   "[axis_loop]", float, double) {
  using S = TestType;
  AxisLoop<S, FakeAugmentation<S>> loop;
  auto p = pid<S>(S(1), S(0), S(0), S(0.01));
  p.output_min = S(-1);
  p.output_max = S(1);
  REQUIRE(loop.configure(p).ok());
  CHECK(loop.augmentation().resets == 1);  // configure resets
  loop.augmentation().value = S(0.3);
  CHECK(loop.step(S(0.5), S(0)) == Approx(0.8));
  CHECK(loop.augmentation().last_error == Approx(0.5));
  CHECK(loop.augmentation().last_setpoint == Approx(0.5));
  CHECK(loop.augmentation().last_applied == Approx(0.0));
  CHECK(loop.state().adaptive == Approx(0.3));
  CHECK(loop.step(S(0.9), S(0)) == Approx(1.0));  // 1.2 clipped: the sum is limited
  CHECK(loop.augmentation().last_applied == Approx(0.8));
  loop.step(S(0), S(0));
  CHECK(loop.augmentation().last_applied == Approx(1.0));  // post-limit, not 1.2
  // A later limiter's value is what the augmentation sees next.
  loop.report_applied(S(0.1));
  loop.step(S(0), S(0));
  CHECK(loop.augmentation().last_applied == Approx(0.1));
  loop.reset();
  CHECK(loop.augmentation().resets == 2);
}

TEMPLATE_TEST_CASE("axis loop: report_applied undoes integration only into saturation",
                   "[axis_loop]", float, double) {
  using S = TestType;
  AxisLoop<S> loop;
  REQUIRE(loop.configure(pid<S>(S(1), S(1), S(0), S(0.1))).ok());
  loop.step(S(1), S(0));  // I: 0 -> 0.1
  loop.report_applied(S(0.5));  // cut from 1 to 0.5 while e > 0: undo
  CHECK(loop.state().integrator == Approx(0.0).margin(1e-12));
  CHECK(loop.output() == Approx(0.5));
  loop.step(S(1), S(0));
  loop.report_applied(S(2));  // raised while e > 0: not windup, keep
  CHECK(loop.state().integrator == Approx(0.1));
  // A rounding-level difference (a mixer recomputing the moment) is not clipping.
  const S out = loop.step(S(1), S(0));
  loop.report_applied(out - S(4) * std::numeric_limits<S>::epsilon() * out);
  CHECK(loop.state().integrator == Approx(0.2));
}

TEMPLATE_TEST_CASE("axis loop: previous_saturation blocks the next step's integration toward it",
                   "[axis_loop]", float, double) {
  using S = TestType;
  AxisLoop<S> loop;
  auto p = pid<S>(S(1), S(1), S(0), S(0.1));
  p.output_max = S(1.5);
  p.antiwindup = AntiWindup::previous_saturation;
  REQUIRE(loop.configure(p).ok());
  loop.step(S(1), S(0));  // output 1, I: 0 -> 0.1 (nothing saturated before)
  CHECK(loop.state().integrator == Approx(0.1));
  loop.report_applied(S(0.5));  // the mixer cut it: unlike conditional, this step keeps its I
  CHECK(loop.state().integrator == Approx(0.1));
  loop.step(S(1), S(0));  // saturated high last step: e > 0 is not integrated
  CHECK(loop.state().integrator == Approx(0.1));
  loop.step(S(-1), S(0));  // e < 0 unwinds at once
  CHECK(loop.state().integrator == Approx(0.0).margin(1e-7));
  // The loop's own limit counts too: output 3 + I > 1.5 is clipped, the next step holds I.
  loop.step(S(3), S(0));
  const S held = loop.state().integrator;
  CHECK(loop.state().saturated);
  loop.step(S(3), S(0));
  CHECK(loop.state().integrator == Approx(double(held)));
}

TEMPLATE_TEST_CASE("axis loop: the integrator reduction of PX4's rate controller", "[axis_loop]",
                   float, double) {
  using S = TestType;
  AxisLoop<S> loop;
  auto p = pid<S>(S(0), S(2), S(0), S(0.01));
  p.integrator_reduction_error = S(4);
  REQUIRE(loop.configure(p).ok());
  // I += max(0, 1 - (e/4)^2) K_i e dt: e = 2 integrates 0.75 of 0.04, e = 5 nothing.
  loop.step(S(2), S(0));
  CHECK(loop.state().integrator == Approx(0.75 * 2 * 2 * 0.01).epsilon(1e-6));
  loop.step(S(5), S(0));
  CHECK(loop.state().integrator == Approx(0.75 * 2 * 2 * 0.01).epsilon(1e-6));
  loop.step(S(-1), S(0));
  CHECK(loop.state().integrator ==
        Approx(0.75 * 2 * 2 * 0.01 - (1 - 1.0 / 16) * 2 * 1 * 0.01).epsilon(1e-6));
}

TEMPLATE_TEST_CASE("axis loop: a non-finite input outputs the trim and keeps the state",
                   "[axis_loop]", float, double) {
  using S = TestType;
  AxisLoop<S, FakeAugmentation<S>> loop;
  REQUIRE(loop.configure(pid<S>(S(1), S(1), S(0), S(0.1))).ok());
  CHECK(loop.step(S(0.5), S(0)) == Approx(0.5));  // K_p e = 0.5, then I = 0.05
  const S nan = std::numeric_limits<S>::quiet_NaN();
  // The trim alpha I + ff, not the last output 0.5 (its P term was one instant's error).
  CHECK(loop.step(S(0.5), nan) == Approx(0.05));
  CHECK_FALSE(loop.state().valid);
  CHECK(loop.state().integrator == Approx(0.05));
  CHECK(loop.state().adaptive == Approx(0));
  CHECK(loop.state().adaptive_applied == Approx(0));
  CHECK(loop.augmentation().calls == 1);
  // With a finite feedforward it is added; alpha scales I only.
  REQUIRE(loop.set_alpha(S(0.5)).ok());
  CHECK(loop.step(S(0), S(0), std::numeric_limits<S>::infinity(), S(0.2)) == Approx(0.225));
  CHECK(loop.step(nan, S(0), S(0), nan) == Approx(0.025));
  CHECK(loop.augmentation().calls == 1);
  REQUIRE(loop.set_alpha(S(1)).ok());
  CHECK(loop.step(S(0), S(0)) == Approx(0.05));
  CHECK(loop.state().valid);
  CHECK(loop.augmentation().calls == 2);
}

TEMPLATE_TEST_CASE("axis loop: the trim a non-finite input outputs respects the limits",
                   "[axis_loop]", float, double) {
  using S = TestType;
  AxisLoop<S> loop;
  auto p = pid<S>(S(0), S(10), S(0), S(0.1));
  p.output_max = S(0.3);
  p.output_min = S(-0.3);
  REQUIRE(loop.configure(p).ok());
  loop.step(S(0.4), S(0));  // I = 0.4 -> clamped output next
  loop.step(S(0), S(0));
  const S out = loop.step(std::numeric_limits<S>::quiet_NaN(), S(0));
  CHECK(out == Approx(0.3));
  CHECK(loop.state().saturated);
}

TEMPLATE_TEST_CASE("axis loop: configure names the rejected parameter", "[axis_loop]", float,
                   double) {
  using S = TestType;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  AxisLoop<S> loop;
  const auto good = pid<S>(S(1), S(2), S(3), S(0.01));
  REQUIRE(loop.configure(good).ok());
  struct Case {
    AxisLoopParams<S> p;
    const char* name;
    ErrorCode code;
  };
  auto with = [&](auto f) {
    auto p = good;
    f(p);
    return p;
  };
  const Case cases[] = {
      {with([](auto& p) { p.kp = S(-1); }), "kp", ErrorCode::negative},
      {with([&](auto& p) { p.ki = nan; }), "ki", ErrorCode::non_finite},
      {with([](auto& p) { p.kd = std::numeric_limits<S>::infinity(); }), "kd",
       ErrorCode::non_finite},
      {with([](auto& p) { p.alpha = S(-0.1); }), "alpha", ErrorCode::negative},
      {with([](auto& p) { p.integrator_limit = S(0); }), "integrator_limit",
       ErrorCode::not_positive},
      {with([](auto& p) { p.output_max = S(0); }), "output_max", ErrorCode::not_positive},
      {with([](auto& p) { p.output_min = S(0.5); }), "output_min", ErrorCode::not_positive},
      {with([](auto& p) { p.dt = S(0); }), "dt", ErrorCode::not_positive},
      {with([&](auto& p) { p.dt = nan; }), "dt", ErrorCode::non_finite},
      {with([](auto& p) { p.integrator_reduction_error = S(0); }), "integrator_reduction_error",
       ErrorCode::not_positive},
      {with([&](auto& p) { p.integrator_reduction_error = nan; }), "integrator_reduction_error",
       ErrorCode::not_positive},
      {with([](auto& p) { p.antiwindup = static_cast<AntiWindup>(5); }), "antiwindup",
       ErrorCode::out_of_range},
  };
  for (const auto& c : cases) {
    const ConfigError e = loop.configure(c.p);
    CHECK(e.code == c.code);
    CHECK(std::string(e.parameter) == c.name);
  }
  CHECK(loop.params().kp == Approx(1.0));  // a rejected set changes nothing
  CHECK(loop.params().dt == Approx(0.01));
}

TEMPLATE_TEST_CASE("axis loop: three-axis helper runs the axes independently", "[axis_loop]",
                   float, double) {
  using S = TestType;
  using V = Eigen::Matrix<S, 3, 1>;
  AxisLoop3<S> loops;
  std::array<AxisLoopParams<S>, 3> p{pid<S>(S(1), S(0), S(0), S(1)), pid<S>(S(2), S(0), S(0), S(1)),
                                     pid<S>(S(3), S(0), S(0), S(1))};
  REQUIRE(loops.configure(p).ok());
  const V u = loops.step(V(1, 1, 1), V(0, 0.5, 2), V::Zero(), V(0, 0, 0.5), false);
  CHECK(u[0] == Approx(1.0));
  CHECK(u[1] == Approx(1.0));
  CHECK(u[2] == Approx(-2.5));
  p[1].dt = S(0);
  CHECK(std::string(loops.configure(p).parameter) == "dt");
  CHECK(loops.axis(1).params().kp == Approx(2.0));
}

TEST_CASE("axis loop: set_integrator ignores a non-finite value", "[axis_loop]") {
  using S = double;
  AxisLoop<S> loop;
  AxisLoopParams<S> p;
  p.kp = S(1);
  p.ki = S(1);
  p.dt = S(0.01);
  REQUIRE(loop.configure(p).ok());
  loop.set_integrator(S(0.25));
  loop.set_integrator(std::numeric_limits<S>::quiet_NaN());
  loop.set_integrator(std::numeric_limits<S>::infinity());
  CHECK(loop.state().integrator == Approx(0.25));
  CHECK(std::isfinite(loop.step(S(1), S(0))));
}
