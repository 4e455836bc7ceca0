// Plant tests: every expected value is analytic (docs/quadcopter.md "Plant").
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "rcac/sim/plant.hpp"
#include "rcac/sim/plant_params.hpp"

using namespace rcac::vehicle;
using rcac::ErrorCode;
using V3 = Vec3<double>;
using V4 = Vec4<double>;

namespace {

constexpr double kPi = 3.14159265358979323846;

Plant make_plant(const PlantParams& p) {
  Plant plant;
  const auto err = plant.configure(p);
  REQUIRE(err.ok());
  return plant;
}

// In the air at `z` (NED, < 0), rotors already at the steady state of command u.
void place(Plant& plant, const V4& u, double z, const Quat<double>& q = Quat<double>::Identity(),
           const V3& rates = V3::Zero()) {
  PlantState s;
  s.position = V3(0.0, 0.0, z);
  s.attitude = q;
  s.rates = rates;
  s.rotors = plant.rotor_state_for(u);
  plant.reset(s);
  REQUIRE_FALSE(plant.landed());
}

void run(Plant& plant, const V4& u, int steps) {
  for (int i = 0; i < steps; ++i) plant.step(u);
}

int steps_for(const Plant& plant, double seconds) {
  return static_cast<int>(std::lround(seconds / plant.params().dt));
}

}  // namespace

TEST_CASE("presets carry the figures of quadcopter.md and validate") {
  const PlantParams x = x500();
  CHECK(validate(x).ok());
  CHECK(validate(px4_sih()).ok());
  CHECK(validate(jmavsim()).ok());
  CHECK(validate(x500_gz()).ok());
  CHECK(validate(PlantParams{}).ok());
  CHECK(max_rotor_thrust(x) == Approx(8.54858));
  Plant plant = make_plant(x);
  // X500 derived figures of quadcopter.md: hover at ~757 rad/s, ~57 % of max thrust.
  CHECK(plant.hover_command() == Approx(0.5737).epsilon(1e-3));
  CHECK(plant.rotor_state_for(V4::Constant(plant.hover_command()))[0] == Approx(757.4).epsilon(1e-3));
  // Max roll torque, two rotors at full thrust on one side: 2 * 8.55 N * 0.174 m ~ 3 N m.
  CHECK(2.0 * max_rotor_thrust(x) * x.rotor_y[0] == Approx(2.975).epsilon(1e-3));
  CHECK(std::hypot(x.rotor_x[0], x.rotor_y[0]) == Approx(0.246).epsilon(1e-3));
  CHECK(max_rotor_thrust(px4_sih()) == Approx(5.0));
  CHECK(px4_sih().yaw_moment_per_thrust * 5.0 == Approx(0.1));
  CHECK(std::hypot(jmavsim().rotor_x[0], jmavsim().rotor_y[0]) == Approx(0.165));
  CHECK(jmavsim().yaw_moment_per_thrust * 4.0 == Approx(0.05));
}

TEST_CASE("free fall with zero thrust accelerates at g") {
  Plant plant = make_plant(x500());
  place(plant, V4::Zero(), -100.0);
  const int n = steps_for(plant, 2.0);
  run(plant, V4::Zero(), n);
  const double g = plant.params().gravity, t = plant.time();
  CHECK(t == Approx(2.0));
  CHECK(plant.state().position.z() == Approx(-100.0 + 0.5 * g * t * t).epsilon(1e-12));
  CHECK(plant.state().velocity.z() == Approx(g * t).epsilon(1e-12));
  CHECK(plant.acceleration().z() == Approx(g).epsilon(1e-12));
  CHECK(plant.specific_force().norm() == Approx(0.0).margin(1e-9));
  CHECK(plant.state().position.head<2>().norm() == Approx(0.0).margin(1e-12));
}

TEST_CASE("hover command holds altitude on every preset") {
  for (const PlantParams& p : {x500(), x500_gz(), px4_sih(), jmavsim()}) {
    Plant plant = make_plant(p);
    const V4 u = V4::Constant(plant.hover_command());
    place(plant, u, -10.0);
    run(plant, u, steps_for(plant, 10.0));
    CHECK(plant.state().position.z() == Approx(-10.0).epsilon(1e-10));
    CHECK(plant.state().velocity.norm() == Approx(0.0).margin(1e-9));
    CHECK(plant.state().rates.norm() == Approx(0.0).margin(1e-12));
    // Accelerometer of a hovering vehicle reads -g along z_body.
    CHECK(plant.specific_force().z() == Approx(-p.gravity).epsilon(1e-9));
  }
}

TEST_CASE("differential thrust by spin gives a pure yaw acceleration tau / Izz") {
  const PlantParams p = x500();
  Plant plant = make_plant(p);
  const double d = 0.05;
  // spin +1 rotors faster: positive (right) yaw moment; total thrust stays = weight.
  const V4 u = V4::Constant(plant.hover_command()) + d * p.rotor_spin;
  place(plant, u, -10.0);
  const double tau = 4.0 * p.yaw_moment_per_thrust * plant.max_thrust() * d;
  CHECK(plant.rotor_moment().z() == Approx(tau).epsilon(1e-12));
  CHECK(plant.rotor_moment().head<2>().norm() == Approx(0.0).margin(1e-12));
  run(plant, u, steps_for(plant, 0.5));
  CHECK(tau > 0.0);
  CHECK(plant.state().rates.z() == Approx(tau / p.inertia.z() * 0.5).epsilon(1e-10));
  CHECK(plant.state().rates.head<2>().norm() == Approx(0.0).margin(1e-12));
  CHECK(plant.state().position.z() == Approx(-10.0).epsilon(1e-10));
  // Heading after 0.5 s: psi = 1/2 (tau / Izz) t^2.
  const V3 fwd = plant.state().attitude * V3::UnitX();
  CHECK(std::atan2(fwd.y(), fwd.x()) == Approx(0.5 * tau / p.inertia.z() * 0.25).epsilon(1e-9));
}

TEST_CASE("yaw with angular drag approaches tau / c exponentially (SIH)") {
  const PlantParams p = px4_sih();
  Plant plant = make_plant(p);
  const V4 u = V4::Constant(plant.hover_command()) + 0.02 * p.rotor_spin;
  place(plant, u, -10.0);
  const double tau = 4.0 * p.yaw_moment_per_thrust * plant.max_thrust() * 0.02;
  run(plant, u, steps_for(plant, 1.0));
  const double c = p.angular_drag, I = p.inertia.z();
  CHECK(plant.state().rates.z() == Approx(tau / c * (1.0 - std::exp(-c / I * 1.0))).epsilon(1e-9));
}

TEST_CASE("jMAVSim's yaw torque follows the unlagged command") {
  const PlantParams p = jmavsim();
  Plant plant = make_plant(p);
  const V4 hover = V4::Constant(plant.hover_command());
  place(plant, hover, -10.0);
  const V4 u = hover + 0.1 * p.rotor_spin;
  plant.step(u);
  const double tau = 4.0 * p.yaw_moment_per_thrust * plant.max_thrust() * 0.1;
  // Rotor thrusts lag, but pairwise symmetric: no roll/pitch moment, yaw moment constant.
  CHECK(plant.state().rates.z() == Approx(tau / p.inertia.z() * p.dt).epsilon(1e-10));
}

TEST_CASE("rotor moments follow r x F and the spin convention of plant_params.hpp") {
  const PlantParams p = x500();
  Plant plant = make_plant(p);
  const V4 u(0.3, 0.5, 0.7, 0.9);
  place(plant, u, -10.0);
  const V4 T = plant.rotor_thrusts();
  CHECK((T - plant.max_thrust() * u).norm() == Approx(0.0).margin(1e-12));
  const V3 m = plant.rotor_moment();
  double mx = 0, my = 0, mz = 0;
  for (int i = 0; i < 4; ++i) {
    mx -= p.rotor_y[i] * T[i];
    my += p.rotor_x[i] * T[i];
    mz += p.rotor_spin[i] * p.yaw_moment_per_thrust * T[i];
  }
  CHECK(m.x() == Approx(mx).epsilon(1e-12));
  CHECK(m.y() == Approx(my).epsilon(1e-12));
  CHECK(m.z() == Approx(mz).epsilon(1e-12));
  // Physical sense: more thrust on the right rotors (0, 3) rolls left (negative roll rate).
  const double h = plant.hover_command();
  place(plant, V4(h + 0.05, h - 0.05, h - 0.05, h + 0.05), -10.0);
  plant.step(V4(h + 0.05, h - 0.05, h - 0.05, h + 0.05));
  const double tau_x = -4.0 * 0.05 * plant.max_thrust() * 0.174;
  CHECK(plant.state().rates.x() == Approx(tau_x / p.inertia.x() * p.dt).epsilon(1e-9));
  // More thrust on the front rotors (0, 2) pitches nose up (positive pitch rate).
  place(plant, V4(h + 0.05, h - 0.05, h + 0.05, h - 0.05), -10.0);
  plant.step(V4(h + 0.05, h - 0.05, h + 0.05, h - 0.05));
  CHECK(plant.state().rates.y() > 0.0);
  // geometry() hands the mixer the same figures.
  const RotorGeometry<double> g = geometry(p);
  CHECK((g.x - p.rotor_x).norm() == Approx(0.0).margin(0.0));
  CHECK((g.y - p.rotor_y).norm() == Approx(0.0).margin(0.0));
  CHECK((g.spin - p.rotor_spin).norm() == Approx(0.0).margin(0.0));
  CHECK(g.max_thrust == Approx(plant.max_thrust()));
  CHECK(g.yaw_per_thrust == Approx(0.016));
}

TEST_CASE("tilted thrust accelerates horizontally at g tan(phi) at constant altitude") {
  PlantParams p = x500();
  p.rotor_drag = 0.0;  // the analytic value is drag-free
  Plant plant = make_plant(p);
  const double phi = 20.0 * kPi / 180.0;
  const V4 u = V4::Constant(plant.hover_command() / std::cos(phi));
  place(plant, u, -10.0, Quat<double>(Eigen::AngleAxisd(phi, V3::UnitX())));
  run(plant, u, steps_for(plant, 2.0));
  const double g = p.gravity;
  // Positive roll (right side down) tilts the thrust towards +y (east).
  CHECK(plant.state().position.y() == Approx(0.5 * g * std::tan(phi) * 4.0).epsilon(1e-10));
  CHECK(plant.state().velocity.y() == Approx(g * std::tan(phi) * 2.0).epsilon(1e-10));
  CHECK(plant.state().position.z() == Approx(-10.0).epsilon(1e-10));
  CHECK(plant.state().position.x() == Approx(0.0).margin(1e-12));
}

TEST_CASE("drag acts on the air-relative velocity") {
  SECTION("linear drag (SIH) in a steady wind: v = w (1 - exp(-c t / m))") {
    const PlantParams p = px4_sih();
    Plant plant = make_plant(p);
    const V4 u = V4::Constant(plant.hover_command());
    place(plant, u, -10.0);
    plant.set_wind(V3(5.0, -2.0, 0.0));
    run(plant, u, steps_for(plant, 1.5));
    const double k = 1.0 - std::exp(-p.linear_drag / p.mass * 1.5);
    CHECK(plant.state().velocity.x() == Approx(5.0 * k).epsilon(1e-9));
    CHECK(plant.state().velocity.y() == Approx(-2.0 * k).epsilon(1e-9));
    CHECK(plant.state().position.z() == Approx(-10.0).epsilon(1e-10));
  }
  SECTION("quadratic drag (jMAVSim) free fall: v = v_t tanh(g t / v_t)") {
    const PlantParams p = jmavsim();
    Plant plant = make_plant(p);
    place(plant, V4::Zero(), -1000.0);
    run(plant, V4::Zero(), steps_for(plant, 3.0));
    const double vt = std::sqrt(p.mass * p.gravity / p.quadratic_drag);
    CHECK(plant.state().velocity.z() == Approx(vt * std::tanh(p.gravity * 3.0 / vt)).epsilon(1e-9));
  }
  SECTION("rotor drag (X500) in hover: linear in rotor speed and in-plane air speed") {
    const PlantParams p = x500();
    Plant plant = make_plant(p);
    const V4 u = V4::Constant(plant.hover_command());
    place(plant, u, -10.0);
    plant.set_wind(V3(0.0, 3.0, 0.0));
    run(plant, u, steps_for(plant, 2.0));
    const double c = p.rotor_drag * plant.state().rotors.sum();
    CHECK(plant.state().velocity.y() == Approx(3.0 * (1.0 - std::exp(-c / p.mass * 2.0))).epsilon(1e-9));
    CHECK(plant.state().velocity.x() == Approx(0.0).margin(1e-12));
  }
}

TEST_CASE("quaternion stays unit and angular momentum is conserved while tumbling") {
  PlantParams p = x500();
  p.gravity = 0.0;
  p.inertia = V3(0.02, 0.03, 0.04);
  Plant plant = make_plant(p);
  const V3 w0(4.0, -3.0, 6.0);
  place(plant, V4::Zero(), -10.0, Quat<double>(Eigen::AngleAxisd(0.3, V3(1, 2, 3).normalized())), w0);
  auto momentum = [&] { return V3(plant.state().attitude * p.inertia.cwiseProduct(plant.state().rates)); };
  auto energy = [&] { return plant.state().rates.dot(p.inertia.cwiseProduct(plant.state().rates)); };
  const V3 L0 = momentum();
  const double E0 = energy();
  double worst_norm = 0.0;
  for (int i = 0; i < steps_for(plant, 60.0); ++i) {
    plant.step(V4::Zero());
    worst_norm = std::max(worst_norm, std::abs(plant.state().attitude.norm() - 1.0));
  }
  CHECK(worst_norm < 1e-14);
  CHECK((momentum() - L0).norm() / L0.norm() < 1e-8);
  CHECK(energy() == Approx(E0).epsilon(1e-8));
  // The tumble really happened: an intermediate-axis spin would not stay near its start.
  CHECK((plant.state().rates - w0).norm() > 0.1);
}

TEST_CASE("RK4 converges with order 4 on a torque-free tumble") {
  PlantParams p = x500();
  p.gravity = 0.0;
  p.inertia = V3(0.02, 0.03, 0.04);
  auto fly = [&](double dt) {
    PlantParams q = p;
    q.dt = dt;
    Plant plant = make_plant(q);
    place(plant, V4::Zero(), -10.0, Quat<double>::Identity(), V3(10.0, -7.0, 5.0));
    run(plant, V4::Zero(), static_cast<int>(std::lround(1.0 / dt)));
    V4 out;
    const auto& a = plant.state().attitude;
    out << a.w(), a.x(), a.y(), a.z();
    return std::make_pair(out, V3(plant.state().rates));
  };
  const auto a = fly(1e-3), b = fly(5e-4), c = fly(2.5e-4);
  const double dq1 = (a.first - b.first).norm(), dq2 = (b.first - c.first).norm();
  const double dw1 = (a.second - b.second).norm(), dw2 = (b.second - c.second).norm();
  INFO("attitude differences " << dq1 << " " << dq2 << ", rate differences " << dw1 << " " << dw2);
  CHECK(dq1 > 1e-12);  // well above round-off, so the ratio is meaningful
  CHECK(dq1 / dq2 == Approx(16.0).epsilon(0.15));
  CHECK(dw1 / dw2 == Approx(16.0).epsilon(0.15));
}

TEST_CASE("rotor lag: 63 % after tau up, 37 % left after tau down") {
  SECTION("quadratic model: lag on rotor speed") {
    PlantParams p = x500();
    p.dt = 5e-4;  // tau_up = 25 steps, tau_down = 50 steps
    Plant plant = make_plant(p);
    place(plant, V4::Zero(), -100.0);
    run(plant, V4::Ones(), 25);
    const double w_max = p.max_rotor_speed, e1 = std::exp(-1.0);
    for (int i = 0; i < 4; ++i) CHECK(plant.state().rotors[i] == Approx(w_max * (1.0 - e1)).epsilon(1e-12));
    CHECK(plant.rotor_thrusts()[0] == Approx(p.thrust_coefficient * std::pow(w_max * (1.0 - e1), 2)));
    // Settle at full speed, then cut: the down constant applies.
    run(plant, V4::Ones(), 2000);
    CHECK(plant.state().rotors[0] == Approx(w_max).epsilon(1e-12));
    run(plant, V4::Zero(), 50);
    CHECK(plant.state().rotors[0] == Approx(w_max * e1).epsilon(1e-12));
    // Commanded speed is omega_max sqrt(u), so the steady thrust is u T_max.
    run(plant, V4::Constant(0.25), 4000);
    CHECK(plant.state().rotors[0] == Approx(0.5 * w_max).epsilon(1e-9));
    CHECK(plant.rotor_thrusts()[0] == Approx(0.25 * plant.max_thrust()).epsilon(1e-9));
  }
  SECTION("linear model: lag on thrust (jMAVSim, 5 ms)") {
    PlantParams p = jmavsim();
    p.dt = 5e-4;
    Plant plant = make_plant(p);
    place(plant, V4::Zero(), -100.0);
    run(plant, V4::Ones(), 10);
    CHECK(plant.rotor_thrusts()[2] == Approx(4.0 * (1.0 - std::exp(-1.0))).epsilon(1e-12));
  }
  SECTION("zero time constant: the rotor follows at once") {
    PlantParams p = px4_sih();
    p.motor_time_constant_up = 0.0;
    p.motor_time_constant_down = 0.0;
    Plant plant = make_plant(p);
    place(plant, V4::Zero(), -100.0);
    plant.step(V4::Constant(0.4));
    CHECK(plant.rotor_thrusts()[1] == Approx(2.0).epsilon(1e-15));
  }
}

TEST_CASE("the thrust during the lag transient integrates to the analytic climb velocity") {
  // Vertical flight from v = 0: v(t) = g t - (4 / m) int_0^t T, with T(t) from the lag. RK4
  // integrates the exact T(t) by Simpson's rule: relative error ~ (dt / tau)^4 / 2880 <= 6e-7,
  // while sampling the lag at a wrong stage or with the wrong constant errs by percents.
  SECTION("linear model, asymmetric lag: spin up then spin down") {
    PlantParams p = px4_sih();
    p.linear_drag = 0.0;
    p.motor_time_constant_up = 0.02;
    p.motor_time_constant_down = 0.005;
    Plant plant = make_plant(p);
    place(plant, V4::Zero(), -100.0);
    const double Tc = plant.max_thrust(), tu = 0.02, td = 0.005, g = p.gravity, m = p.mass;
    run(plant, V4::Ones(), 30);  // 30 ms, stays in the up branch
    const double t1 = 0.03;
    const double I1 = Tc * (t1 - tu * (1.0 - std::exp(-t1 / tu)));
    CHECK(plant.state().velocity.z() == Approx(g * t1 - 4.0 / m * I1).epsilon(1e-5));
    const double T1 = Tc * (1.0 - std::exp(-t1 / tu));
    run(plant, V4::Zero(), 10);  // 10 ms down branch: int T = T1 td (1 - e^{-t/td})
    const double I2 = T1 * td * (1.0 - std::exp(-0.01 / td));
    CHECK(plant.state().velocity.z() == Approx(g * 0.04 - 4.0 / m * (I1 + I2)).epsilon(1e-5));
  }
  SECTION("quadratic model: T = k_f omega^2 with omega lagged") {
    PlantParams p = x500();
    Plant plant = make_plant(p);
    place(plant, V4::Zero(), -100.0);
    run(plant, V4::Ones(), 25);
    const double t = 0.025, tu = p.motor_time_constant_up, Tc = plant.max_thrust();
    // int (1 - e^{-s/tau})^2 ds = t - 2 tau (1 - e^{-t/tau}) + tau/2 (1 - e^{-2t/tau})
    const double I = Tc * (t - 2.0 * tu * (1.0 - std::exp(-t / tu)) + 0.5 * tu * (1.0 - std::exp(-2.0 * t / tu)));
    CHECK(plant.state().velocity.z() == Approx(p.gravity * t - 4.0 / p.mass * I).epsilon(1e-5));
  }
}

TEST_CASE("ground contact: rest, lift-off, touchdown without tunnelling or bounce") {
  const PlantParams p = x500();
  Plant plant = make_plant(p);
  CHECK(plant.landed());  // configure() leaves it at rest on the ground
  const double h = plant.hover_command();

  SECTION("idle and just-below-weight thrust keep it exactly at rest") {
    for (double u : {0.0, 0.1, 0.99 * h}) {
      plant.reset(PlantState{});
      run(plant, V4::Constant(u), 3000);
      CHECK(plant.landed());
      CHECK(plant.state().position.norm() == Approx(0.0).margin(0.0));
      CHECK(plant.state().velocity.norm() == Approx(0.0).margin(0.0));
      CHECK(plant.acceleration().norm() == Approx(0.0).margin(0.0));
      CHECK(plant.specific_force().z() == Approx(-p.gravity));
    }
  }
  SECTION("lifts off once thrust exceeds weight") {
    run(plant, V4::Constant(0.99 * h), 3000);
    REQUIRE(plant.landed());
    run(plant, V4::Constant(1.02 * h), 3000);
    CHECK_FALSE(plant.landed());
    CHECK(plant.state().position.z() < -0.01);
    CHECK(plant.state().velocity.z() < 0.0);
    // Once the rotors have settled the climb is at 0.02 g (analytic after the lag transient).
    const double v1 = plant.state().velocity.z();
    run(plant, V4::Constant(1.02 * h), 1000);
    CHECK(plant.state().velocity.z() - v1 == Approx(-0.02 * p.gravity).epsilon(1e-6));
  }
  SECTION("a drop lands at z = 0 and stays there") {
    place(plant, V4::Zero(), -5.0, Quat<double>(Eigen::AngleAxisd(0.7, V3::UnitZ()) *
                                                Eigen::AngleAxisd(0.2, V3::UnitX())));
    int steps = 0;
    while (!plant.landed() && steps < 5000) {
      plant.step(V4::Zero());
      CHECK(plant.state().position.z() <= 0.0);
      ++steps;
    }
    REQUIRE(plant.landed());
    CHECK(plant.time() == Approx(std::sqrt(2.0 * 5.0 / p.gravity)).margin(2e-3));
    run(plant, V4::Constant(0.5 * h), 2000);
    CHECK(plant.landed());
    CHECK(plant.state().position.z() == Approx(0.0).margin(0.0));
    CHECK(plant.state().velocity.norm() == Approx(0.0).margin(0.0));
    // Landing gear levels the vehicle and keeps its heading.
    const V3 down = plant.state().attitude * V3::UnitZ();
    CHECK(down.z() == Approx(1.0).epsilon(1e-12));
    const V3 fwd = plant.state().attitude * V3::UnitX();
    CHECK(std::atan2(fwd.y(), fwd.x()) == Approx(0.7).epsilon(1e-9));
  }
  SECTION("a very fast impact does not tunnel") {
    PlantState s;
    s.position = V3(0.0, 0.0, -0.01);
    s.velocity = V3(20.0, 0.0, 300.0);
    plant.reset(s);
    REQUIRE_FALSE(plant.landed());
    plant.step(V4::Zero());
    CHECK(plant.landed());
    CHECK(plant.state().position.z() == Approx(0.0).margin(0.0));
    CHECK(plant.state().velocity.norm() == Approx(0.0).margin(0.0));
  }
  SECTION("reset below ground is put on the ground") {
    PlantState s;
    s.position = V3(1.0, 2.0, 0.5);
    s.velocity = V3(0.0, 0.0, 1.0);
    plant.reset(s);
    CHECK(plant.landed());
    CHECK(plant.state().position.z() == Approx(0.0).margin(0.0));
    CHECK(plant.state().position.x() == Approx(1.0));
  }
}

TEST_CASE("commands are clamped and NaN cuts the motor") {
  Plant plant = make_plant(px4_sih());
  place(plant, V4::Zero(), -100.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  plant.step(V4(nan, 2.0, -1.0, inf));
  const V4 c = plant.applied_command();
  CHECK(c[0] == Approx(0.0).margin(0.0));
  CHECK(c[1] == Approx(1.0).margin(0.0));
  CHECK(c[2] == Approx(0.0).margin(0.0));
  CHECK(c[3] == Approx(1.0).margin(0.0));
  CHECK(plant.nan_commands() == 1u);
  const auto& s = plant.state();
  CHECK(std::isfinite(s.position.sum() + s.velocity.sum() + s.rates.sum() + s.attitude.coeffs().sum() +
                      s.rotors.sum()));
}

TEST_CASE("invalid plant parameters are rejected, naming the parameter") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* parameter;
    ErrorCode code;
    void (*edit)(PlantParams&);
  };
  const Case cases[] = {
      {"mass", ErrorCode::not_positive, [](PlantParams& p) { p.mass = 0.0; }},
      {"mass", ErrorCode::non_finite, [](PlantParams& p) { p.mass = std::numeric_limits<double>::infinity(); }},
      {"inertia", ErrorCode::not_positive, [](PlantParams& p) { p.inertia.y() = -0.01; }},
      {"inertia", ErrorCode::non_finite, [](PlantParams& p) { p.inertia.z() = std::numeric_limits<double>::quiet_NaN(); }},
      {"inertia", ErrorCode::inconsistent, [](PlantParams& p) { p.inertia.z() = 0.1; }},
      {"rotor_x", ErrorCode::non_finite, [](PlantParams& p) { p.rotor_x[1] = std::numeric_limits<double>::quiet_NaN(); }},
      {"rotor_y", ErrorCode::non_finite, [](PlantParams& p) { p.rotor_y[3] = std::numeric_limits<double>::infinity(); }},
      {"rotor_x", ErrorCode::inconsistent, [](PlantParams& p) { p.rotor_x.setZero(); }},
      {"rotor_spin", ErrorCode::out_of_range, [](PlantParams& p) { p.rotor_spin[0] = 0.5; }},
      {"rotor_spin", ErrorCode::inconsistent, [](PlantParams& p) { p.rotor_spin.setOnes(); }},
      {"thrust_coefficient", ErrorCode::not_positive, [](PlantParams& p) { p.thrust_coefficient = 0.0; }},
      {"max_rotor_speed", ErrorCode::not_positive, [](PlantParams& p) { p.max_rotor_speed = -1.0; }},
      {"max_thrust", ErrorCode::not_positive, [](PlantParams& p) { p.thrust_model = ThrustModel::linear; p.rotor_drag = 0.0; p.max_thrust = 0.0; }},
      {"yaw_moment_per_thrust", ErrorCode::not_positive, [](PlantParams& p) { p.yaw_moment_per_thrust = 0.0; }},
      {"motor_time_constant_up", ErrorCode::negative, [](PlantParams& p) { p.motor_time_constant_up = -1e-3; }},
      {"motor_time_constant_down", ErrorCode::negative, [](PlantParams& p) { p.motor_time_constant_down = -1e-3; }},
      {"motor_time_constant_down", ErrorCode::non_finite, [](PlantParams& p) { p.motor_time_constant_down = std::numeric_limits<double>::quiet_NaN(); }},
      {"linear_drag", ErrorCode::negative, [](PlantParams& p) { p.linear_drag = -0.1; }},
      {"quadratic_drag", ErrorCode::negative, [](PlantParams& p) { p.quadratic_drag = -0.1; }},
      {"rotor_drag", ErrorCode::negative, [](PlantParams& p) { p.rotor_drag = -0.1; }},
      {"rotor_drag", ErrorCode::inconsistent, [](PlantParams& p) { p.thrust_model = ThrustModel::linear; }},
      {"angular_drag", ErrorCode::negative, [](PlantParams& p) { p.angular_drag = -0.1; }},
      {"dt", ErrorCode::not_positive, [](PlantParams& p) { p.dt = 0.0; }},
      {"dt", ErrorCode::out_of_range, [](PlantParams& p) { p.dt = 2e-3; }},
      {"dt", ErrorCode::non_finite, [](PlantParams& p) { p.dt = std::numeric_limits<double>::quiet_NaN(); }},
      {"gravity", ErrorCode::negative, [](PlantParams& p) { p.gravity = -9.8; }},
  };
  for (const Case& c : cases) {
    PlantParams p = x500();
    c.edit(p);
    const auto err = validate(p);
    INFO("expected rejection of " << c.parameter << ", got '" << err.parameter << "' ("
                                  << rcac::to_string(err.code) << ")");
    CHECK(std::string(err.parameter) == c.parameter);
    CHECK(err.code == c.code);
  }
  // configure() refuses and keeps the previous configuration.
  Plant plant = make_plant(px4_sih());
  PlantParams bad = x500();
  bad.mass = nan;
  CHECK(std::string(plant.configure(bad).parameter) == "mass");
  CHECK(plant.params().mass == Approx(1.0));
}

TEST_CASE("the per-step path does not allocate") {
  Plant plant = make_plant(x500());
  place(plant, V4::Constant(0.6), -10.0);
  Eigen::internal::set_is_malloc_allowed(false);
  run(plant, V4(0.6, 0.5, 0.7, 0.55), 100);
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(plant.time() == Approx(0.1));
}

// Not a test (no threshold): `build-plant/tests/test_plant "[.benchmark]"` prints the real-time
// factor of a 60 s, 1 ms-step flight. Figure quoted in docs/quadcopter.md "Plant / Cost".
TEST_CASE("benchmark: 60 s flight at 1 ms", "[.benchmark]") {
  Plant plant = make_plant(x500());
  const double h = plant.hover_command();
  place(plant, V4::Constant(h), -10.0);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 60000; ++i) {
    // Yaw oscillation: stays airborne, exercises rotation and the rotor lag.
    const double s = 0.02 * std::sin(1e-2 * i);
    plant.step(V4(h + s, h + s, h - s, h - s));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("60 s simulated in %.4f s wall: %.0fx real time, %.0f ns/step (z = %.3f m)\n", wall,
              60.0 / wall, wall / 60000.0 * 1e9, plant.state().position.z());
  CHECK(wall > 0.0);
}
