// expect: the augmentation declares supervisable = true but lacks one of checkpoint()
#include "rcac/control/supervisor.hpp"

struct Misspelt {
  using scalar_type = double;
  static constexpr bool supervisable = true;
  void checkpoint() {}
  bool restore_checkpoint() { return true; }
  void suspnd(bool) {}
  void set_share(double) {}
};

int main() { return rcac::control::detail::can_supervise<Misspelt>::value ? 0 : 1; }
