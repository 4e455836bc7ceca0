// Umbrella header of the reference vehicle (layer 3).
#pragma once

#include "rcac/vehicle/types.hpp"
#include "rcac/vehicle/plant_params.hpp"
#include "rcac/vehicle/plant.hpp"
#include "rcac/vehicle/random.hpp"
#include "rcac/vehicle/sensors.hpp"
#include "rcac/vehicle/wind.hpp"
#include "rcac/vehicle/faults.hpp"
