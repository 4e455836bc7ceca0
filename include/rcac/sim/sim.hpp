// Umbrella header of the reference vehicle: the autopilot (rcac/autopilot/) and the simulator
// around it (rcac/sim/).
#pragma once

#include "rcac/autopilot/types.hpp"
#include "rcac/sim/plant_params.hpp"
#include "rcac/sim/plant.hpp"
#include "rcac/sim/random.hpp"
#include "rcac/sim/sensors.hpp"
#include "rcac/sim/wind.hpp"
#include "rcac/sim/faults.hpp"
#include "rcac/sim/vehicle_change.hpp"
#include "rcac/autopilot/rate_consistency.hpp"
#include "rcac/autopilot/mixer.hpp"
#include "rcac/autopilot/position_control.hpp"
#include "rcac/autopilot/attitude_control.hpp"
#include "rcac/sim/mission.hpp"
#include "rcac/autopilot/autopilot.hpp"
#include "rcac/sim/simulation.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
