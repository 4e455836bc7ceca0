// expect: the augmentation declares holds_adaptation = true but has no member void hold(bool)
#include "rcac/control/axis_loop.hpp"

struct Misspelt {
  static constexpr bool holds_adaptation = true;
  double step(double, double, double) { return 0.0; }
  void reset() {}
  void hlod(bool) {}  // misspelt: must not silently make hold_adaptation() a no-op
};

int main() {
  rcac::control::AxisLoop<double, Misspelt> loop;
  loop.hold_adaptation(true);
}
