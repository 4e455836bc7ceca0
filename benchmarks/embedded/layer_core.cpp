// The core layer on the Cortex-M4F, for the no-heap check of run_embedded.sh: every core header
// (layer_headers.hpp, generated from include/rcac/rcac.hpp and include/rcac/core/*.hpp) and
// explicit instantiations of the core's class templates in float at the sizes an autopilot uses.
// An explicit instantiation compiles every member function, used by the benchmark kernels or not,
// so the object's undefined symbols show every run-time function the layer can call; none may be an
// allocator. The object is compiled only (no image, no effect on the instruction counts). Built
// with the include root of the core alone: a header of a higher layer would not be found.
#include "layer_headers.hpp"

namespace rcac {
// Updaters: SISO (P, PI, PID sizes), MIMO (Kernel::block), with drift protections.
template class RcacCore<float, 1, 1, 1>;
template class RcacCore<float, 1, 1, 2>;
template class RcacCore<float, 1, 1, 3>;
template class Rcac<float, 1>;
template class Rcac<float, 2>;
template class Rcac<float, 3>;
template class RcacCore<float, 2, 2, 4, 2, Kernel::block>;
template class Leakage<float>;
template class EModification<float>;
template class BoxProjection<float, 2>;
template class EllipsoidProjection<float, 2>;
template class CovarianceBound<float>;
template class Protected<Rcac<float, 2>, BoxProjection<float, 2>, CovarianceBound<float>>;
// Regressors (PidRegressor: below).
template class BlockPidRegressor<float, RegressorKind::PI, 2>;
template class SharedPidRegressor<float, RegressorKind::PI, 2, 2>;
// Deadzones and error normalisations.
template class HardDeadzone<float>;
template class CubicDeadzone<float>;
template class SmoothDeadzone<float>;
template class Deadzone<float>;
template class RationalNormalization<float>;
template class AtanNormalization<float>;
template class AlgebraicNormalization<float>;
template class TanhNormalization<float>;
template class ErfNormalization<float>;
template class Normalization<float>;
// Measurement-path filters.
template class Biquad<float>;
template class Biquad<float, 3>;
template class DelayLine<float, 4>;
}  // namespace rcac

// PidRegressor's two step() overloads each static_assert that the other one is the right call, so
// the class cannot be explicitly instantiated: external functions use every member instead.
namespace rcac_layer_check {
using rcac::PidRegressor;
using rcac::RegressorKind;
template <class R, class... E>
void use(R& r, E... e) noexcept {
  (void)r.configure(typename R::Params{});
  (void)r.step(e...);
  r.reset();
}
void regressors(PidRegressor<float, RegressorKind::P>& p, PidRegressor<float, RegressorKind::PI>& pi,
                PidRegressor<float, RegressorKind::PD>& pd, PidRegressor<float, RegressorKind::PID>& pid,
                PidRegressor<float, RegressorKind::PI, true>& pi_ff, float e, float r) noexcept {
  use(p, e);
  use(pi, e);
  use(pd, e);
  use(pid, e);
  use(pi_ff, e, r);
}
}  // namespace rcac_layer_check
