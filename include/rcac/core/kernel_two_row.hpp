// The two-row kernel of the updater core (Kernel::scalar): the RCAC recursion of docs/algorithm.md §2
// for one control (l_z = l_u = 1) in closed form, as element-by-element loops for every target.
//
// With a = Φ_f and b = φ_k, S = λR̄⁻¹ + Φ̃PΦ̃ᵀ is 2 × 2 (R_u > 0, the "two-row" form) or 1 × 1 (R_u = 0,
// the "one-row" form) and is inverted in closed form: no general inverse. TwoRowState holds what the
// scalar and the sse kernel (kernel_two_row_sse.hpp) share: θ, P, the target-filter state and the
// step's precomputed constants, and the pieces of the step that do not depend on the arithmetic.
// The updater core (updater_core.hpp) owns everything else.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "rcac/core/definiteness.hpp"
#include "rcac/core/macros.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/core/updater_types.hpp"

namespace rcac::detail {

/// State of a two-row kernel: θ, P, the target-filter state and the step's constants. Packed: the sse
/// kernel's layout (vectors padded to four lanes, 16-byte aligned).
template <class Scalar, int NTheta, int NF, bool Packed>
class TwoRowState {
 public:
  using Config = RcacConfig<Scalar, NTheta, NF>;       ///< the hyperparameters
  using Vector = typename Config::Vector;              ///< θ, lθ × 1
  using Matrix = typename Config::Matrix;              ///< P, lθ × lθ
  using Regressor = Eigen::Matrix<Scalar, 1, NTheta>;  ///< φ_k, 1 × lθ
  using Result = StepResult<Scalar>;                   ///< what a step returns
  using Residual = Scalar;                             ///< ẑ_k of the last update
  using ZArg = Scalar;                                 ///< how step() takes z_k
  using UArg = Scalar;                                 ///< how step() takes u_{k−1}

  /// Precomputes the step's constants from an accepted configuration.
  void configure(const Config& c) noexcept {
    lambda_over_r_[0] = c.lambda / c.rz;
    lambda_over_r_[2] = c.ru > Scalar(0) ? c.lambda / c.ru : Scalar(0);
    lambda_inv_ = Scalar(1) / c.lambda;
  }
  /// θ = theta, P = p (symmetric, positive definite), residual kept.
  void load(const Vector& theta, const Matrix& p) noexcept {
    theta_.template head<NTheta>() = theta;
    P_ = padded(p);
  }
  /// Clears the residual of the last update.
  void clear_residual() noexcept { residual_ = Scalar(0); }
  /// Clears the target-filter state.
  void clear_filter() noexcept {
    phi_acc_.setZero();
    u_acc_.setZero();
  }
  /// θ_k (by value: the sse kernel stores it padded to four lanes).
  Vector theta() const noexcept { return theta_.template head<NTheta>(); }
  /// P_k, exactly symmetric: mirrored from the upper triangle of the stored P (the scalar kernel's step
  /// writes only that triangle, one store per distinct entry).
  Matrix covariance() const noexcept {
    const Matrix upper = P_.template topLeftCorner<NTheta, NTheta>();
    Matrix P = upper;
    P.template triangularView<Eigen::StrictlyLower>() = upper.transpose();
    return P;
  }
  /// ẑ_k(θ_{k−1}) of the last update.
  Scalar residual() const noexcept { return residual_; }

 public:
  // The rest is the kernels' and the step's: public within detail, private to users of the updater
  // (RcacCore holds the state as a private member).
  // Rows of the stored P and filter state: the sse kernel pads lθ to its four lanes with zeros.
  static constexpr int NS = Packed ? 4 : NTheta;
  using Stored = Eigen::Matrix<Scalar, NS, NS>;
  // The sse kernel's aligned loads need 16-byte alignment; the scalar kernel's members keep their own
  // (alignas may not lower a type's alignment: an Eigen member Eigen over-aligns for its own
  // vectorisation, e.g. Matrix<double, 2, 1>, keeps that alignment).
  template <class T>
  static constexpr std::size_t align_for = Packed && alignof(T) < 16 ? 16 : alignof(T);

  // The target filter runs in transposed direct form (docs/algorithm.md §2): instead of a history
  // of past φ and u to be shifted and filtered each step, partial sums of the filtered signals.
  //   phi_acc_.col(j) = Σ_{i=j+1..nf} N_i φ_{k+j+1−i}ᵀ  (column 0 is Φ_fᵀ of the next step)
  //   u_acc_(j)       = Σ_{i=j+2..nf} N_i u_{k+j+1−i}   (entry 0 completes u_f of the next step)
  using PhiAcc = Eigen::Matrix<Scalar, NS, NF>;
  using UAcc = Eigen::Matrix<Scalar, NF, 1>;  // the last entry stays 0

  static Stored padded(const Matrix& m) noexcept {
    Stored s = Stored::Zero();
    s.template topLeftCorner<NTheta, NTheta>() = m;
    return s;
  }
  // Column j of the stored P and of the filter state (contiguous: Eigen is column-major).
  Scalar* P_col(int j) noexcept { return P_.data() + NS * j; }
  Scalar* acc_col(int j) noexcept { return phi_acc_.data() + NS * j; }

  // u_acc_(NF − 1) is always 0: the last partial sums are the newest terms alone.
  RCAC_ALWAYS_INLINE void advance_u(const typename Config::Filter& N, Scalar u_prev) noexcept {
    RCAC_UNROLL
    for (int j = 0; j + 1 < NF; ++j)
      u_acc_(j) = j + 2 < NF ? u_acc_(j + 1) + N(j + 1) * u_prev : N(j + 1) * u_prev;
  }

  alignas(align_for<Eigen::Matrix<Scalar, NS, 1>>) Eigen::Matrix<Scalar, NS, 1> theta_ =
      Eigen::Matrix<Scalar, NS, 1>::Zero();
  // scalar kernel: the upper triangle is authoritative (the step writes only that); sse kernel: the
  // whole matrix, its lower triangle mirrored from the upper after every update.
  alignas(align_for<Stored>) Stored P_ = padded(Matrix::Identity());
  alignas(align_for<PhiAcc>) PhiAcc phi_acc_ = PhiAcc::Zero();
  UAcc u_acc_ = UAcc::Zero();
  Scalar residual_ = Scalar(0);
  // (λ/R_z, 0, λ/R_u, 0): the diagonal of λR̄⁻¹ in S (λ/R_u only in the two-row form), laid out
  // to be added to the sse kernel's lane sums in one instruction.
  alignas(align_for<Scalar>) Scalar lambda_over_r_[4] = {Scalar(1), Scalar(0), Scalar(0), Scalar(0)};
  Scalar lambda_inv_ = Scalar(1);  // 1 / λ
};

template <class Core, class Scalar, int NTheta, int NF>
class TwoRowStep;

/// Kernel::scalar: the two-row recursion in element-by-element loops (every target): the state and
/// the update; TwoRowStep is the step around it.
template <class Scalar, int NTheta, int NF>
class TwoRowKernel : public TwoRowState<Scalar, NTheta, NF, false> {
  using Base = TwoRowState<Scalar, NTheta, NF, false>;

 public:
  using Base::lambda_inv_;
  using Base::lambda_over_r_;
  using Base::P_;
  using Base::phi_acc_;
  using Base::residual_;
  using Base::theta_;
  using typename Base::Config;
  using typename Base::Matrix;
  using typename Base::Regressor;
  using typename Base::Result;
  using typename Base::Vector;
  /// The step of an updater core with this kernel (CRTP base of RcacCore).
  template <class Core>
  using Step = TwoRowStep<Core, Scalar, NTheta, NF>;

  // The recursion (docs/algorithm.md §2). With a = Φ_f and b = φ_k, P a and P b are the only O(n²)
  // products; the 2×2 S = λR̄⁻¹ + Φ̃PΦ̃ᵀ is inverted in closed form, the gain K = PΦ̃ᵀS⁻¹ has two
  // columns k1, k2, and
  //     θ_k = θ_{k−1} − k1 ẑ_k(θ_{k−1}) − k2 (b θ_{k−1}),      P_k = (P − k1 (Pa)ᵀ − k2 (Pb)ᵀ) / λ,
  // of which only the upper triangle is computed and stored (covariance() mirrors it), so P is exactly
  // symmetric.
  // Written as scalar loops over fixed trip counts rather than Eigen expressions: at these sizes
  // (lθ ≤ 12) Eigen's partial packets cost more in shuffles than they save, and plain loops let the
  // compiler keep everything in registers on a Cortex-M (kernel_two_row_sse.hpp is the hand-packed
  // form for x86-64; docs/benchmarks.md). P is symmetric, so only its upper triangle is read, once,
  // into locals; sums start from their first term.
  template <bool TwoRow, bool Forgetting>
  RCAC_ALWAYS_INLINE bool update(Scalar z, Scalar uf, const Regressor& b) noexcept {
    constexpr int n = NTheta;
    Matrix P;  // indexed element by element: no vector expressions
    Vector a, t, Pa, Pb, k1, k2, th;
    RCAC_UNROLL
    for (int i = 0; i < n; ++i) {
      a(i) = phi_acc_(i, 0);  // Φ_f = Σ N_i φ_{k−i}
      t(i) = theta_(i);
      RCAC_UNROLL
      for (int j = i; j < n; ++j) P(i, j) = P(j, i) = P_(i, j);
    }
    Scalar zhat = z - uf, saa = lambda_over_r_[0];
    RCAC_UNROLL
    for (int i = 0; i < n; ++i) {
      Scalar pa = P(i, 0) * a(0);
      RCAC_UNROLL
      for (int j = 1; j < n; ++j) pa += P(i, j) * a(j);
      Pa(i) = pa;
      saa += a(i) * pa;
      zhat += a(i) * t(i);  // ẑ_k(θ_{k−1}) = z + Φ_f θ − u_f
    }
    if (TwoRow) {
      Scalar sab = b(0) * Pa(0), sbb = lambda_over_r_[2], eb = b(0) * t(0);
      RCAC_UNROLL
      for (int i = 0; i < n; ++i) {
        Scalar pb = P(i, 0) * b(0);
        RCAC_UNROLL
        for (int j = 1; j < n; ++j) pb += P(i, j) * b(j);
        Pb(i) = pb;
        if (i > 0) sab += b(i) * Pa(i);
        sbb += b(i) * pb;
        if (i > 0) eb += b(i) * t(i);
      }
      const Scalar det = saa * sbb - sab * sab;
      if (!(det > Scalar(0))) return false;  // also rejects NaN
      const Scalar inv_det = Scalar(1) / det;
      const Scalar c_aa = saa * inv_det, c_ab = sab * inv_det, c_bb = sbb * inv_det;
      RCAC_UNROLL
      for (int i = 0; i < n; ++i) {
        k1(i) = c_bb * Pa(i) - c_ab * Pb(i);
        k2(i) = c_aa * Pb(i) - c_ab * Pa(i);
        th(i) = t(i) - k1(i) * zhat - k2(i) * eb;
      }
    } else {
      if (!(saa > Scalar(0))) return false;
      const Scalar inv = Scalar(1) / saa;
      RCAC_UNROLL
      for (int i = 0; i < n; ++i) {
        k1(i) = Pa(i) * inv;
        k2(i) = Pb(i) = Scalar(0);
        th(i) = t(i) - k1(i) * zhat;
      }
    }
    // The new upper triangle into locals, then the acceptance test (accept_update(): θ and P's
    // diagonal finite, P positive definite), and only then the write: a refused step leaves θ and P
    // bit for bit as they were.
    Matrix Pn;  // upper triangle only
    RCAC_UNROLL
    for (int j = 0; j < n; ++j) {
      RCAC_UNROLL
      for (int i = 0; i <= j; ++i) {
        Scalar v = TwoRow ? P(i, j) - k1(i) * Pa(j) - k2(i) * Pb(j) : P(i, j) - k1(i) * Pa(j);
        if (Forgetting) v *= lambda_inv_;
        Pn(i, j) = v;
      }
    }
    if (!accept_update<Scalar, NTheta>(th, [&](int i, int j) { return Pn(i, j); })) return false;
    RCAC_UNROLL
    for (int j = 0; j < n; ++j) {
      RCAC_UNROLL
      for (int i = 0; i <= j; ++i) P_(i, j) = Pn(i, j);  // the upper triangle only: covariance() mirrors it
      theta_(j) = th(j);
    }
    residual_ = zhat;
    return true;
  }
};

/// The step of an updater core with Kernel::scalar: RcacCore derives from it (an empty base, so the
/// step is the core's own member function and reads its state at fixed offsets, as if written in it).
template <class Core, class Scalar, int NTheta, int NF>
class TwoRowStep {
 public:
  /// One RCAC step (docs/algorithm.md §3): z = z_k (performance variable, possibly deadzoned),
  /// phi = φ_k, u_prev = u_{k−1}, the control that was actually applied at the previous step (after
  /// saturation). Returns u_k = φ_k θ_k and what the step did.
  template <class Derived>
  StepResult<Scalar> step(Scalar z, const Eigen::MatrixBase<Derived>& phi, Scalar u_prev) noexcept;

 private:
  using Regressor = Eigen::Matrix<Scalar, 1, NTheta>;
  RCAC_ALWAYS_INLINE StepResult<Scalar> restart(const Regressor& phi) noexcept;
};

template <class Core, class Scalar, int NTheta, int NF>
template <class Derived>
StepResult<Scalar> TwoRowStep<Core, Scalar, NTheta, NF>::step(Scalar z,
                                                              const Eigen::MatrixBase<Derived>& phi_in,
                                                              Scalar u_prev) noexcept {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, NTheta);
  Core& core = static_cast<Core&>(*this);
  const Regressor phi = phi_in.transpose().template cast<Scalar>().transpose();
  const UpdaterMode mode = core.mode_;
  if (mode == UpdaterMode::not_configured) return {Scalar(0), StepStatus::not_configured};

  // One test for every input: x·0 is 0 for finite x and NaN otherwise. dispatch() makes it only
  // where it is needed (in the flown mode, when the update has refused the step).
  const auto probe_zu = [&] { return z * Scalar(0) + u_prev * Scalar(0); };
  // The filtered regressor and control of this step, Φ_f = Σ N_i φ_{k−i} and u_f = Σ N_i u_{k−i},
  // then the partial sums advanced with φ_k and u_{k−1}.
  const auto& N = core.config_.filter;
  const Scalar uf = core.kernel_.u_acc_(0) + N(0) * u_prev;
  const StepStatus status = core.dispatch(
      mode,
      [&](auto two_row, auto forgetting) {
        return core.kernel_.template update<decltype(two_row)::value, decltype(forgetting)::value>(z, uf,
                                                                                                   phi);
      },
      [&] {
        Scalar probe = probe_zu();
        RCAC_UNROLL
        for (int i = 0; i < NTheta; ++i) probe += phi(i) * Scalar(0);
        return std::isnan(probe);
      });
  if (status == StepStatus::non_finite_input) return restart(phi);
  auto& acc = core.kernel_.phi_acc_;
  RCAC_UNROLL
  for (int j = 0; j + 1 < NF; ++j) {
    RCAC_UNROLL
    for (int i = 0; i < NTheta; ++i) acc(i, j) = acc(i, j + 1) + N(j) * phi(i);
  }
  RCAC_UNROLL
  for (int i = 0; i < NTheta; ++i) acc(i, NF - 1) = N(NF - 1) * phi(i);
  core.kernel_.advance_u(N, u_prev);

  const auto& theta = core.kernel_.theta_;
  Scalar u = phi(0) * theta(0);
  RCAC_UNROLL
  for (int i = 1; i < NTheta; ++i) u += phi(i) * theta(i);
  return {u, status};
}

// A non-finite input: nothing non-finite may reach θ or P, and no later update may pair samples
// across the gap, so the histories restart (the next update waits for a fresh warm-up); θ and P are
// untouched.
template <class Core, class Scalar, int NTheta, int NF>
StepResult<Scalar> TwoRowStep<Core, Scalar, NTheta, NF>::restart(const Regressor& phi) noexcept {
  Core& core = static_cast<Core&>(*this);
  core.clear_history();
  const Scalar u = phi.dot(core.kernel_.theta().transpose());
  return {all_finite(u) ? u : Scalar(0), StepStatus::non_finite_input};
}

}  // namespace rcac::detail
