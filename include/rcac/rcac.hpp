// rcac: retrospective cost adaptive control for flight stacks. The adaptive core (layer 1).
//
//   #include <rcac/rcac.hpp>
//
// brings in the RCAC updaters (SISO and MIMO), the digital PID regressors, the deadzones and error
// normalisations, the other drift protections, and the measurement-path filters a rate loop runs
// behind (biquad low-pass and notch, a fixed latency line). Depends on Eigen alone; no heap, no
// exceptions.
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
#include "rcac/core/biquad.hpp"
#include "rcac/core/delay_line.hpp"
#include "rcac/core/gain_compression.hpp"
#include "rcac/core/noise_floor.hpp"
