// Layer 2 umbrella: the generic control-loop block (fixed-gain P/PID + adaptive slot).
#pragma once

#include "rcac/control/axis_loop.hpp"
#include "rcac/control/rcac_augmentation.hpp"
#include "rcac/control/supervisor.hpp"
