// rcac::rcac: the umbrella target puts every layer on the include path (layers.hpp checks each
// without parsing the heavy ones); the program uses the core.
#define RCAC_CONSUMER_LAYER 6
#include "layers.hpp"

#include <rcac/rcac.hpp>

int main() { return rcac::Rcac<float, 2>{}.theta().size() == 2 ? 0 : 1; }
