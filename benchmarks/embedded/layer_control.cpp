// The control layer on the Cortex-M4F, for the no-heap check of run_embedded.sh (see
// layer_core.cpp): every control header (layer_headers.hpp) and explicit instantiations of the
// axis loop with and without its RCAC augmentation (P, PI, PID), the augmentation itself and the
// supervisor, in float. Built with the include roots of core and control alone.
#include "layer_headers.hpp"

namespace rcac::control {
template class RcacAugmentation<float, RegressorKind::P>;
template class RcacAugmentation<float, RegressorKind::PI>;
template class RcacAugmentation<float, RegressorKind::PID>;
template class RcacAugmentation<float, RegressorKind::PI, 2, true>;
template class AxisLoop<float>;
template class AxisLoop<float, RcacAugmentation<float, RegressorKind::P>>;
template class AxisLoop<float, RcacAugmentation<float, RegressorKind::PI>>;
template class AxisLoop3<float>;
template class AxisLoop3<float, RcacAugmentation<float, RegressorKind::PI>>;
template class AdaptationSupervisor<float>;
}  // namespace rcac::control
