// Umbrella header of the reference vehicle (layer 3).
#pragma once

#include "rcac/vehicle/types.hpp"
#include "rcac/vehicle/plant_params.hpp"
#include "rcac/vehicle/plant.hpp"
#include "rcac/vehicle/random.hpp"
#include "rcac/vehicle/sensors.hpp"
#include "rcac/vehicle/wind.hpp"
#include "rcac/vehicle/faults.hpp"
#include "rcac/vehicle/vehicle_change.hpp"
#include "rcac/vehicle/rate_consistency.hpp"
#include "rcac/vehicle/mixer.hpp"
#include "rcac/vehicle/position_control.hpp"
#include "rcac/vehicle/attitude_control.hpp"
#include "rcac/vehicle/mission.hpp"
#include "rcac/vehicle/autopilot.hpp"
#include "rcac/vehicle/simulation.hpp"
#include "rcac/vehicle/adaptive_autopilot.hpp"
