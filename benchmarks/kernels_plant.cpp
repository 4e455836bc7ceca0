// One plant step (vehicle_kernels.hpp), host only: wrapper and case set-up.
#include "vehicle_kernels.hpp"

extern "C" RCAC_BENCH_NOINLINE void kernel_plant_step(void* s, const void* in, void* out) {
  auto& plant = *static_cast<rcac::vehicle::Plant*>(s);
  plant.step(*static_cast<const rcac::vehicle::RotorCommand<double>*>(in));
  const auto& p = plant.state().position;
  double* o = static_cast<double*>(out);
  o[0] = p.x();
  o[1] = p.y();
  o[2] = p.z();
}

namespace rcac_bench {

void PlantCase::init(KernelFn kernel, const char* symbol) noexcept {
  using namespace rcac::vehicle;
  fn = kernel;
  info = {"plant_step", "rcac", "double", 0, "-", "x500-rk4", 0, symbol};
  (void)state.configure(x500());
  initial = PlantState{};
  initial.position = Vec3<double>(0.0, 0.0, -100.0);
  initial.rotors = state.rotor_state_for(RotorCommand<double>::Constant(state.hover_command()));
  state.reset(initial);
  Lcg r;
  for (auto& u : table)
    for (int i = 0; i < 4; ++i) u(i) = state.hover_command() + 0.05 * r.next<double>();
  out[0] = out[1] = 0.0;
  out[2] = -100.0;
  idx = 0;
}

const void* PlantCase::next() noexcept {
  if (idx == 0) state.reset(initial);
  const auto* u = &table[idx];
  idx = next_index(idx);
  return u;
}

}  // namespace rcac_bench
