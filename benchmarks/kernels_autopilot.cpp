// The whole adaptive autopilot step (vehicle_kernels.hpp): wrapper and case set-up, in their own
// translation unit (the largest instantiation of the suite; compiled in parallel with the others).
#include <cmath>

#include "rcac/sim/plant_params.hpp"
#include "vehicle_kernels.hpp"

extern "C" RCAC_BENCH_NOINLINE void kernel_autopilot_f(void* s, const void* in, void* out) {
  auto& ap = *static_cast<rcac_bench::AutopilotCase::State*>(s);
  const auto& x = *static_cast<const rcac_bench::AutopilotIn*>(in);
  static_cast<rcac_bench::AutopilotOut*>(out)->rotors = ap.step(x.est, x.sp, nullptr);
}

namespace rcac_bench {

void AutopilotCase::init(KernelFn kernel, const char* symbol, bool every_tick, bool supervised,
                         bool px4_rate_control, bool gain_compression) noexcept {
  using namespace rcac::vehicle;
  fn = kernel;
  const char* variant = gain_compression ? "px4-schedule-px4-rate-control-gain-compression"
                        : px4_rate_control ? "px4-schedule-px4-rate-control"
                        : supervised     ? "px4-schedule-supervised"
                        : every_tick     ? "all-loops-400Hz"
                                         : "px4-schedule";
  info = {"autopilot_step", "rcac", "float", 18, "two-row", variant, 0, symbol};
  AutopilotParams<float> p;
  if (px4_rate_control) follow_px4_rate_control(p.attitude);
  p.attitude.gain_compression = gain_compression;
  if (every_tick) p.position_rate_hz = p.velocity_rate_hz = 400.0f;
  if (supervised) {
    // The program's supervisor and gyro check (supervise_adaptation). The inputs below are
    // independent random samples, whose attitude jumps from tick to tick: with the flown threshold
    // the check would raise the alarm at once. A threshold no residual reaches keeps the nominal
    // path (every tick's filter update and the checkpoints), whose cost does not depend on the
    // values.
    supervise_adaptation(p);
    p.consistency.threshold = 1e30f;
  }
  const RotorGeometry<double> g = geometry(x500());
  p.geometry.x = g.x.cast<float>();
  p.geometry.y = g.y.cast<float>();
  p.geometry.spin = g.spin.cast<float>();
  p.geometry.max_thrust = static_cast<float>(g.max_thrust);
  p.geometry.yaw_per_thrust = static_cast<float>(g.yaw_per_thrust);
  state = State{};
  (void)state.configure(p);
  (void)configure_adaptive(state, default_adaptive_params(state.params()));
  Lcg r;
  for (auto& e : table) {
    e.sp = TrajectorySetpoint<float>{};
    e.sp.position = Vec3<float>(0.0f, 0.0f, -10.0f);
    e.est.position = e.sp.position;
    for (int i = 0; i < 3; ++i) {
      e.est.position(i) += 0.5f * r.next<float>();
      e.est.velocity(i) = 0.5f * r.next<float>();
      e.est.acceleration(i) = 0.5f * r.next<float>();
      e.est.rates(i) = 0.3f * r.next<float>();
    }
    const float qx = 0.025f * r.next<float>(), qy = 0.025f * r.next<float>(), qz = 0.025f * r.next<float>();
    e.est.attitude = Quat<float>(1.0f, qx, qy, qz).normalized();
    e.est.landed = false;
  }
  out = {};
  idx = 0;
}

bool AutopilotCase::ok() noexcept {
  using rcac::StepStatus;
  bool good = out.rotors.allFinite();
  for (int i = 0; i < 3; ++i) {
    good = good && state.position_loop().axis(i).augmentation().status() == StepStatus::updated;
    good = good && state.velocity_loop().axis(i).augmentation().status() == StepStatus::updated;
    good = good && state.attitude_loop().axis(i).augmentation().status() == StepStatus::updated;
    good = good && state.rate_loop().axis(i).augmentation().status() == StepStatus::updated;
  }
  return good;
}

}  // namespace rcac_bench
