// rcac::control: one PI axis loop with its RCAC augmentation, configured and stepped once.
#define RCAC_CONSUMER_LAYER 2
#include "layers.hpp"

#include <cmath>
#include <rcac/control/control.hpp>

int main() {
  rcac::control::AxisLoop<float, rcac::control::RcacAugmentation<float, rcac::RegressorKind::PI>> loop;
  rcac::control::AxisLoopParams<float> p;
  p.kp = 1.0f;
  p.ki = 0.1f;
  p.dt = 0.0025f;
  if (loop.configure(p)) return 1;
  return std::isfinite(loop.step(1.0f, 0.0f)) ? 0 : 1;
}
