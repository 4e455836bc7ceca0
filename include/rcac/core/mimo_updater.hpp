// The MIMO RCAC updater (docs/algorithm.md §8): MimoRcac, the updater core (updater_core.hpp) with the
// block kernel (kernel_block.hpp), for l_z performance variables and l_u coupled controls
// u_k = Φ_k θ_k (Φ_k ∈ R^{l_u×lθ}). Validation, the acceptance test of a step, adjust(), freeze, the
// warm-up and the result type are those of the single-control updater Rcac: one core for both.
#pragma once

#include "rcac/core/updater_core.hpp"

namespace rcac {

/// RCAC updater for l_u coupled controls. Scalar: float or double. LZ = l_z, LU = l_u, LTheta = lθ,
/// NF = n_f (default 2, as Rcac). step(z, Φ, u_prev) takes vectors z ∈ R^{l_z}, u ∈ R^{l_u}.
template <class Scalar, int LZ, int LU, int LTheta, int NF = 2>
using MimoRcac = RcacCore<Scalar, LZ, LU, LTheta, NF, Kernel::block>;

}  // namespace rcac
