// The RCAC updater of one scalar control channel u_k = φ_k θ_k (docs/algorithm.md §1–§2): Rcac, the
// updater core (updater_core.hpp) at l_z = l_u = 1 with a two-row kernel.
//
// Each step minimises, exactly, the retrospective cost
//
//     J_k(θ) = Σ_j λ^{k−j} [ R_z ẑ_j(θ)² + R_u (φ_j θ)² ] + λ^m (θ − θ₀)ᵀ P₀⁻¹ (θ − θ₀),
//     ẑ_j(θ) = z_j + Σ_i N_i (φ_{j−i} θ − u_{j−i}),
//
// (sum over the steps that updated, m of them) by the recursion of docs/algorithm.md §2. The only
// inverse is a closed-form 2×2 (R_u > 0, the "two-row" form) or a scalar (R_u = 0, the "one-row"
// form). Two kernels compute it (docs/benchmarks.md): Kernel::scalar, element-by-element loops for
// every target (kernel_two_row.hpp), and Kernel::sse, four SSE lanes for float with 2 ≤ lθ ≤ 4 on
// x86-64 (kernel_two_row_sse.hpp); default_kernel() says which is used where. Both are tested against
// the batch least-squares minimiser and against each other.
#pragma once

#include "rcac/core/updater_core.hpp"

namespace rcac {

/// RCAC updater for one channel. Scalar: float or double. NTheta = lθ (number of gains). NF = n_f
/// (taps of the target filter). K: the kernel (default_kernel(); Kernel::scalar is always available).
/// The updater core at l_z = l_u = 1: step(z, φ, u_prev) takes and returns scalars.
template <class Scalar, int NTheta, int NF = 2, Kernel K = default_kernel<Scalar, NTheta>()>
class Rcac : public RcacCore<Scalar, 1, 1, NTheta, NF, K> {
  static_assert(K != Kernel::block, "Rcac takes a two-row kernel; MimoRcac is the block kernel's updater");

 public:
  /// Not configured: step() returns u = 0, StepStatus::not_configured until configure() succeeds.
  Rcac() = default;
  /// True when R_u > 0: the step uses the two-row form (else the one-row form); control_rows().
  bool two_row() const noexcept { return this->control_rows(); }
};

}  // namespace rcac
