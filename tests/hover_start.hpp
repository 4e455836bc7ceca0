// Puts a simulation in hover 10 m up (NED z = -10) and returns the setpoint that holds it there.
#pragma once

#include "rcac/sim/sim.hpp"

namespace rcac_test {

template <class Sim>
rcac::vehicle::TrajectorySetpoint<double> start_hover(Sim& sim) {
  rcac::vehicle::PlantState start;
  start.position = rcac::vehicle::Vec3<double>(0.0, 0.0, -10.0);
  sim.reset(start);
  rcac::vehicle::TrajectorySetpoint<double> hover;
  hover.position = start.position;
  return hover;
}

}  // namespace rcac_test
