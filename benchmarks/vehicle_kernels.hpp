// Vehicle-level kernels: the whole adaptive autopilot step (float) and one plant step
// (double, host only), in the same KernelFn form as kernels.hpp so that every harness measures them
// the same way. The case set-up (configure, input tables) and the wrappers are defined out of line in
// kernels_autopilot.cpp and kernels_plant.cpp, so that the harnesses compile only the declarations
// (the autopilot is the largest template of the suite: its own translation unit keeps builds parallel).
#pragma once

#include "kernels.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/sim/plant.hpp"

namespace rcac_bench {

// ---- the whole adaptive autopilot step ----------------------------------------------------------

struct AutopilotIn {
  rcac::vehicle::Estimate<float> est;
  rcac::vehicle::TrajectorySetpoint<float> sp;
};

struct AutopilotOut {
  rcac::vehicle::RotorCommand<float> rotors = rcac::vehicle::RotorCommand<float>::Zero();
};

/// AdaptiveAutopilot<float> with default_adaptive_params (docs/algorithm.md §9: RCAC on all 12 axes of G_r, G_v,
/// G_q, G_ω; two-row, lθ = 1 on G_r/G_q and 2 on G_v/G_ω), the X500 mixer geometry, no log.
/// every_tick = true: all four loops at 400 Hz, so every call runs the whole cascade, 12 RCAC updates
/// and the mixer (the worst tick). false: the default PX4-like schedule (G_r, G_v at 100 Hz): the mean
/// over calls is the average tick, the max the full tick. supervised: the px4 schedule with the
/// supervisor and the gyro check (AutopilotParams::supervisor, ::consistency) on; px4_rate_control:
/// the px4 schedule with PX4's rate controller and gyro path.
/// Inputs: an estimate near hover, 10 m up, with independent uniform errors (position ±0.5 m, velocity
/// ±0.5 m/s, acceleration ±0.5 m/s², attitude ≈ ±3° per axis, rates ±0.3 rad/s), not landed.
struct AutopilotCase {
  using State = rcac::vehicle::AdaptiveAutopilot<float>;
  State state;
  AutopilotIn table[RCAC_BENCH_TABLE];
  AutopilotOut out;
  int idx = 0;
  CaseInfo info;
  KernelFn fn;

  /// supervised: the px4 schedule with the supervisor and its gyro check on (supervise_adaptation).
  /// px4_rate_control: the px4 schedule with PX4 v1.15's rate controller and gyro path
  /// (follow_px4_rate_control).
  void init(KernelFn kernel, const char* symbol, bool every_tick, bool supervised = false,
            bool px4_rate_control = false,
            bool gain_compression = false) noexcept;  // kernels_autopilot.cpp
  const void* next() noexcept {
    const AutopilotIn* e = &table[idx];
    idx = next_index(idx);
    return e;
  }
  /// All 12 augmentations' last status is `updated` and the rotor commands are finite.
  bool ok() noexcept;  // kernels_autopilot.cpp
  static constexpr int warmup_steps = 16;  // the take-off reset, then every RCAC past its warm-up
};

// ---- one plant step (host: the plant is double) --------------------------------------------------

/// rcac::vehicle::Plant (x500(), dt = 1 ms, RK4 as the library integrates it) in flight 100 m up,
/// rotors spun up to hover, commands hover ± 0.05 uniform; the state is reset to the same hover at
/// every wrap of the input table (outside the timed call), so it never reaches the ground.
struct PlantCase {
  using State = rcac::vehicle::Plant;
  State state;
  rcac::vehicle::PlantState initial;
  rcac::vehicle::RotorCommand<double> table[RCAC_BENCH_TABLE];
  double out[3] = {0, 0, 0};
  int idx = 0;
  CaseInfo info;
  KernelFn fn;

  void init(KernelFn kernel, const char* symbol) noexcept;  // kernels_plant.cpp
  const void* next() noexcept;                              // kernels_plant.cpp
  bool ok() const noexcept { return out[2] < 0.0; }         // still in the air
  static constexpr int warmup_steps = 2;
};

}  // namespace rcac_bench

extern "C" void kernel_autopilot_f(void* s, const void* in, void* out);
extern "C" void kernel_plant_step(void* s, const void* in, void* out);
