// The autopilot layer on the Cortex-M4F, for the no-heap check of run_embedded.sh (see
// layer_core.cpp): every autopilot header (layer_headers.hpp) and explicit instantiations of the
// cascade (fixed gains and adaptive, the autopilot flown), its loops, mixer and gyro check, in
// float, plus the adaptive set-up functions. Built with the include roots of core, control and
// autopilot alone: the deployable autopilot needs nothing of sim or analysis.
#include "layer_headers.hpp"

namespace rcac::vehicle {
template class Mixer<float>;
template class RateConsistency<float>;
template class PositionControl<float>;
template class PositionControl<float, PositionRcac<float>, VelocityRcac<float>>;
template class AttitudeControl<float>;
template class AttitudeControl<float, AttitudeRcac<float>, RateRcac<float>>;
template class Autopilot<float>;
template class Autopilot<float, PositionRcac<float>, VelocityRcac<float>, AttitudeRcac<float>,
                         RateRcac<float>>;  // AdaptiveAutopilot<float>
template AdaptiveParams<float> default_adaptive_params(const AutopilotParams<float>&) noexcept;
template ConfigError configure_adaptive(AdaptiveAutopilot<float>&, const AdaptiveParams<float>&) noexcept;
template void supervise_adaptation(AutopilotParams<float>&) noexcept;
}  // namespace rcac::vehicle
