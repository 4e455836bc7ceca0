// Plant presets against their sources and the rotor command maps (docs/quadcopter.md "Presets",
// "Rotors"): x500_gz()'s mass and inertia recomputed from PX4's Gazebo link figures, the linear
// speed map's end points, steady thrust and hover command, and a hover flown with that command.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "bit_identical.hpp"
#include "hover_start.hpp"
#include "rcac/sim/sim.hpp"

using namespace rcac::vehicle;
using rcac::ErrorCode;
using V3 = Vec3<double>;
using V4 = Vec4<double>;
using rcac_test::bit_identical;

namespace {

// One rigid link of an SDF model: mass, diagonal inertia about its own centre (link frame
// aligned with the model frame), position of that centre in the model frame (x fwd, y left, z up).
struct Link {
  double mass;
  V3 inertia;
  V3 position;
};

// Mass and inertia tensor about the combined centre of mass of `links`, by the parallel-axis
// theorem on the full tensor: I = sum_k (I_k + m_k (|d_k|^2 E - d_k d_k^T)), d_k = r_k - r_c.
void combine(const Link* links, int n, double& mass, Eigen::Matrix3d& inertia, V3& centre) {
  mass = 0.0;
  centre.setZero();
  for (int k = 0; k < n; ++k) {
    mass += links[k].mass;
    centre += links[k].mass * links[k].position;
  }
  centre /= mass;
  inertia.setZero();
  for (int k = 0; k < n; ++k) {
    const V3 d = links[k].position - centre;
    inertia += Eigen::Matrix3d(links[k].inertia.asDiagonal()) +
               links[k].mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
}

// Steps the plant with a held command until the motor lag has settled (40 slowest time constants).
void settle(Plant& plant, const V4& u) {
  const PlantParams& p = plant.params();
  const double tau = std::max(p.motor_time_constant_up, p.motor_time_constant_down);
  const int steps = static_cast<int>(std::lround(40.0 * tau / p.dt));
  for (int i = 0; i < steps; ++i) plant.step(u);
}

SimulationParams noiseless(const PlantParams& plant) {
  SimulationParams p;
  p.plant = plant;
  p.sensors.gyro_noise = 0.0;
  p.sensors.attitude_noise = 0.0;
  p.sensors.position_noise = 0.0;
  p.sensors.velocity_noise = 0.0;
  p.sensors.acceleration_noise = 0.0;
  return p;
}

}  // namespace

TEST_CASE("x500_gz: mass and inertia are the parallel-axis sums of PX4's Gazebo X500 links",
          "[presets]") {
  // PX4/PX4-gazebo-models models/x500_base/model.sdf: base_link and rotor_0..3 (Gazebo frame).
  const V3 rotor_inertia(3.8464910483993325e-07, 2.6115851691700804e-05, 2.649858234714004e-05);
  const double mr = 0.016076923076923075;
  const Link links[5] = {
      {2.0, V3(0.02166666666666667, 0.02166666666666667, 0.04000000000000001), V3::Zero()},
      {mr, rotor_inertia, V3(0.174, -0.174, 0.06)},
      {mr, rotor_inertia, V3(-0.174, 0.174, 0.06)},
      {mr, rotor_inertia, V3(0.174, 0.174, 0.06)},
      {mr, rotor_inertia, V3(-0.174, -0.174, 0.06)},
  };
  double mass = 0.0;
  Eigen::Matrix3d inertia;
  V3 centre;
  combine(links, 5, mass, inertia, centre);

  const PlantParams p = x500_gz();
  REQUIRE(validate(p).ok());
  CHECK(p.mass == Approx(mass).epsilon(1e-14));
  for (int i = 0; i < 3; ++i) CHECK(p.inertia[i] == Approx(inertia(i, i)).epsilon(1e-12));
  // Symmetric layout: principal axes are the body axes, the centre of mass is on the z axis.
  CHECK(inertia.cwiseAbs().sum() - inertia.diagonal().cwiseAbs().sum() < 1e-15);
  CHECK(std::abs(centre.x()) < 1e-15);
  CHECK(std::abs(centre.y()) < 1e-15);
  // The vehicle totals: 2.0643 kg, 0.0238 / 0.0239 / 0.0440 kg m^2, CoM 1.87 mm above the base.
  CHECK(mass == Approx(2.0643).margin(5e-5));
  CHECK(inertia(0, 0) == Approx(0.02384).margin(5e-6));
  CHECK(inertia(1, 1) == Approx(0.02394).margin(5e-6));
  CHECK(inertia(2, 2) == Approx(0.04400).margin(5e-6));
  CHECK(centre.z() == Approx(0.0018691).margin(1e-7));
  // Rotor plane (x, y) unchanged by the vertical CoM shift; PX4 quad-X numbering in body FRD.
  CHECK(bit_identical(p.rotor_x, V4(0.174, -0.174, 0.174, -0.174)));
  CHECK(bit_identical(p.rotor_y, V4(0.174, -0.174, -0.174, 0.174)));
  CHECK(bit_identical(p.rotor_drag, 8.06428e-5));
  CHECK(p.rotor_command_map == RotorCommandMap::linear_speed);

  // x500() stays the base link alone with the sqrt map (the default's flown numbers).
  const PlantParams b = x500();
  CHECK(bit_identical(b.mass, 2.0));
  CHECK(bit_identical(b.inertia, V3(0.02167, 0.02167, 0.04)));
  CHECK(bit_identical(b.rotor_drag, 8.06e-5));
  CHECK(b.rotor_command_map == RotorCommandMap::sqrt);
  CHECK(bit_identical(b.min_rotor_speed, 0.0));
}

TEST_CASE("linear_speed map: omega(0) = 150, omega(1) = 1000, steady thrust 4 k_f omega(u)^2",
          "[presets]") {
  const PlantParams p = x500_gz();
  Plant plant;
  REQUIRE(plant.configure(p).ok());
  CHECK(bit_identical(plant.rotor_state_for(V4::Zero()), V4(V4::Constant(150.0))));
  CHECK(bit_identical(plant.rotor_state_for(V4::Ones()), V4(V4::Constant(1000.0))));
  CHECK(bit_identical(commanded_rotor_speed(p, 0.5), 575.0));
  CHECK(plant.max_thrust() == Approx(8.54858).epsilon(1e-12));  // k_f omega_max^2
  for (const double u : {0.0, 0.3, 0.7, 1.0}) {
    INFO("u = " << u);
    REQUIRE(plant.configure(p).ok());  // on the ground, rotors stopped
    settle(plant, V4::Constant(u));
    const double w = 150.0 + 850.0 * u;
    CHECK(plant.state().rotors[0] == Approx(w).epsilon(1e-12));
    CHECK(plant.rotor_thrusts().sum() == Approx(4.0 * p.thrust_coefficient * w * w).epsilon(1e-12));
  }
  // u = 0 idles at omega_min; a NaN command cuts the motor (speed 0).
  REQUIRE(plant.configure(p).ok());
  settle(plant, V4::Constant(0.5));
  settle(plant, V4(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 0.0));
  CHECK(plant.state().rotors[0] < 1e-6);
  CHECK(plant.state().rotors[1] == Approx(150.0).epsilon(1e-12));
}

TEST_CASE("hover command: the inverse of the command map, given to the autopilot",
          "[presets]") {
  const PlantParams gz = x500_gz();
  const double g = gz.gravity, kf = gz.thrust_coefficient;
  const double w_h = std::sqrt(gz.mass * g / (4.0 * kf));
  CHECK(w_h == Approx(769.43257).epsilon(1e-7));
  const double u_h = hover_command(gz);
  CHECK(u_h == Approx((w_h - 150.0) / 850.0).epsilon(1e-14));
  CHECK(u_h == Approx(0.728744).epsilon(1e-6));
  Plant plant;
  REQUIRE(plant.configure(gz).ok());
  CHECK(bit_identical(plant.hover_command(), u_h));
  const double w = commanded_rotor_speed(gz, u_h);
  CHECK(4.0 * kf * w * w == Approx(gz.mass * g).epsilon(1e-13));
  // The local thrust gain there, against the mixer's T_max: 2 k_f omega_h (omega_max - omega_min).
  CHECK(hover_thrust_gain(gz) * max_rotor_thrust(gz) == Approx(2.0 * kf * w_h * 850.0).epsilon(1e-14));
  CHECK(hover_thrust_gain(gz) == Approx(1.30804).epsilon(1e-5));
  // Thrust linear in u (sqrt map, linear model): m g / (4 T_max), the expression of before, and
  // the gain is exactly 1.
  for (const PlantParams& p : {x500(), px4_sih(), jmavsim()}) {
    CHECK(bit_identical(hover_command(p), p.mass * p.gravity / (4.0 * max_rotor_thrust(p))));
    CHECK(bit_identical(hover_thrust_gain(p), 1.0));
  }

  // The simulation hands u_h to the autopilot; at trim the hover is an equilibrium.
  using AP = Autopilot<double>;
  auto sim = std::make_unique<Simulation<AP>>();
  REQUIRE(sim->configure(noiseless(gz), AutopilotParams<double>{}).ok());
  CHECK(bit_identical(sim->autopilot().params().position.hover_thrust, u_h));
  const TrajectorySetpoint<double> hover = rcac_test::start_hover(*sim);
  double worst = 0.0;
  for (int k = 0; k < 400 * 10; ++k) {
    const auto r = sim->step(hover);
    worst = std::max(worst, (r.truth.position - hover.position).norm());
  }
  CHECK(worst < 1e-6);
  CHECK(sim->plant().applied_command().mean() == Approx(u_h).epsilon(1e-6));

  // With the default sensor noise and a 1 m climb the vertical loop, whose local thrust gain is
  // 2 (1 - omega_min / omega_h) = 1.61 times the linear model's, still settles on the new height.
  SimulationParams noisy = noiseless(gz);
  noisy.sensors = SensorParams{};
  REQUIRE(sim->configure(noisy, AutopilotParams<double>{}).ok());
  TrajectorySetpoint<double> sp = rcac_test::start_hover(*sim);
  sp.position.z() -= 1.0;
  double late = 0.0;
  bool touched = false;
  for (int k = 0; k < 400 * 8; ++k) {
    const auto r = sim->step(sp);
    touched = touched || sim->plant().landed();
    if (k >= 400 * 5) late = std::max(late, std::abs(r.truth.position.z() - sp.position.z()));
  }
  CHECK_FALSE(touched);
  CHECK(late < 0.05);
}

TEST_CASE("command map and min_rotor_speed are validated by name", "[presets]") {
  struct Case {
    const char* parameter;
    ErrorCode code;
    void (*edit)(PlantParams&);
  };
  const Case cases[] = {
      {"min_rotor_speed", ErrorCode::negative, [](PlantParams& p) { p.min_rotor_speed = -1.0; }},
      {"min_rotor_speed", ErrorCode::non_finite,
       [](PlantParams& p) { p.min_rotor_speed = std::numeric_limits<double>::quiet_NaN(); }},
      {"min_rotor_speed", ErrorCode::out_of_range, [](PlantParams& p) { p.min_rotor_speed = 1000.0; }},
      {"min_rotor_speed", ErrorCode::out_of_range, [](PlantParams& p) { p.min_rotor_speed = 1200.0; }},
      {"min_rotor_speed", ErrorCode::inconsistent,
       [](PlantParams& p) { p.rotor_command_map = RotorCommandMap::sqrt; }},
      {"rotor_command_map", ErrorCode::inconsistent, [](PlantParams& p) {
         p.thrust_model = ThrustModel::linear;
         p.rotor_drag = 0.0;
       }},
      {"rotor_command_map", ErrorCode::out_of_range,
       [](PlantParams& p) { p.rotor_command_map = static_cast<RotorCommandMap>(7); }},
  };
  for (const Case& c : cases) {
    PlantParams p = x500_gz();
    c.edit(p);
    const auto err = validate(p);
    INFO("expected rejection of " << c.parameter << ", got '" << err.parameter << "' ("
                                  << rcac::to_string(err.code) << ")");
    CHECK(std::string(err.parameter) == c.parameter);
    CHECK(err.code == c.code);
  }
  PlantParams ok = x500_gz();
  ok.min_rotor_speed = 0.0;  // the linear map from standstill is valid
  CHECK(validate(ok).ok());
}
