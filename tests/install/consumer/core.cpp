// rcac::core: the umbrella of the adaptive core only; exits 0 when an RCAC step adapts. Eigen
// comes through rcac::core (the consumer never names it).
#define RCAC_CONSUMER_LAYER 1
#include "layers.hpp"

#include <rcac/rcac.hpp>

int main() {
  rcac::Rcac<float, 2> r;
  rcac::Rcac<float, 2>::Config c;
  c.filter << 0.0f, -1.0f;
  c.warmup = 0;
  if (r.configure(c)) return 1;
  float u = 0.0f;
  for (int k = 0; k < 10; ++k) u = r.step(1.0f, Eigen::RowVector2f(1.0f, 0.5f), u).u;
  return r.theta().norm() > 0.0f ? 0 : 1;
}
