// The two-row kernel on four SSE lanes (Kernel::sse): float, 2 ≤ lθ ≤ 4, x86-64 builds with SSE2 and
// without RCAC_NO_SIMD (RCAC_HAVE_SSE, macros.hpp). On x86-64 scalar SSE code spends more instructions
// on register copies than on arithmetic; here a vector of lθ ≤ 4 entries is one register (lanes ≥ lθ
// are zero), P is held as lθ column registers, P a and P b are column sums, the dot products are lane
// sums, and all of P's columns are updated at once. The results agree with Kernel::scalar to rounding
// (the lanes sum in a different order), not bit for bit; tests/test_kernels.cpp compares them.
// In a build without RCAC_HAVE_SSE this header declares nothing, and naming Kernel::sse is an error
// (updater_core.hpp), never a silent fallback to another layout.
#pragma once

#include "rcac/core/kernel_two_row.hpp"
#include "rcac/core/simd.hpp"

#if defined(RCAC_HAVE_SSE)
namespace rcac::detail {

template <class Core, int NTheta, int NF>
class TwoRowSseStep;

/// Kernel::sse: the two-row recursion on four float lanes, P stored as full 4 × 4 columns: the state
/// and the update; TwoRowSseStep is the step around it.
template <int NTheta, int NF>
class TwoRowSseKernel : public TwoRowState<float, NTheta, NF, true> {
  static_assert(NTheta >= 2 && NTheta <= 4, "Kernel::sse takes float with 2 <= NTheta <= 4");
  using Base = TwoRowState<float, NTheta, NF, true>;

 public:
  using Base::lambda_inv_;
  using Base::lambda_over_r_;
  using Base::residual_;
  using Base::theta_;
  using typename Base::Config;
  using typename Base::Regressor;
  using typename Base::Result;

  /// The step of an updater core with this kernel (CRTP base of RcacCore).
  template <class Core>
  using Step = TwoRowSseStep<Core, NTheta, NF>;

  // The recursion of kernel_two_row.hpp on four lanes. The updated columns' lower triangle is then
  // replaced by the mirror of the upper one (the two triangles' packed results differ in rounding),
  // so the stored P is exactly symmetric and the next step's columns read the same entries the
  // scalar kernel would.
  template <bool TwoRow, bool Forgetting>
  RCAC_ALWAYS_INLINE bool update(float z, float uf, simd::f4 b) noexcept {
    using namespace simd;
    constexpr int n = NTheta;
    f4 col[static_cast<std::size_t>(n)];
    for_each<0, n>([&](auto j) { col[j.value] = _mm_load_ps(this->P_col(j)); });
    const f4 a = _mm_load_ps(this->acc_col(0));  // Φ_f
    const f4 t = _mm_load_ps(this->theta_.data());
    f4 pa = mul(col[0], lane<0>(a));
    for_each<1, n>([&](auto j) { pa = mul_add(col[j.value], lane<j>(a), pa); });

    f4 k1, k2 = zero(), pb = zero(), th;
    float zhat;  // ẑ_k(θ_{k−1}) = z + Φ_f θ − u_f
    if constexpr (TwoRow) {
      pb = mul(col[0], lane<0>(b));
      for_each<1, n>([&](auto j) { pb = mul_add(col[j.value], lane<j>(b), pb); });
      // (a·Pa + λ/R_z, b·Pa, b·Pb + λ/R_u, a·θ) in one register: S and the ẑ sum.
      const f4 s =
          add(sums<n>(mul(a, pa), mul(b, pa), mul(b, pb), mul(a, t)), _mm_load_ps(this->lambda_over_r_));
      const float saa = _mm_cvtss_f32(s), sab = _mm_cvtss_f32(lane<1>(s));
      const float sbb = _mm_cvtss_f32(_mm_movehl_ps(s, s));
      zhat = (z - uf) + _mm_cvtss_f32(lane<3>(s));
      const float eb = sum<n>(mul(b, t));
      const float det = saa * sbb - sab * sab;
      if (!(det > 0.0f)) return false;         // also rejects NaN
      const f4 c = mul(s, splat(1.0f / det));  // (c_aa, c_ab, c_bb, ·) = (saa, sab, sbb, ·) / det
      const f4 c_aa = lane<0>(c), c_ab = lane<1>(c), c_bb = lane<2>(c);
      k1 = neg_mul_add(c_ab, pb, mul(c_bb, pa));
      k2 = neg_mul_add(c_ab, pa, mul(c_aa, pb));
      th = neg_mul_add(k2, splat(eb), neg_mul_add(k1, splat(zhat), t));
    } else {
      const float saa = lambda_over_r_[0] + sum<n>(mul(a, pa));
      zhat = (z - uf) + sum<n>(mul(a, t));
      if (!(saa > 0.0f)) return false;
      k1 = mul(pa, splat(1.0f / saa));
      th = neg_mul_add(k1, splat(zhat), t);
    }
    // P_k = (P − k1 Paᵀ − k2 Pbᵀ)/λ, column j at once; kept only if accept_update() takes it, as in
    // the scalar kernel.
    for_each<0, n>([&](auto j) {
      f4 c = neg_mul_add(k1, lane<j>(pa), col[j.value]);
      if constexpr (TwoRow) c = neg_mul_add(k2, lane<j>(pb), c);
      if constexpr (Forgetting) c = mul(c, splat(this->lambda_inv_));
      col[j.value] = c;
    });
    mirror_upper<n>(col);
    alignas(16) float upper[static_cast<std::size_t>(n)][4];
    for_each<0, n>([&](auto j) { _mm_store_ps(upper[j.value], col[j.value]); });
    alignas(16) float thv[4];
    _mm_store_ps(thv, th);
    const auto at = [](int i) { return static_cast<std::size_t>(i); };
    if (!accept_update<float, NTheta>([&](int i) { return thv[at(i)]; },
                                      [&](int i, int j) { return upper[at(j)][at(i)]; }))
      return false;
    for_each<0, n>([&](auto j) { _mm_store_ps(this->P_col(j), col[j.value]); });
    _mm_store_ps(this->theta_.data(), th);
    residual_ = zhat;
    return true;
  }
};

/// The step of an updater core with Kernel::sse: RcacCore derives from it (an empty base, so the step
/// is the core's own member function).
template <class Core, int NTheta, int NF>
class TwoRowSseStep {
 public:
  /// One RCAC step (docs/algorithm.md §3): z = z_k, phi = φ_k, u_prev = u_{k−1} as applied. Returns
  /// u_k = φ_k θ_k and what the step did.
  template <class Derived>
  StepResult<float> step(float z, const Eigen::MatrixBase<Derived>& phi, float u_prev) noexcept;

 private:
  using Regressor = Eigen::Matrix<float, 1, NTheta>;
  RCAC_ALWAYS_INLINE StepResult<float> restart(const Regressor& phi) noexcept;
};

template <class Core, int NTheta, int NF>
template <class Derived>
StepResult<float> TwoRowSseStep<Core, NTheta, NF>::step(float z, const Eigen::MatrixBase<Derived>& phi_in,
                                                        float u_prev) noexcept {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, NTheta);
  using namespace simd;
  Core& core = static_cast<Core&>(*this);
  auto& k = core.kernel_;
  const Regressor phi = phi_in.transpose().template cast<float>().transpose();
  const UpdaterMode mode = core.mode_;
  if (mode == UpdaterMode::not_configured) return {0.0f, StepStatus::not_configured};
  const f4 b = load<NTheta>(phi.data());
  // The input test first (dispatch() is told the inputs are finite): the flown scalar kernel defers
  // it, but here GCC then copies φ with the VEX register form of vmovq, which the valgrind of the
  // host instruction counts cannot run (docs/benchmarks.md).
  if (any_nan(mul_add(b, zero(), splat(z * 0.0f + u_prev * 0.0f)))) return restart(phi);
  const auto& N = core.config_.filter;
  const float uf = k.u_acc_(0) + N(0) * u_prev;
  const StepStatus status = core.dispatch(
      mode,
      [&](auto two_row, auto forgetting) {
        return k.template update<decltype(two_row)::value, decltype(forgetting)::value>(z, uf, b);
      },
      [] { return false; });
  // The partial sums advanced with φ_k (as the scalar kernel's loops, four lanes at a time).
  for_each<0, NF - 1>([&](auto j) {
    _mm_store_ps(k.acc_col(j.value), mul_add(splat(N(j.value)), b, _mm_load_ps(k.acc_col(j.value + 1))));
  });
  _mm_store_ps(k.acc_col(NF - 1), mul(splat(N(NF - 1)), b));
  k.advance_u(N, u_prev);
  return {sum<NTheta>(mul(b, _mm_load_ps(k.theta_.data()))), status};
}

// A non-finite input: as the scalar kernel's restart (θ and P untouched, histories restarted).
template <class Core, int NTheta, int NF>
StepResult<float> TwoRowSseStep<Core, NTheta, NF>::restart(const Regressor& phi) noexcept {
  Core& core = static_cast<Core&>(*this);
  core.clear_history();
  const float u = phi.dot(core.kernel_.theta().transpose());
  return {all_finite(u) ? u : 0.0f, StepStatus::non_finite_input};
}

}  // namespace rcac::detail
#endif
