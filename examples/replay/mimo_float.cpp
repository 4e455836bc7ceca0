// The float instantiations of the MIMO format (one translation unit per scalar, built in parallel).
#include "mimo_format.hpp"

namespace rcac_replay {
Counts replay_mimo_float(const Options& o, const MimoOptions& m, const MimoFormat& f, LineReader& in, RowWriter& out) {
  return replay_mimo_any<float>(o, m, f, in, out);
}
}  // namespace rcac_replay
