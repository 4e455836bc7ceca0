// An augmentation that declares each capability and has its members compiles (the control case:
// the other snippets fail for their mistake, not for a missing include).
#include "rcac/control/axis_loop.hpp"
#include "rcac/control/supervisor.hpp"

struct Complete {
  using scalar_type = double;
  static constexpr bool takes_adaptive_share = true;
  static constexpr bool holds_adaptation = true;
  static constexpr bool has_gate = true;
  static constexpr bool supervisable = true;
  double step_adaptive(double, double, double) { return 0.0; }
  void reset() {}
  void hold(bool) {}
  bool gate_frozen() const { return false; }
  void checkpoint() {}
  bool restore_checkpoint() { return true; }
  void suspend(bool) {}
  void set_share(double) {}
};

static_assert(rcac::control::detail::can_supervise<Complete>::value, "supervisable");

int main() {
  rcac::control::AxisLoop<double, Complete> loop;
  loop.hold_adaptation(true);
  return loop.degraded() ? 1 : 0;
}
