// rcac: retrospective cost adaptive control for flight stacks. The adaptive core (layer 1).
//
//   #include <rcac/rcac.hpp>
//
// brings in the RCAC updater (SISO and MIMO), the digital PID regressors, the deadzones and error normalisations,
// and the other drift protections. Depends on Eigen alone; no heap, no exceptions.
#pragma once

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/core/updater.hpp"
#include "rcac/core/mimo_updater.hpp"
#include "rcac/core/deadzone.hpp"
#include "rcac/core/normalization.hpp"
#include "rcac/core/protection.hpp"
#include "rcac/core/regressor.hpp"
#include "rcac/core/mimo_regressor.hpp"
