// Sensor faults (sim/faults.hpp: gyro burst, gyro spike, stuck and NaN channels, gyro bias
// step), the plant's touchdown velocity, and the augmentation's plausibility gate
// (control/rcac_augmentation.hpp GateParams; docs/robustness.md).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "hover_start.hpp"
#include "rcac/control/rcac_augmentation.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/sim/sim.hpp"

using namespace rcac;
using namespace rcac::vehicle;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A finite estimate whose every channel is distinct and moves with the sample index k.
Estimate<double> sample(int k) {
  Estimate<double> e;
  e.rates = Vec3<double>(0.01 * k, 0.02 * k + 1.0, -0.03 * k);
  e.position = Vec3<double>(1.0 + k, 2.0 + k, -10.0 - k);
  e.velocity = Vec3<double>(0.1 * k, 0.2, 0.3);
  e.acceleration = Vec3<double>(0.0, 0.5 * k, 9.0);
  e.attitude = Quat<double>(std::cos(0.001 * k), std::sin(0.001 * k), 0.0, 0.0);
  e.landed = false;
  return e;
}

template <class T>
bool same(T a, T b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool same(const Estimate<double>& a, const Estimate<double>& b) {
  for (int i = 0; i < 3; ++i)
    if (!same(a.rates[i], b.rates[i]) || !same(a.position[i], b.position[i]) ||
        !same(a.velocity[i], b.velocity[i]) || !same(a.acceleration[i], b.acceleration[i]))
      return false;
  for (int i = 0; i < 4; ++i)
    if (!same(a.attitude.coeffs()[i], b.attitude.coeffs()[i])) return false;
  return a.landed == b.landed;
}

constexpr double kDt = 0.0025;

}  // namespace

TEST_CASE("faults: every new parameter is validated under its own name", "[faults]") {
  const auto name = [](const FaultParams& p) { return std::string(validate(p).parameter); };
  FaultParams p;
  REQUIRE(validate(p).ok());
  p.gyro_burst.sigma = -1.0;
  CHECK(name(p) == "gyro_burst.sigma");
  p = FaultParams{};
  p.gyro_burst.sigma = kNan;
  CHECK(name(p) == "gyro_burst.sigma");
  p = FaultParams{};
  p.gyro_burst.start_time = 2.0;
  p.gyro_burst.end_time = 1.0;
  CHECK(name(p) == "gyro_burst.end_time");
  p = FaultParams{};
  p.gyro_spike.axis = 3;
  CHECK(name(p) == "gyro_spike.axis");
  p = FaultParams{};
  p.gyro_spike.value = std::numeric_limits<double>::infinity();
  CHECK(name(p) == "gyro_spike.value");
  p = FaultParams{};
  p.gyro_spike.time = kNan;
  CHECK(name(p) == "gyro_spike.time");
  p = FaultParams{};
  p.gyro_spike.samples = 0;
  CHECK(name(p) == "gyro_spike.samples");
  p = FaultParams{};
  p.stuck.channel = static_cast<SensorChannel>(13);
  CHECK(name(p) == "stuck.channel");
  p = FaultParams{};
  p.stuck.start_time = kNan;
  CHECK(name(p) == "stuck.start_time");
  p = FaultParams{};
  p.nan.start_time = 3.0;
  p.nan.end_time = 2.0;
  CHECK(name(p) == "nan.end_time");
  p = FaultParams{};
  p.bias_step.bias.y() = kNan;
  CHECK(name(p) == "bias_step.bias");
  p = FaultParams{};
  p.bias_step.time = kNan;
  CHECK(name(p) == "bias_step.time");
  // A rejected configuration keeps the previous one.
  Faults f;
  FaultParams good;
  good.gyro_spike.axis = 1;
  REQUIRE(f.configure(good).ok());
  p = FaultParams{};
  p.gyro_spike.samples = -2;
  CHECK_FALSE(f.configure(p).ok());
  CHECK(f.params().gyro_spike.axis == 1);
}

TEST_CASE("faults: none configured leaves every estimate bit for bit", "[faults]") {
  Faults f;
  REQUIRE(f.configure(FaultParams{}).ok());
  for (int k = 0; k < 1000; ++k) {
    Estimate<double> e = sample(k);
    f.apply(e, k * kDt);
    REQUIRE(same(e, sample(k)));
  }
}

TEST_CASE("faults: a gyro spike replaces N samples of one axis from its time on, once per flight",
          "[faults]") {
  FaultParams p;
  p.gyro_spike.axis = 1;
  p.gyro_spike.value = 20.0;
  p.gyro_spike.time = 0.1;  // sample 40
  p.gyro_spike.samples = 3;
  Faults f;
  REQUIRE(f.configure(p).ok());
  for (int flight = 0; flight < 2; ++flight) {
    f.reset();  // a new flight re-arms it
    int replaced = 0;
    for (int k = 0; k < 200; ++k) {
      Estimate<double> e = sample(k);
      f.apply(e, k * kDt);
      Estimate<double> want = sample(k);
      if (k * kDt >= 0.1 && replaced < 3) {
        want.rates.y() = 20.0;
        ++replaced;
      }
      INFO("k " << k);
      REQUIRE(same(e, want));
    }
    CHECK(replaced == 3);
  }
}

TEST_CASE("faults: a gyro burst adds noise of its sigma on the gyro in its window only", "[faults]") {
  FaultParams p;
  p.gyro_burst.sigma = 2.0;
  p.gyro_burst.start_time = 1.0;
  p.gyro_burst.end_time = 11.0;
  Faults f;
  REQUIRE(f.configure(p).ok());
  double sum2[3] = {0, 0, 0}, sum[3] = {0, 0, 0};
  int n = 0;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * kDt;
    Estimate<double> e = sample(k);
    f.apply(e, t);
    Estimate<double> clean = sample(k);
    if (t >= 1.0 && t < 11.0) {
      for (int i = 0; i < 3; ++i) {
        const double d = e.rates[i] - clean.rates[i];
        sum[i] += d;
        sum2[i] += d * d;
      }
      ++n;
      clean.rates = e.rates;  // only the gyro may differ
    }
    REQUIRE(same(e, clean));
  }
  REQUIRE(n == 4000);
  for (int i = 0; i < 3; ++i) {
    const double mean = sum[i] / n, sd = std::sqrt(sum2[i] / n - mean * mean);
    CHECK(std::abs(mean) < 0.15);  // 4.7 standard errors
    CHECK(sd == Approx(2.0).epsilon(0.06));
  }
}

TEST_CASE("faults: a stuck channel repeats its first value in the window, a NaN channel is NaN",
          "[faults]") {
  for (int c = 0; c < kSensorChannels; ++c) {
    INFO("channel " << kSensorChannelNames[c]);
    for (const bool nan : {false, true}) {
      FaultParams p;
      ChannelWindow& w = nan ? p.nan : p.stuck;
      w.channel = static_cast<SensorChannel>(c);
      w.start_time = 0.05;  // samples 20..39
      w.end_time = 0.1;
      Faults f;
      REQUIRE(f.configure(p).ok());
      for (int k = 0; k < 60; ++k) {
        Estimate<double> e = sample(k);
        f.apply(e, k * kDt);
        const bool in = k >= 20 && k < 40;
        // Exactly one channel differs from the clean sample: compare through a copy that
        // takes the faulty channel from the reference (stuck: sample 20; NaN: NaN).
        Estimate<double> want = sample(k);
        if (in) {
          Estimate<double> src = nan ? sample(0) : sample(20);
          if (nan) {
            src.rates.setConstant(kNan);
            src.position.setConstant(kNan);
            src.velocity.setConstant(kNan);
            src.acceleration.setConstant(kNan);
            src.attitude.coeffs().setConstant(kNan);
          }
          if (c < 3) want.rates[c] = src.rates[c];
          else if (c < 6) want.position[c - 3] = src.position[c - 3];
          else if (c < 9) want.velocity[c - 6] = src.velocity[c - 6];
          else if (c < 12) want.acceleration[c - 9] = src.acceleration[c - 9];
          else want.attitude = src.attitude;
        }
        INFO("k " << k << (nan ? " nan" : " stuck"));
        REQUIRE(same(e, want));
      }
    }
  }
}

TEST_CASE("faults: a gyro bias step adds its bias from its time on", "[faults]") {
  FaultParams p;
  p.bias_step.bias = Vec3<double>(0.1, -0.2, 0.3);
  p.bias_step.time = 0.5;
  Faults f;
  REQUIRE(f.configure(p).ok());
  for (int k = 0; k < 400; ++k) {
    Estimate<double> e = sample(k);
    f.apply(e, k * kDt);
    Estimate<double> want = sample(k);
    if (k * kDt >= 0.5) want.rates += p.bias_step.bias;
    REQUIRE(same(e, want));
  }
}

TEST_CASE("plant: the touchdown velocity is the free-fall impact speed", "[faults]") {
  Plant plant;
  PlantParams pp = x500();
  pp.linear_drag = 0.0;
  pp.quadratic_drag = 0.0;
  REQUIRE(plant.configure(pp).ok());
  PlantState s;
  s.position = Vec3<double>(0.0, 0.0, -5.0);
  plant.reset(s);
  CHECK(plant.touchdown_velocity().isZero());
  while (!plant.landed()) plant.step(RotorCommand<double>::Zero());
  // sqrt(2 g h), to within the last step's travel (g dt).
  CHECK(plant.touchdown_velocity().z() ==
        Approx(std::sqrt(2.0 * pp.gravity * 5.0)).margin(2.0 * pp.gravity * pp.dt));
  CHECK(plant.state().velocity.isZero());
}

namespace {
using RateAug = rcac::control::RcacAugmentation<double, RegressorKind::PI>;

RateAug::Params gated_params(bool gate) {
  RateAug::Params p;
  p.updater.set_p0(1.1e-3);
  p.updater.ru = 0.1;
  p.updater.filter << 0.0, -10.0;
  p.regressor.dt = kDt;
  p.normalization.kind = NormalizationKind::erf;
  p.normalization.nu = 1.1;
  p.gate.enabled = gate;
  p.gate.max_measurement = 10.0;
  p.gate.max_slew = 400.0;  // 1 rad/s per sample
  p.gate.hold = 8;
  return p;
}
}  // namespace

TEST_CASE("gate: validation names its parameters, off, it is the ungated augmentation bit for bit",
          "[faults][gate]") {
  RateAug aug;
  auto p = gated_params(true);
  p.gate.max_measurement = -1.0;
  CHECK(std::string(aug.configure(p).parameter) == "gate.max_measurement");
  p = gated_params(true);
  p.gate.max_slew = std::numeric_limits<double>::infinity();
  CHECK(std::string(aug.configure(p).parameter) == "gate.max_slew");
  p = gated_params(true);
  p.gate.hold = -1;
  CHECK(std::string(aug.configure(p).parameter) == "gate.hold");
  // Off: even a nonsense gate is not looked at, and the output is the plain one.
  p = gated_params(false);
  p.gate.hold = -1;
  REQUIRE(aug.configure(p).ok());
  RateAug plain;
  auto q = gated_params(false);
  q.gate = RateAug::GateParams{};
  REQUIRE(plain.configure(q).ok());
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.3);
  double prev = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double e = n(rng) + (k == 700 ? 50.0 : 0.0);
    const double a = aug.step_adaptive(e, 0.0, prev), b = plain.step_adaptive(e, 0.0, prev);
    REQUIRE(same(a, b));
    prev = a;
  }
  CHECK(aug.gated() == 0);
}

TEST_CASE("gate: an outlier is replaced by the last plausible error and adaptation is frozen over "
          "it and the hold; ungated, one outlier moves theta far", "[faults][gate]") {
  // Reference: the ungated augmentation driven by hand with what the gate promises: the last
  // plausible error instead of each implausible one, the updater frozen on those samples and
  // on the `hold` samples after the last one.
  for (const double outlier : {20.0, 1000.0, kNan}) {
    INFO("outlier " << outlier);
    RateAug gated, ref, open;
    REQUIRE(gated.configure(gated_params(true)).ok());
    REQUIRE(ref.configure(gated_params(false)).ok());
    REQUIRE(open.configure(gated_params(false)).ok());
    std::mt19937 rng(11);
    std::normal_distribution<double> n(0.0, 0.05);
    double pg = 0.0, pr = 0.0, po = 0.0, setpoint = 0.0, last_plausible = 0.0, y_prev = 0.0;
    int hold = 0;
    long implausible = 0;
    RateAug::Vector theta_1990 = RateAug::Vector::Zero(), theta_1999 = theta_1990, theta_2010 = theta_1990;
    for (int k = 0; k < 4000; ++k) {
      setpoint = 0.2 * std::sin(0.004 * k);  // a moving setpoint: the gate tests y = r - e
      const double y = 0.2 * std::sin(0.004 * k - 0.3) + n(rng);
      const bool spike = k == 2000 || k == 2001 || k == 2500;
      const double ym = spike ? outlier : y;
      const double e = setpoint - ym;
      const bool bad = !std::isfinite(ym) || std::abs(ym) > 10.0 ||
                       (k > 0 && std::isfinite(ym) && std::abs(ym - y_prev) > 400.0 * kDt);
      if (std::isfinite(ym)) y_prev = ym;
      double e_ref = e;
      if (bad) {
        ++implausible;
        e_ref = last_plausible;
        hold = 8;
        ref.updater().freeze(true);
      } else {
        last_plausible = e;
        if (hold > 0) --hold;
        else ref.updater().freeze(false);
      }
      const double ug = gated.step_adaptive(e, setpoint, pg);
      const double ur = ref.step_adaptive(e_ref, setpoint, pr);
      REQUIRE(same(ug, ur));
      REQUIRE(gated.theta().isApprox(ref.theta(), 0.0));
      pg = ug;
      pr = ur;
      if (std::isfinite(e)) po = open.step_adaptive(e, setpoint, po);
      if (k == 1990) theta_1990 = open.theta();
      if (k == 1999) theta_1999 = open.theta();
      if (k == 2010) theta_2010 = open.theta();
    }
    CHECK(gated.gated() == implausible);
    CHECK(implausible >= 3);  // the outliers (and, for a finite one, the jumps back from it)
    // Ungated, a finite outlier moves theta in a few samples far more than ten samples of
    // ordinary data do: what the gate keeps out.
    if (std::isfinite(outlier))
      CHECK((theta_2010 - theta_1999).norm() > 100.0 * (theta_1999 - theta_1990).norm());
  }
}

TEST_CASE("adaptive autopilot: the rate loop's default gate is on and rides out a 1000 rad/s "
          "gyro sample in hover", "[faults][gate]") {
  using AP = AdaptiveAutopilot<double>;
  // On the ideal path (unfiltered gyro, no latency) the sample reaches RCAC's cost whole and
  // throws the ungated vehicle off; the default path's 30 Hz low-pass already spreads it out
  // (docs/robustness.md), so the gate is checked on both.
  struct Case {
    bool gate, ideal;
  };
  for (const Case c : {Case{true, false}, Case{true, true}, Case{false, true}}) {
    INFO("gate " << c.gate << ", ideal path " << c.ideal);
    SimulationParams sp;
    sp.faults.gyro_spike.axis = 1;
    sp.faults.gyro_spike.value = 1000.0;
    sp.faults.gyro_spike.time = 6.0;
    AutopilotParams<double> ap;
    if (c.ideal) {
      sp.command_latency = 0;
      ap.attitude.gyro_cutoff_hz = 0.0;
    }
    auto sim = std::make_unique<Simulation<AP>>();
    REQUIRE(sim->configure(sp, ap).ok());
    auto p = default_adaptive_params(sim->autopilot().params());
    for (const auto& a : p.rate) REQUIRE(a.gate.enabled);
    if (!c.gate)
      for (auto& a : p.rate) a.gate.enabled = false;
    REQUIRE(configure_adaptive(sim->autopilot(), p).ok());
    const TrajectorySetpoint<double> hover = rcac_test::start_hover(*sim);
    double worst = 0.0;
    for (int k = 0; k < 4000; ++k) {  // 10 s
      sim->step(hover);
      worst = std::max(worst, (sim->plant().state().position - hover.position).norm());
    }
    if (c.gate) {
      CHECK(worst < 0.3);
      CHECK(sim->autopilot().rate_loop().axis(1).augmentation().gated() >= 1);
    } else {
      CHECK(worst > 1.0);  // without it the same sample throws the vehicle off
    }
  }
}

TEST_CASE("faults: gyro scale factor, gyro lag and attitude bias", "[faults]") {
  FaultParams p;
  p.gyro_scale.error = Vec3<double>(0.2, -0.3, 0.0);
  p.gyro_scale.time = 0.01;
  p.gyro_lag.axis = 1;
  p.gyro_lag.samples = 3;
  p.gyro_lag.start_time = 0.02;
  p.gyro_lag.end_time = 0.05;
  p.attitude_bias.angle = Vec3<double>(0.05, 0.0, 0.0);
  p.attitude_bias.time = 0.03;
  Faults f;
  REQUIRE(f.configure(p).ok());
  std::vector<Estimate<double>> seen;
  for (int k = 0; k < 30; ++k) {
    const double t = k * kDt;
    Estimate<double> e = sample(k);
    f.apply(e, t);
    const Estimate<double> in = sample(k);
    const double scale_q = t >= 0.01 ? 0.7 : 1.0;
    CHECK(e.rates[0] == Approx(in.rates[0] * (t >= 0.01 ? 1.2 : 1.0)).epsilon(1e-15));
    if (t >= 0.02 && t < 0.05) {
      // Pitch reads its (scaled) value of 3 periods earlier; the other axes are current.
      const double t3 = (k - 3) * kDt;
      CHECK(e.rates[1] == Approx(sample(k - 3).rates[1] * (t3 >= 0.01 ? 0.7 : 1.0)).epsilon(1e-15));
    } else {
      CHECK(e.rates[1] == Approx(in.rates[1] * scale_q).epsilon(1e-15));
    }
    const double angle = 2.0 * std::acos(std::min(1.0, std::abs(e.attitude.dot(in.attitude))));
    CHECK(angle == Approx(t >= 0.03 ? 0.05 : 0.0).margin(1e-7));
  }
  const auto name = [](const FaultParams& q) { return std::string(validate(q).parameter); };
  FaultParams q;
  q.gyro_scale.error[2] = -1.0;
  CHECK(name(q) == "gyro_scale.error");
  q = {};
  q.gyro_lag.axis = 3;
  q.gyro_lag.samples = 65;
  CHECK(name(q) == "gyro_lag.samples");
  q.gyro_lag.samples = 4;
  q.gyro_lag.end_time = -1.0;
  CHECK(name(q) == "gyro_lag.end_time");
  q = {};
  q.attitude_bias.angle = Vec3<double>(4.0, 0.0, 0.0);
  CHECK(name(q) == "attitude_bias.angle");
}

TEST_CASE("vehicle change: the plant flown differs, the autopilot keeps the nominal model",
          "[faults]") {
  VehicleChange c;
  REQUIRE(validate(c).ok());
  const PlantParams nominal = x500();
  // No change is the preset bit for bit.
  const PlantParams same_plant = changed_plant(nominal, c);
  CHECK(same(same_plant.mass, nominal.mass));
  CHECK(same(same_plant.rotor_x[2], nominal.rotor_x[2]));
  c.mass_scale = 1.5;
  c.inertia_scale = Vec3<double>(1.3, 1.3, 1.3);
  c.com_offset = Eigen::Vector2d(0.03, -0.02);
  c.motor_time_constant_scale = 2.0;
  const PlantParams p = changed_plant(nominal, c);
  CHECK(p.mass == Approx(3.0));
  CHECK(p.inertia[1] == Approx(1.3 * nominal.inertia[1]));
  CHECK(p.rotor_x[0] == Approx(nominal.rotor_x[0] - 0.03));
  CHECK(p.rotor_y[0] == Approx(nominal.rotor_y[0] + 0.02));
  CHECK(p.motor_time_constant_down == Approx(2.0 * nominal.motor_time_constant_down));
  // Loss of effectiveness and battery sag as thrust per command.
  c = {};
  c.rotor_loss.rotor = 2;
  c.rotor_loss.loss = 0.3;
  c.rotor_loss.time = 5.0;
  c.battery_sag.loss = 0.2;
  c.battery_sag.start_time = 0.0;
  c.battery_sag.end_time = 10.0;
  REQUIRE(validate(c).ok());
  CHECK(same(rotor_efficiency(c, 0.0)[2], 1.0));
  CHECK(rotor_efficiency(c, 5.0)[2] == Approx(0.9 * 0.7));
  CHECK(rotor_efficiency(c, 5.0)[0] == Approx(0.9));
  CHECK(rotor_efficiency(c, 20.0)[1] == Approx(0.8));
  Plant plant;
  REQUIRE(plant.configure(nominal).ok());
  PlantState s;
  s.position.z() = -10.0;
  s.rotors = plant.rotor_state_for(RotorCommand<double>::Constant(0.5));
  plant.reset(s);
  const Vec4<double> full = plant.rotor_thrusts();
  plant.set_rotor_efficiency(Vec4<double>(1.0, 0.6, 1.0, 1.0));
  CHECK(plant.rotor_thrusts()[1] == Approx(0.6 * full[1]));
  CHECK(same(plant.rotor_thrusts()[0], full[0]));
  // The simulation gives the autopilot the nominal hover thrust, whatever the payload.
  using AP = Autopilot<double>;
  SimulationParams sp;
  sp.change.mass_scale = 1.5;
  auto sim = std::make_unique<Simulation<AP>>();
  REQUIRE(sim->configure(sp, AutopilotParams<double>{}).ok());
  CHECK(sim->plant().params().mass == Approx(3.0));
  Plant n;
  REQUIRE(n.configure(x500()).ok());
  CHECK(sim->autopilot().params().position.hover_thrust == Approx(n.hover_command()));
  const auto name = [](const VehicleChange& v) { return std::string(validate(v).parameter); };
  VehicleChange v;
  v.rotor_loss.rotor = 1;
  v.rotor_loss.loss = 1.0;
  CHECK(name(v) == "change.rotor_loss.loss");
  v = {};
  v.battery_sag.loss = 0.1;
  CHECK(name(v) == "change.battery_sag.end_time");
  v = {};
  v.mass_scale = 0.0;
  CHECK(name(v) == "change.mass_scale");
}
