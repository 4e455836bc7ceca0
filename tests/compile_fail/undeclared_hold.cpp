// expect: the augmentation has hold(bool) but does not declare static constexpr bool holds_adaptation = true
#include "rcac/control/axis_loop.hpp"

struct Undeclared {
  double step(double, double, double) { return 0.0; }
  void reset() {}
  void hold(bool) {}  // without the declaration the loop would ignore it
};

int main() { rcac::control::AxisLoop<double, Undeclared> loop; }
