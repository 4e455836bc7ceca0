// The float instantiations of the replay (one translation unit per scalar, built in parallel).
#include "replay_core.hpp"

namespace rcac_replay {
Counts replay_float(const Options& o, const SisoFormat& f, LineReader& in, RowWriter& out) {
  return dispatch<float>(o, f, in, out, std::make_integer_sequence<int, kMaxTheta>{});
}
}  // namespace rcac_replay
