// The float instantiations of the MIMO format (one translation unit per scalar, built in parallel).
#include "mimo_format.hpp"

namespace rcac_replay {
void replay_mimo_float(const Options& o, const MimoOptions& m, std::ostream& out) { replay_mimo_any<float>(o, m, out); }
}  // namespace rcac_replay
