// Closed loop: plant + sensors + wind + faults + autopilot (docs/quadcopter.md
// "Autopilot / Simulation"). One step() is one autopilot period: measure, fault the estimate,
// run the autopilot, fault the command, then hold that command over n plant steps (the plant
// step is shrunk, if needed, so that n plant steps make exactly one autopilot period).
//
// The plant runs in double; the autopilot in its own Scalar (float to mimic the flight build),
// converted at the boundary.
#pragma once

#include <cmath>

#include "rcac/core/delay_line.hpp"
#include "rcac/core/error.hpp"
#include "rcac/autopilot/autopilot.hpp"
#include "rcac/sim/faults.hpp"
#include "rcac/sim/plant.hpp"
#include "rcac/sim/sensors.hpp"
#include "rcac/sim/vehicle_change.hpp"
#include "rcac/sim/wind.hpp"

namespace rcac::vehicle {

struct SimulationParams {
  PlantParams plant = x500();
  SensorParams sensors{};
  WindParams wind{};
  FaultParams faults{};
  /// How the vehicle flown differs from `plant` (vehicle_change.hpp). The autopilot's geometry
  /// and hover thrust always come from `plant`, the nominal vehicle.
  VehicleChange change{};
  /// Give the autopilot the (nominal) plant's true hover thrust (PX4 would estimate it in flight); with
  /// false, AutopilotParams::position.hover_thrust is used as given (a model error to adapt to).
  bool use_plant_hover_thrust = true;
  /// Command latency d, in autopilot periods (docs/signal_path.md §2): the rotor command the
  /// plant holds during period k is the one the autopilot computed at k - d. 0: the command acts
  /// at once (the ideal loop). The default, 2 (5 ms at 400 Hz), stands for PX4's sensor ->
  /// controller -> mixer -> ESC chain.
  int command_latency = 2;
};

/// Largest command latency a Simulation accepts, in autopilot periods.
inline constexpr int kMaxCommandLatency = 16;

/// What happened during one autopilot period (the values at its start, when the command was made).
template <class Scalar>
struct SimulationRecord {
  double time = 0.0;                 ///< s
  PlantState truth{};
  Estimate<double> estimate{};       ///< as the autopilot received it (after faults)
  TrajectorySetpoint<double> setpoint{};
  RotorCommand<double> command = RotorCommand<double>::Zero();  ///< as the plant received it
  AutopilotLog<Scalar> log{};
};

template <class AutopilotT>
class Simulation {
 public:
  using Scalar = typename AutopilotT::scalar_type;
  using Record = SimulationRecord<Scalar>;
  /// Called on every step with the autopilot's input (as the autopilot received it) and its
  /// command, before the command goes out; it may replace the command. A processor-in-the-loop
  /// flight (examples/quadcopter/pil_link.hpp) sends the input to the target and flies the
  /// target's command.
  using CommandHook = void (*)(void* context, const Estimate<Scalar>& estimate,
                               const TrajectorySetpoint<Scalar>& setpoint, RotorCommand<Scalar>& command);

  /// Configures every part; `ap.geometry` (and, if asked, the hover thrust) come from the plant.
  ConfigError configure(const SimulationParams& p, AutopilotParams<Scalar> ap) noexcept {
    PlantParams pp = p.plant;
    if (!(ap.step_rate_hz > Scalar(0)))
      return config_error(ErrorCode::not_positive, "step_rate_hz", "must be > 0");
    const double period = 1.0 / double(ap.step_rate_hz);
    if (!(pp.dt > 0.0)) return config_error(ErrorCode::not_positive, "dt", "must be > 0");
    const double n = std::ceil(period / pp.dt - 1e-9);
    substeps_ = n < 1.0 ? 1 : static_cast<int>(n);
    pp.dt = period / double(substeps_);
    // The nominal plant is what the autopilot is set up for; the changed one is flown.
    if (auto e = validate(pp)) return e;
    if (auto e = validate(p.change)) return e;
    if (auto e = plant_.configure(changed_plant(pp, p.change))) return e;
    if (auto e = sensors_.configure(p.sensors)) return e;
    if (auto e = wind_.configure(p.wind)) return e;
    if (auto e = faults_.configure(p.faults)) return e;
    faults_.set_rotor_cap_command(command_for_thrust_fraction(pp, p.faults.rotor_fault.beta));
    if (p.command_latency < 0)
      return config_error(ErrorCode::negative, "command_latency", "must be >= 0");
    if (p.command_latency > kMaxCommandLatency)
      return config_error(ErrorCode::out_of_range, "command_latency", "must be <= 16 periods");
    const RotorGeometry<double> g = geometry(pp);
    ap.geometry.x = g.x.template cast<Scalar>();
    ap.geometry.y = g.y.template cast<Scalar>();
    ap.geometry.spin = g.spin.template cast<Scalar>();
    ap.geometry.max_thrust = Scalar(g.max_thrust);
    ap.geometry.yaw_per_thrust = Scalar(g.yaw_per_thrust);
    // The autopilot's hover thrust is the command that hovers the nominal plant. With thrust
    // linear in the command that is m g / (4 T_max); with the linear_speed map it is the inverse
    // of the speed map (docs/quadcopter.md "Rotors"), and the loops then see the local thrust
    // gain at hover, which differs from the linear model the mixer and position loop assume.
    if (p.use_plant_hover_thrust) ap.position.hover_thrust = Scalar(hover_command(pp));
    ap.position.gravity = Scalar(pp.gravity);
    if (auto e = autopilot_.configure(ap)) return e;
    static_cast<void>(latency_.configure(p.command_latency, RotorCommand<double>::Zero()));
    params_ = p;
    period_ = period;
    time_ = 0.0;
    return config_ok();
  }

  /// Restarts the flight from `initial` (at rest on the ground by default). A state in the air
  /// gets its rotors spun up to hover so the flight starts in trim.
  void reset(const PlantState& initial = PlantState{}) noexcept {
    PlantState s = initial;
    if (initial.position.z() < 0.0 && initial.rotors.isZero())
      s.rotors = plant_.rotor_state_for(RotorCommand<double>::Constant(plant_.hover_command()));
    plant_.reset(s);
    // Commands "in flight" at the start: what holds the initial rotor state (trim in the air,
    // idle on the ground).
    RotorCommand<double> trim = RotorCommand<double>::Zero();
    if (initial.position.z() < 0.0) trim = RotorCommand<double>::Constant(plant_.hover_command());
    latency_.reset(trim);
    sensors_.reseed(params_.sensors.seed);
    wind_.reset(params_.wind.seed);
    faults_.reset();
    autopilot_.reset();
    time_ = 0.0;
    plant_.set_rotor_efficiency(rotor_efficiency(params_.change, time_));
  }

  /// One autopilot period with setpoint `sp`. The command made now reaches the plant
  /// command_latency periods later; `Record::command` is what the plant holds in this period.
  Record step(const TrajectorySetpoint<double>& sp) noexcept {
    Record r;
    r.time = time_;
    r.truth = plant_.state();
    r.setpoint = sp;
    r.estimate = sensors_.measure(plant_);
    faults_.apply(r.estimate, time_);
    const Estimate<Scalar> est = cast(r.estimate);
    const TrajectorySetpoint<Scalar> set = cast(sp);
    RotorCommand<Scalar> u = autopilot_.step(est, set, &r.log);
    if (hook_ != nullptr) hook_(hook_context_, est, set, u);
    r.command = faults_.apply(latency_.push(u.template cast<double>()), time_);
    const double h = plant_.params().dt;
    if (time_varying(params_.change))
      plant_.set_rotor_efficiency(rotor_efficiency(params_.change, time_));
    for (int i = 0; i < substeps_; ++i) {
      plant_.set_wind(wind_.step(h));
      plant_.step(r.command);
    }
    time_ += period_;
    return r;
  }

  /// Installs `hook` (null: none), called with `context`.
  void set_command_hook(CommandHook hook, void* context) noexcept {
    hook_ = hook;
    hook_context_ = context;
  }

  AutopilotT& autopilot() noexcept { return autopilot_; }
  const AutopilotT& autopilot() const noexcept { return autopilot_; }
  const Plant& plant() const noexcept { return plant_; }
  Plant& plant() noexcept { return plant_; }
  double time() const noexcept { return time_; }
  double period() const noexcept { return period_; }
  int substeps() const noexcept { return substeps_; }

  static Estimate<Scalar> cast(const Estimate<double>& e) noexcept {
    Estimate<Scalar> o;
    o.position = e.position.template cast<Scalar>();
    o.velocity = e.velocity.template cast<Scalar>();
    o.acceleration = e.acceleration.template cast<Scalar>();
    o.attitude = e.attitude.template cast<Scalar>();
    o.rates = e.rates.template cast<Scalar>();
    o.landed = e.landed;
    return o;
  }
  static TrajectorySetpoint<Scalar> cast(const TrajectorySetpoint<double>& s) noexcept {
    TrajectorySetpoint<Scalar> o;
    o.position = s.position.template cast<Scalar>();
    o.velocity = s.velocity.template cast<Scalar>();
    o.acceleration = s.acceleration.template cast<Scalar>();
    o.yaw = Scalar(s.yaw);
    o.yaw_rate = Scalar(s.yaw_rate);
    return o;
  }

 private:
  SimulationParams params_{};
  Plant plant_{};
  Sensors sensors_{};
  Wind wind_{};
  Faults faults_{};
  AutopilotT autopilot_{};
  DelayLine<RotorCommand<double>, kMaxCommandLatency> latency_{};
  CommandHook hook_ = nullptr;
  void* hook_context_ = nullptr;
  int substeps_ = 1;
  double period_ = 0.0025;
  double time_ = 0.0;
};

}  // namespace rcac::vehicle
