// Which layers' headers the target a consumer links puts on the include path. The including file
// defines RCAC_CONSUMER_LAYER: 1 rcac::core, 2 rcac::control, 3 rcac::autopilot, 4 rcac::sim,
// 5 rcac::analysis, 6 rcac::rcac (everything). Its own layer and every lower one must be visible
// (a target links the layer below it), and no higher one: each target's include root holds its own
// layer only, so that code built against rcac::core cannot include a simulator header by mistake.
// Checked with __has_include, which resolves an include as #include does without reading it.
#pragma once

#ifndef RCAC_CONSUMER_LAYER
#error "define RCAC_CONSUMER_LAYER before including layers.hpp"
#endif

#if !__has_include(<Eigen/Core>)
#error "Eigen is not on the include path: rcac::core must bring it"
#endif
#if !__has_include(<rcac/rcac.hpp>) || !__has_include(<rcac/core/updater.hpp>)
#error "the core headers are not on the include path"
#endif

#if RCAC_CONSUMER_LAYER >= 2 && !__has_include(<rcac/control/control.hpp>)
#error "the control headers are not on the include path"
#elif RCAC_CONSUMER_LAYER < 2 && __has_include(<rcac/control/control.hpp>)
#error "the control headers are visible through a lower layer's target"
#endif

#if RCAC_CONSUMER_LAYER >= 3 && !__has_include(<rcac/autopilot/adaptive_autopilot.hpp>)
#error "the autopilot headers are not on the include path"
#elif RCAC_CONSUMER_LAYER < 3 && __has_include(<rcac/autopilot/adaptive_autopilot.hpp>)
#error "the autopilot headers are visible through a lower layer's target"
#endif

#if RCAC_CONSUMER_LAYER >= 4 && !__has_include(<rcac/sim/sim.hpp>)
#error "the sim headers are not on the include path"
#elif RCAC_CONSUMER_LAYER < 4 && __has_include(<rcac/sim/sim.hpp>)
#error "the sim headers are visible through a lower layer's target"
#endif

#if RCAC_CONSUMER_LAYER >= 5 && !__has_include(<rcac/analysis/rate_margin.hpp>)
#error "the analysis headers are not on the include path"
#elif RCAC_CONSUMER_LAYER < 5 && __has_include(<rcac/analysis/rate_margin.hpp>)
#error "the analysis headers are visible through a lower layer's target"
#endif
