// rcac::analysis: the linearised rate loop's dominant pole at the default model. Parsing
// rate_margin.hpp (Eigen's eigenvalue solver) costs ten times any other layer's program, so with
// RCAC_CONSUMER_LIGHT (the build-tree ways and pkg-config) the program only checks the include
// roots (layers.hpp), which is all that differs between the ways; the installed package's
// consumer compiles and runs the whole program.
#define RCAC_CONSUMER_LAYER 5
#include "layers.hpp"

#ifdef RCAC_CONSUMER_LIGHT
int main() { return 0; }
#else
#include <rcac/analysis/rate_margin.hpp>

int main() {
  const auto pole = rcac::vehicle::dominant_pole(rcac::vehicle::RateLoopModel{}, 0.15);
  return pole.modulus > 0.0 && pole.modulus < 1.0 ? 0 : 1;  // the default loop is stable
}
#endif
