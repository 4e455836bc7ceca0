// Sensors, wind and faults: determinism, noise statistics, fault effects.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <algorithm>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "rcac/sim/sim.hpp"

using namespace rcac::vehicle;
using rcac::ErrorCode;
using V3 = Vec3<double>;
using V4 = Vec4<double>;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <class M>
bool same_bits(const M& a, const M& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same_bits(a.data()[i], b.data()[i])) return false;
  return true;
}

bool same_bits(const Estimate<double>& a, const Estimate<double>& b) {
  return same_bits(a.position, b.position) && same_bits(a.velocity, b.velocity) &&
         same_bits(a.acceleration, b.acceleration) && same_bits(a.rates, b.rates) &&
         same_bits(a.attitude.coeffs(), b.attitude.coeffs()) && a.landed == b.landed;
}

struct Stats {
  double mean = 0.0, sd = 0.0;
};
Stats stats(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return {m, std::sqrt(s / static_cast<double>(x.size() - 1))};
}

PlantState some_truth() {
  PlantState s;
  s.position = V3(1.0, -2.0, -3.0);
  s.velocity = V3(0.5, 0.25, -0.125);
  s.attitude = Quat<double>(Eigen::AngleAxisd(0.4, V3(1.0, -1.0, 2.0).normalized()));
  s.rates = V3(0.1, -0.2, 0.3);
  return s;
}

// A short closed-ish flight: plant + wind + sensors, open-loop commands that depend on the
// measurement so any noise difference propagates into the trajectory.
PlantState fly(std::uint64_t sensor_seed, std::uint64_t wind_seed) {
  Plant plant;
  REQUIRE(plant.configure(px4_sih()).ok());
  Sensors sensors;
  SensorParams sp;
  sp.seed = sensor_seed;
  REQUIRE(sensors.configure(sp).ok());
  Wind wind;
  WindParams wp;
  wp.mean = V3(2.0, 0.0, 0.0);
  wp.gust_std = V3(1.0, 1.0, 0.3);
  wp.seed = wind_seed;
  REQUIRE(wind.configure(wp).ok());
  const double h = plant.hover_command();
  for (int i = 0; i < 2000; ++i) {
    plant.set_wind(wind.step(plant.params().dt));
    const Estimate<double> e = sensors.measure(plant);
    const double k = 0.05 * e.rates.x() + 0.1 * (-1.0 - e.position.z());
    plant.step(V4(h + 0.1 - k, h + 0.1 + k, h + 0.1 + k, h + 0.1 - k));
  }
  return plant.state();
}

}  // namespace

TEST_CASE("Rng: standard normal moments") {
  Rng rng(42);
  std::vector<double> x(200000);
  for (double& v : x) v = rng.normal();
  const Stats s = stats(x);
  CHECK(s.mean == Approx(0.0).margin(5.0 / std::sqrt(200000.0)));
  CHECK(s.sd == Approx(1.0).epsilon(0.01));
  double c4 = 0.0;
  for (double v : x) c4 += v * v * v * v;
  CHECK(c4 / 200000.0 == Approx(3.0).epsilon(0.05));  // Gaussian kurtosis
  for (int i = 0; i < 1000; ++i) {
    const double u = rng.uniform();
    CHECK((u > 0.0 && u <= 1.0));
  }
}

TEST_CASE("sensors: same seed, same sequence bit for bit, different seed differs") {
  const PlantState truth = some_truth();
  Sensors a, b, c;
  SensorParams p;
  p.seed = 7;
  REQUIRE(a.configure(p).ok());
  REQUIRE(b.configure(p).ok());
  p.seed = 8;
  REQUIRE(c.configure(p).ok());
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto ea = a.measure(truth, V3(0.0, 0.0, 1.0), false);
    const auto eb = b.measure(truth, V3(0.0, 0.0, 1.0), false);
    const auto ec = c.measure(truth, V3(0.0, 0.0, 1.0), false);
    CHECK(same_bits(ea, eb));
    if (!same_bits(ea.rates, ec.rates)) ++differ;
  }
  CHECK(differ == 1000);
  // reseed() restarts the sequence.
  a.reseed(7);
  Sensors d;
  p.seed = 7;
  REQUIRE(d.configure(p).ok());
  CHECK(same_bits(a.measure(truth, V3::Zero(), true), d.measure(truth, V3::Zero(), true)));
}

TEST_CASE("a whole flight with noise and gusts is reproducible from its seeds") {
  const PlantState s1 = fly(11, 22), s2 = fly(11, 22);
  CHECK(same_bits(s1.position, s2.position));
  CHECK(same_bits(s1.velocity, s2.velocity));
  CHECK(same_bits(s1.attitude.coeffs(), s2.attitude.coeffs()));
  CHECK(same_bits(s1.rates, s2.rates));
  CHECK_FALSE(same_bits(s1.position, fly(12, 22).position));
  CHECK_FALSE(same_bits(s1.position, fly(11, 23).position));
}

TEST_CASE("sensor noise has the configured sigma and bias") {
  SensorParams p;
  p.gyro_noise = 0.05;
  p.gyro_bias = V3(0.01, -0.02, 0.03);
  p.attitude_noise = 0.004;
  p.position_noise = 0.2;
  p.velocity_noise = 0.07;
  p.acceleration_noise = 0.3;
  p.seed = 3;
  Sensors sensors;
  REQUIRE(sensors.configure(p).ok());
  const PlantState truth = some_truth();
  const V3 acc(0.3, -0.1, 2.0);
  const int n = 20000;
  std::vector<double> g[3], att[3], pos[3], vel[3], ac[3];
  for (int i = 0; i < n; ++i) {
    const Estimate<double> e = sensors.measure(truth, acc, false);
    // Body-frame error rotation: q_true^-1 q_meas = exp(delta / 2).
    const Eigen::AngleAxisd err(truth.attitude.conjugate() * e.attitude);
    const V3 delta = err.angle() * err.axis();
    CHECK(e.attitude.norm() == Approx(1.0).epsilon(1e-14));
    for (int k = 0; k < 3; ++k) {
      g[k].push_back(e.rates[k] - truth.rates[k]);
      att[k].push_back(delta[k]);
      pos[k].push_back(e.position[k] - truth.position[k]);
      vel[k].push_back(e.velocity[k] - truth.velocity[k]);
      ac[k].push_back(e.acceleration[k] - acc[k]);
    }
  }
  // sd of a sample sd is sigma / sqrt(2 n) = 0.5 %; 3 % is a 6-sigma band. Mean within 5 sigma.
  const double band = 5.0 / std::sqrt(static_cast<double>(n));
  for (int k = 0; k < 3; ++k) {
    const Stats sg = stats(g[k]), sa = stats(att[k]), sp = stats(pos[k]), sv = stats(vel[k]),
                sc = stats(ac[k]);
    CHECK(sg.sd == Approx(p.gyro_noise).epsilon(0.03));
    CHECK(sg.mean == Approx(p.gyro_bias[k]).margin(band * p.gyro_noise));
    CHECK(sa.sd == Approx(p.attitude_noise).epsilon(0.03));
    CHECK(sa.mean == Approx(0.0).margin(band * p.attitude_noise));
    CHECK(sp.sd == Approx(p.position_noise).epsilon(0.03));
    CHECK(sp.mean == Approx(0.0).margin(band * p.position_noise));
    CHECK(sv.sd == Approx(p.velocity_noise).epsilon(0.03));
    CHECK(sc.sd == Approx(p.acceleration_noise).epsilon(0.03));
  }
}

TEST_CASE("zero noise returns the truth, landed is passed through") {
  SensorParams p;
  p.gyro_noise = p.attitude_noise = p.position_noise = p.velocity_noise = p.acceleration_noise = 0.0;
  Sensors sensors;
  REQUIRE(sensors.configure(p).ok());
  const PlantState truth = some_truth();
  const Estimate<double> e = sensors.measure(truth, V3(1.0, 2.0, 3.0), true);
  CHECK((e.position - truth.position).norm() == Approx(0.0).margin(0.0));
  CHECK((e.rates - truth.rates).norm() == Approx(0.0).margin(0.0));
  CHECK(e.attitude.angularDistance(truth.attitude) == Approx(0.0).margin(1e-15));
  CHECK((e.acceleration - V3(1.0, 2.0, 3.0)).norm() == Approx(0.0).margin(0.0));
  CHECK(e.landed);
}

TEST_CASE("invalid sensor, wind and fault parameters are rejected, naming the parameter") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Sensors sensors;
  SensorParams sp;
  sp.gyro_noise = -0.1;
  CHECK(std::string(sensors.configure(sp).parameter) == "gyro_noise");
  sp = SensorParams{};
  sp.attitude_noise = nan;
  CHECK(sensors.configure(sp).code == ErrorCode::non_finite);
  CHECK(std::string(sensors.configure(sp).parameter) == "attitude_noise");
  sp = SensorParams{};
  sp.gyro_bias.y() = nan;
  CHECK(std::string(validate(sp).parameter) == "gyro_bias");
  sp = SensorParams{};
  sp.acceleration_noise = -1.0;
  CHECK(std::string(validate(sp).parameter) == "acceleration_noise");

  WindParams wp;
  wp.gust_std.z() = -1.0;
  CHECK(std::string(validate(wp).parameter) == "gust_std");
  wp = WindParams{};
  wp.gust_time_constant = 0.0;
  CHECK(validate(wp).code == ErrorCode::not_positive);
  wp = WindParams{};
  wp.mean.x() = nan;
  CHECK(std::string(validate(wp).parameter) == "mean");

  FaultParams fp;
  CHECK(validate(fp).ok());
  fp.rotor_fault.rotor = 4;
  CHECK(std::string(validate(fp).parameter) == "rotor_fault.rotor");
  fp = FaultParams{};
  fp.rotor_fault.beta = 1.5;
  CHECK(std::string(validate(fp).parameter) == "rotor_fault.beta");
  fp = FaultParams{};
  fp.dropout.start_time = 2.0;
  fp.dropout.end_time = 1.0;
  CHECK(std::string(validate(fp).parameter) == "dropout.end_time");
}

TEST_CASE("wind gust: Ornstein-Uhlenbeck with the configured sigma and correlation time") {
  WindParams p;
  p.mean = V3(3.0, -1.0, 0.0);
  p.gust_std = V3(1.5, 0.5, 0.0);
  p.gust_time_constant = 0.5;
  p.seed = 5;
  Wind wind;
  REQUIRE(wind.configure(p).ok());
  const double h = 0.01;
  const std::size_t lag = 50;  // = T_c / h
  for (int i = 0; i < 1000; ++i) wind.step(h);  // forget the zero start
  std::vector<double> x, y;
  const std::size_t n = 400000;
  x.reserve(n);
  double worst_z = 0.0;  // sigma_z = 0: the z gust must stay exactly 0
  for (std::size_t i = 0; i < n; ++i) {
    const V3 w = wind.step(h);
    x.push_back(w.x());
    y.push_back(w.y());
    worst_z = std::max(worst_z, std::abs(w.z()));
  }
  CHECK(worst_z == Approx(0.0).margin(0.0));
  // 400000 samples of a process with correlation time 50 samples: ~4000 independent ones, so
  // the sample mean and sd are good to ~1.6 % of sigma; use 5 sigma bands.
  const Stats sx = stats(x), sy = stats(y);
  CHECK(sx.mean == Approx(3.0).margin(0.1 * 1.5));
  CHECK(sx.sd == Approx(1.5).epsilon(0.08));
  CHECK(sy.sd == Approx(0.5).epsilon(0.08));
  double c = 0.0;
  for (std::size_t i = 0; i + lag < n; ++i) c += (x[i] - sx.mean) * (x[i + lag] - sx.mean);
  c /= static_cast<double>(n - lag) * sx.sd * sx.sd;
  CHECK(c == Approx(std::exp(-1.0)).margin(0.08));
  // Same seed, same gust.
  Wind a, b;
  REQUIRE(a.configure(p).ok());
  REQUIRE(b.configure(p).ok());
  for (int i = 0; i < 100; ++i) CHECK(same_bits(a.step(h), b.step(h)));
}

TEST_CASE("sensor dropout gives NaN in [t0, t1) only") {
  Faults faults;
  FaultParams fp;
  fp.dropout.start_time = 1.0;
  fp.dropout.end_time = 1.5;
  REQUIRE(faults.configure(fp).ok());
  Plant plant;
  Sensors sensors;
  int nan_steps = 0;
  for (int i = 0; i < 2000; ++i) {
    const double t = plant.time();
    Estimate<double> e = sensors.measure(plant);
    faults.apply(e, t);
    const bool in_window = t >= 1.0 && t < 1.5;
    const double sum = e.position.sum() + e.velocity.sum() + e.acceleration.sum() + e.rates.sum() +
                       e.attitude.coeffs().sum();
    const bool all_nan = e.position.array().isNaN().all() && e.velocity.array().isNaN().all() &&
                         e.acceleration.array().isNaN().all() && e.rates.array().isNaN().all() &&
                         e.attitude.coeffs().array().isNaN().all();
    if (in_window) {
      CHECK(all_nan);
      ++nan_steps;
    } else {
      CHECK(std::isfinite(sum));
    }
    plant.step(V4::Constant(0.1));
  }
  // Times are accumulated in 1 ms steps, so the window holds 500 steps (+-1 for round-off at the
  // edges).
  CHECK(std::abs(nan_steps - 500) <= 1);
}

TEST_CASE("rotor fault caps that rotor's thrust at beta * max from its start time") {
  Faults faults;
  FaultParams fp;
  fp.rotor_fault.rotor = 2;
  fp.rotor_fault.beta = 0.4;
  fp.rotor_fault.start_time = 0.5;
  REQUIRE(faults.configure(fp).ok());
  const V4 full = V4::Ones();
  CHECK((faults.apply(full, 0.499) - full).norm() == Approx(0.0).margin(0.0));
  const V4 capped = faults.apply(full, 0.5);
  CHECK(capped[2] == Approx(0.4).margin(0.0));
  CHECK(capped[0] == Approx(1.0).margin(0.0));
  CHECK(faults.apply(V4::Constant(0.3), 1.0)[2] == Approx(0.3).margin(0.0));  // below the cap
  CHECK(std::isnan(faults.apply(V4::Constant(std::numeric_limits<double>::quiet_NaN()), 1.0)[2]));

  Plant plant;  // X500
  PlantState s;
  s.position.z() = -1000.0;
  plant.reset(s);
  const double t_max = plant.max_thrust();
  double worst_after = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const double t = plant.time();
    plant.step(faults.apply(full, t));
    if (plant.time() > 0.7) worst_after = std::max(worst_after, plant.rotor_thrusts()[2]);
    if (i == 499) CHECK(plant.rotor_thrusts()[2] == Approx(t_max).epsilon(1e-6));
  }
  CHECK(worst_after <= 0.4 * t_max * (1.0 + 1e-3));
  CHECK(plant.rotor_thrusts()[2] == Approx(0.4 * t_max).epsilon(1e-9));
  CHECK(plant.rotor_thrusts()[1] == Approx(t_max).epsilon(1e-9));
}

TEST_CASE("rotor fault on a plant whose thrust is quadratic in the command caps the thrust, not "
          "the command") {
  // x500-gz: omega = 150 + 850 u, T = k_f omega^2. The cap's command is the inverse of that map
  // at beta T_max; the command beta itself would give (150 + 850 beta)^2 / 1000^2 of T_max.
  const PlantParams pp = x500_gz();
  for (double beta : {0.3, 0.6, 0.9}) {
    const double u = command_for_thrust_fraction(pp, beta);
    const double w = pp.min_rotor_speed + (pp.max_rotor_speed - pp.min_rotor_speed) * u;
    CHECK(pp.thrust_coefficient * w * w == Approx(beta * max_rotor_thrust(pp)).epsilon(1e-12));
  }
  CHECK(command_for_thrust_fraction(pp, 0.0) == Approx(0.0).margin(0.0));  // idle is above it
  CHECK(command_for_thrust_fraction(x500(), 0.4) == Approx(0.4).margin(0.0));
  SimulationParams sp;
  sp.plant = pp;
  sp.faults.rotor_fault.rotor = 2;
  sp.faults.rotor_fault.beta = 0.5;  // below hover: the cap's command 0.655 < hover's 0.729
  sp.faults.rotor_fault.start_time = 0.0;
  Simulation<Autopilot<double>> sim;
  REQUIRE(sim.configure(sp, AutopilotParams<double>{}).ok());
  PlantState s0;
  s0.position = Vec3<double>(0, 0, -100);
  sim.reset(s0);
  TrajectorySetpoint<double> hold;  // hover: rotor 2 is asked for more than the cap
  hold.position = s0.position;
  double worst = 0.0;
  for (int i = 0; i < 400; ++i) {  // 1 s at 400 Hz
    sim.step(hold);
    if (i > 200) worst = std::max(worst, sim.plant().rotor_thrusts()[2]);
  }
  // The command cap beta (0.5) itself would hold the thrust at 0.33 T_max.
  CHECK(worst <= 0.5 * max_rotor_thrust(pp) * (1.0 + 1e-6));
  CHECK(worst >= 0.5 * max_rotor_thrust(pp) * (1.0 - 1e-3));
}
