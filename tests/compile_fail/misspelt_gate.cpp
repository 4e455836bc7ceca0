// expect: the augmentation declares has_gate = true but has no member bool gate_frozen() const
#include "rcac/control/axis_loop.hpp"

struct Misspelt {
  static constexpr bool has_gate = true;
  double step(double, double, double) { return 0.0; }
  void reset() {}
  bool gate_frozn() const { return true; }
};

int main() {
  rcac::control::AxisLoop<double, Misspelt> loop;
  return loop.degraded() ? 1 : 0;
}
