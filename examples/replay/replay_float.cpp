// The float instantiations of the replay (one translation unit per scalar, built in parallel).
#include "replay_core.hpp"

namespace rcac_replay {
void replay_float(const Options& o, const Log& log, std::ostream& out) {
  dispatch<float>(o, log, out, std::make_integer_sequence<int, kMaxTheta>{});
}
}  // namespace rcac_replay
