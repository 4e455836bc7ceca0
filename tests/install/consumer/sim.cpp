// rcac::sim: the simulator's umbrella; one plant step of the reference quadcopter.
#define RCAC_CONSUMER_LAYER 4
#include "layers.hpp"

#include <rcac/sim/sim.hpp>

int main() {
  rcac::vehicle::Plant plant;
  if (plant.configure(rcac::vehicle::x500())) return 1;
  plant.step(rcac::vehicle::RotorCommand<double>::Zero());  // rotors stopped: stays on the ground
  return 0;
}
