// rcac::autopilot: the adaptive autopilot (the deployable cascade) with its default gains on a
// quad-X of 0.17 m arms, configured and stepped once.
#define RCAC_CONSUMER_LAYER 3
#include "layers.hpp"

#include <rcac/autopilot/adaptive_autopilot.hpp>

int main() {
  using namespace rcac::vehicle;
  AutopilotParams<float> p;
  p.geometry.x << 0.17f, -0.17f, 0.17f, -0.17f;
  p.geometry.y << 0.17f, -0.17f, -0.17f, 0.17f;
  p.geometry.spin << 1.0f, 1.0f, -1.0f, -1.0f;
  p.geometry.max_thrust = 8.5f;
  p.geometry.yaw_per_thrust = 0.016f;
  AdaptiveAutopilot<float> ap;
  if (ap.configure(p)) return 1;
  if (configure_adaptive(ap, default_adaptive_params(ap.params()))) return 2;
  Estimate<float> est;
  est.landed = false;
  TrajectorySetpoint<float> sp;
  sp.position = Vec3<float>(0.0f, 0.0f, -1.0f);
  return ap.step(est, sp, nullptr).allFinite() ? 0 : 3;
}
