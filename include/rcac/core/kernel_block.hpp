// The block kernel of the updater core (Kernel::block): the RCAC recursion for l_z performance
// variables z_k ∈ R^{l_z} and l_u coupled controls u_k = Φ_k θ_k (Φ_k ∈ R^{l_u×lθ}), docs/algorithm.md
// §8. Each step minimises, exactly, the retrospective cost
//
//     J_k(θ) = Σ_j λ^{k−j} [ ẑ_jᵀ R_z ẑ_j + (Φ_j θ)ᵀ R_u (Φ_j θ) ] + λ^m (θ − θ₀)ᵀ P₀⁻¹ (θ − θ₀),
//     ẑ_j(θ) = z_j + Σ_i N_i (Φ_{j−i} θ − u_{j−i}),        N_i ∈ R^{l_z×l_u},
//
// over the steps that updated (m of them). R_z is symmetric positive definite, R_u symmetric positive
// semi-definite (zero or singular included). With R̄ = blkdiag(R_z, R_u) = WᵀW (W from Cholesky
// factorisations computed at configure) and Ψ = W [Φ_f; Φ_k], the step is
//
//     S = λI + Ψ P Ψᵀ = L D Lᵀ      (r × r, r = l_z + l_u, or l_z when R_u = 0; SPD for any R_u ⪰ 0)
//     G = P Ψᵀ L⁻ᵀ,   θ_k = θ − G D⁻¹ L⁻¹ W ε,   P_k = (P − G D⁻¹ Gᵀ) / λ,
//
// ε = [ẑ_k(θ); Φ_k θ]. The only inverse is the LDLᵀ factorisation of S: r divisions, no square root on
// the per-step path. For l_z = l_u = 1 it computes what the two-row kernel computes, to rounding
// (tests/test_mimo_updater.cpp). The updater core (updater_core.hpp) owns everything but θ, P, the
// filter state and the factors.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>

#include "rcac/core/definiteness.hpp"
#include "rcac/core/macros.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/core/updater_types.hpp"

namespace rcac::detail {

template <class Core, class Scalar, int LZ, int LU, int LTheta, int NF>
class BlockStep;

/// Kernel::block: θ, P, the weighted target-filter state and the factors of R_z and R_u, and the step.
template <class Scalar, int LZ, int LU, int LTheta, int NF>
class BlockKernel {
 public:
  /// The step of an updater core with this kernel (CRTP base of RcacCore).
  template <class Core>
  using Step = BlockStep<Core, Scalar, LZ, LU, LTheta, NF>;
  using Config = MimoRcacConfig<Scalar, LZ, LU, LTheta, NF>;  ///< the hyperparameters
  using Vector = typename Config::Vector;                     ///< θ, lθ × 1
  using Matrix = typename Config::Matrix;                     ///< P, lθ × lθ
  using Regressor = Eigen::Matrix<Scalar, LU, LTheta>;        ///< Φ_k, l_u × lθ
  using ZVector = Eigen::Matrix<Scalar, LZ, 1>;               ///< z_k
  using UVector = Eigen::Matrix<Scalar, LU, 1>;               ///< u_k
  using Result = MimoStepResult<Scalar, LU>;                  ///< what a step returns
  using Residual = ZVector;                                   ///< ẑ_k of the last update
  using ZArg = const ZVector&;                                ///< how step() takes z_k
  using UArg = const UVector&;                                ///< how step() takes u_{k−1}

  /// Precomputes the factors W_z, W_u and the weighted taps W_z N_i from an accepted configuration
  /// (configure() has checked that R_z is positive definite and R_u semi-definite).
  void configure(const Config& c) noexcept {
    (void)gram_factor<Scalar, LZ>(c.rz, false, wz_);
    control_rows_ = gram_factor<Scalar, LU>(c.ru, true, wu_) > 0;
    for (int t = 0; t < NF; ++t)
      for (int i = 0; i < LZ; ++i)
        for (int j = 0; j < LU; ++j) {
          Scalar v = Scalar(0);
          for (int l = 0; l < LZ; ++l) v += wz_(i, l) * c.filter(l, t * LU + j);
          taps_[t][i][j] = v;
        }
    lambda_ = c.lambda;
    lambda_inv_ = Scalar(1) / c.lambda;
  }
  /// True when rank(R_u) > 0: S has the l_u control rows.
  bool control_rows() const noexcept { return control_rows_; }
  /// θ = theta, P = p (symmetric, positive definite), residual kept.
  void load(const Vector& theta, const Matrix& p) noexcept {
    theta_ = theta;
    P_ = p;
  }
  /// Clears the residual of the last update.
  void clear_residual() noexcept {
    for (Scalar& e : ez_last_) e = Scalar(0);
  }
  /// Clears the target-filter state.
  void clear_filter() noexcept {
    for (auto& a : acc_)
      for (auto& row : a)
        for (Scalar& v : row) v = Scalar(0);
    for (auto& a : uacc_)
      for (Scalar& v : a) v = Scalar(0);
  }
  /// θ_k.
  Vector theta() const noexcept { return theta_; }
  /// P_k, exactly symmetric: mirrored from the upper triangle of the stored P (the step writes only
  /// that triangle).
  Matrix covariance() const noexcept {
    Matrix P = P_;
    P.template triangularView<Eigen::StrictlyLower>() = P_.transpose();
    return P;
  }
  /// ẑ_k(θ_{k−1}) of the last update (recovered from W_z ẑ by a triangular solve).
  ZVector residual() const noexcept {
    ZVector z;  // W_z z = e_z, W_z upper triangular: back substitution
    for (int i = LZ - 1; i >= 0; --i) {
      Scalar v = ez_last_[i];
      for (int l = i + 1; l < LZ; ++l) v -= wz_(i, l) * z(l);
      z(i) = v / wz_(i, i);
    }
    return z;
  }

  /// One step (docs/algorithm.md §3 and §8) of the updater `core` (RcacCore): z = z_k, phi = Φ_k,
  /// u_prev = u_{k−1} as applied. The inputs are tested first (in every mode: the block update is not
  /// the flown one), then the core's mode says what the step does.
  template <class Core, class Derived>
  RCAC_ALWAYS_INLINE Result step(Core& core, const ZVector& z, const Eigen::MatrixBase<Derived>& phi_in,
                                 const UVector& u_prev) noexcept {
    static_assert(Derived::RowsAtCompileTime == LU && Derived::ColsAtCompileTime == LTheta,
                  "the regressor must be l_u x ltheta");
    const Regressor phi = phi_in.template cast<Scalar>();
    const UpdaterMode mode = core.mode_;
    if (mode == UpdaterMode::not_configured) return {UVector::Zero(), StepStatus::not_configured};
    {
      // One test for every input: x·0 is 0 for finite x and NaN otherwise.
      Scalar probe = Scalar(0);
      RCAC_UNROLL
      for (int i = 0; i < LZ; ++i) probe += z(i) * Scalar(0);
      RCAC_UNROLL
      for (int i = 0; i < LU; ++i) {
        probe += u_prev(i) * Scalar(0);
        RCAC_UNROLL
        for (int j = 0; j < LTheta; ++j) probe += phi(i, j) * Scalar(0);
      }
      if (std::isnan(probe)) {
        core.clear_history();
        return restart(phi);
      }
    }
    // e_z = W_z ẑ_k(θ_{k−1}) = W_z z + Ψ_z θ − W_z u_f, with Ψ_z = acc_[0] and W_z u_f completed
    // from uacc_[0] by the newest tap and u_{k−1} (used only by an updating step).
    Scalar ez[dim(LZ)];
    const StepStatus status = core.dispatch(
        mode,
        [&](auto all_rows, auto forgetting) {
          RCAC_UNROLL
          for (int i = 0; i < LZ; ++i) {
            Scalar v = Scalar(0);
            RCAC_UNROLL
            for (int l = i; l < LZ; ++l) v += wz_(i, l) * z(l);  // W_z is upper triangular
            Scalar uf = uacc_[0][i];
            RCAC_UNROLL
            for (int j = 0; j < LU; ++j) uf += taps_[0][i][j] * u_prev(j);
            RCAC_UNROLL
            for (int j = 0; j < LTheta; ++j) v += acc_[0][i][j] * theta_(j);
            ez[i] = v - uf;
          }
          return this->template update<decltype(all_rows)::value, decltype(forgetting)::value>(ez, phi);
        },
        [] { return false; });

    // Advance the filter state with Φ_k and u_{k−1}: acc_[j] = acc_[j+1] + N'_{j+1} Φ_k.
    RCAC_UNROLL
    for (int t = 0; t < NF; ++t) {
      RCAC_UNROLL
      for (int i = 0; i < LZ; ++i) {
        RCAC_UNROLL
        for (int j = 0; j < LTheta; ++j) {
          Scalar v = t + 1 < NF ? acc_[t + 1][i][j] : Scalar(0);
          RCAC_UNROLL
          for (int l = 0; l < LU; ++l) v += taps_[t][i][l] * phi(l, j);
          acc_[t][i][j] = v;
        }
        if (t + 1 < NF) {
          Scalar w = t + 2 < NF ? uacc_[t + 1][i] : Scalar(0);
          RCAC_UNROLL
          for (int l = 0; l < LU; ++l) w += taps_[t + 1][i][l] * u_prev(l);
          uacc_[t][i] = w;
        }
      }
    }

    Result r{UVector::Zero(), status};
    RCAC_UNROLL
    for (int i = 0; i < LU; ++i) {
      Scalar u = Scalar(0);
      RCAC_UNROLL
      for (int j = 0; j < LTheta; ++j) u += phi(i, j) * theta_(j);
      r.u(i) = u;
    }
    return r;
  }

 private:
  // A non-finite input: θ, P untouched (the core has restarted the histories); each control whose
  // row of Φ_k θ is finite is returned, the others are 0.
  Result restart(const Regressor& phi) const noexcept {
    Result r{UVector::Zero(), StepStatus::non_finite_input};
    for (int i = 0; i < LU; ++i) {
      Scalar u = Scalar(0);
      for (int j = 0; j < LTheta; ++j) u += phi(i, j) * theta_(j);
      r.u(i) = all_finite(u) ? u : Scalar(0);
    }
    return r;
  }

  // The block update. Rows of Ψ: the l_z rows Ψ_z = acc_[0], then (AllRows) the l_u rows
  // Ψ_u = W_u Φ_k. M = PΨᵀ, S = λI + ΨM = LDLᵀ (unit lower L), G = M L⁻ᵀ, y = D⁻¹ L⁻¹ e with
  // e = [e_z; Ψ_u θ], θ_k = θ − G y, P_k = (P − G D⁻¹ Gᵀ)/λ. P is read and written as its upper
  // triangle, so it stays exactly symmetric; the new θ and P are tested by the step's acceptance test
  // (accept_update(), as in every kernel) before anything is written.
  template <bool AllRows, bool Forgetting>
  RCAC_ALWAYS_INLINE bool update(const Scalar* ez, const Regressor& phi) noexcept {
    constexpr int n = LTheta;
    constexpr int r = AllRows ? LZ + LU : LZ;
    Scalar psi[dim(r)][dim(n)];
    Scalar e[dim(r)];
    RCAC_UNROLL
    for (int i = 0; i < LZ; ++i) {
      e[i] = ez[i];
      RCAC_UNROLL
      for (int j = 0; j < n; ++j) psi[i][j] = acc_[0][i][j];
    }
    if constexpr (AllRows) {
      RCAC_UNROLL
      for (int i = 0; i < LU; ++i) {
        Scalar eu = Scalar(0);
        RCAC_UNROLL
        for (int j = 0; j < n; ++j) {
          Scalar v = Scalar(0);
          RCAC_UNROLL
          for (int l = 0; l < LU; ++l) v += wu_(i, l) * phi(l, j);
          psi[LZ + i][j] = v;
          eu += v * theta_(j);
        }
        e[LZ + i] = eu;
      }
    }
    // M = P Ψᵀ (n × r), from the upper triangle of P.
    Scalar M[dim(n)][dim(r)];
    RCAC_UNROLL
    for (int i = 0; i < n; ++i) {
      RCAC_UNROLL
      for (int c = 0; c < r; ++c) {
        Scalar v = Scalar(0);
        RCAC_UNROLL
        for (int j = 0; j < n; ++j) v += (i <= j ? P_(i, j) : P_(j, i)) * psi[c][j];
        M[i][c] = v;
      }
    }
    // S = λI + Ψ M (lower triangle), factorised in place S = L D Lᵀ.
    Scalar S[dim(r)][dim(r)];
    RCAC_UNROLL
    for (int a = 0; a < r; ++a) {
      RCAC_UNROLL
      for (int b = 0; b <= a; ++b) {
        Scalar v = a == b ? lambda_ : Scalar(0);
        RCAC_UNROLL
        for (int j = 0; j < n; ++j) v += psi[a][j] * M[j][b];
        S[a][b] = v;
      }
    }
    Scalar dinv[dim(r)];
    RCAC_UNROLL
    for (int j = 0; j < r; ++j) {
      Scalar d = S[j][j];
      RCAC_UNROLL
      for (int k = 0; k < j; ++k) d -= S[j][k] * S[j][k] * S[k][k];  // S[j][k] holds L_jk, S[k][k] D_k
      if (!(d > Scalar(0))) return false;                            // also rejects NaN
      S[j][j] = d;
      dinv[j] = Scalar(1) / d;
      RCAC_UNROLL
      for (int i = j + 1; i < r; ++i) {
        Scalar v = S[i][j];
        RCAC_UNROLL
        for (int k = 0; k < j; ++k) v -= S[i][k] * S[j][k] * S[k][k];
        S[i][j] = v * dinv[j];
      }
    }
    // G = M L⁻ᵀ, column by column: G_j = M_j − Σ_{c<j} L_jc G_c (in place in M). y = D⁻¹ L⁻¹ e.
    Scalar y[dim(r)];
    RCAC_UNROLL
    for (int j = 0; j < r; ++j) {
      Scalar v = e[j];
      RCAC_UNROLL
      for (int c = 0; c < j; ++c) v -= S[j][c] * y[c];
      y[j] = v;
      RCAC_UNROLL
      for (int i = 0; i < n; ++i) {
        Scalar g = M[i][j];
        RCAC_UNROLL
        for (int c = 0; c < j; ++c) g -= S[j][c] * M[i][c];
        M[i][j] = g;
      }
    }
    RCAC_UNROLL
    for (int j = 0; j < r; ++j) y[j] *= dinv[j];
    // H = G D⁻¹; θ_k = θ − G y; the new upper triangle of P into locals, tested, then written.
    Scalar H[dim(n)][dim(r)];
    Vector th;
    RCAC_UNROLL
    for (int i = 0; i < n; ++i) {
      Scalar t = theta_(i);
      RCAC_UNROLL
      for (int c = 0; c < r; ++c) {
        H[i][c] = M[i][c] * dinv[c];
        t -= M[i][c] * y[c];
      }
      th(i) = t;
    }
    Matrix Pn;  // upper triangle only
    RCAC_UNROLL
    for (int j = 0; j < n; ++j) {
      RCAC_UNROLL
      for (int i = 0; i <= j; ++i) {
        Scalar v = P_(i, j);
        RCAC_UNROLL
        for (int c = 0; c < r; ++c) v -= H[i][c] * M[j][c];
        if (Forgetting) v *= lambda_inv_;
        Pn(i, j) = v;
      }
    }
    if (!accept_update<Scalar, LTheta>(th, [&](int i, int j) { return Pn(i, j); })) return false;
    RCAC_UNROLL
    for (int j = 0; j < n; ++j) {
      RCAC_UNROLL
      for (int i = 0; i <= j; ++i) P_(i, j) = Pn(i, j);
    }
    theta_ = th;
    for (int i = 0; i < LZ; ++i) ez_last_[i] = ez[i];
    return true;
  }

  using ZMatrix = Eigen::Matrix<Scalar, LZ, LZ>;
  using UMatrix = Eigen::Matrix<Scalar, LU, LU>;

  Vector theta_ = Vector::Zero();
  Matrix P_ = Matrix::Identity();  // the upper triangle is authoritative
  // W_z (upper triangular, W_zᵀW_z = R_z) and W_u (W_uᵀW_u = R_u; rows beyond rank(R_u) zero).
  ZMatrix wz_ = ZMatrix::Identity();
  UMatrix wu_ = UMatrix::Zero();
  // The filter with W_z folded in, taps N'_i = W_z N_i, and its transposed-direct-form state
  // (as in the two-row kernel): acc_[j] = Σ_{i=j+1..nf} N'_i Φ_{k+j+1−i} (acc_[0] is the next step's
  // Ψ_z = W_z Φ_f), uacc_[j] = Σ_{i=j+2..nf} N'_i u_{k+j+1−i} (uacc_[0] completes W_z u_f; the last
  // stays 0).
  Scalar taps_[dim(NF)][dim(LZ)][dim(LU)] = {};
  Scalar acc_[dim(NF)][dim(LZ)][dim(LTheta)] = {};
  Scalar uacc_[dim(NF)][dim(LZ)] = {};
  Scalar ez_last_[dim(LZ)] = {};  // W_z ẑ of the last update
  Scalar lambda_ = Scalar(1);
  Scalar lambda_inv_ = Scalar(1);
  bool control_rows_ = false;  // rank(R_u) > 0
};

/// The step of an updater core with Kernel::block: RcacCore derives from it (an empty base).
template <class Core, class Scalar, int LZ, int LU, int LTheta, int NF>
class BlockStep {
 public:
  /// One RCAC step (docs/algorithm.md §3 and §8): z = z_k ∈ R^{l_z}, phi = Φ_k (l_u × lθ), u_prev =
  /// u_{k−1} ∈ R^{l_u} as applied. Returns u_k = Φ_k θ_k and what the step did.
  template <class Derived>
  MimoStepResult<Scalar, LU> step(const Eigen::Matrix<Scalar, LZ, 1>& z,
                                  const Eigen::MatrixBase<Derived>& phi,
                                  const Eigen::Matrix<Scalar, LU, 1>& u_prev) noexcept;
};

template <class Core, class Scalar, int LZ, int LU, int LTheta, int NF>
template <class Derived>
MimoStepResult<Scalar, LU> BlockStep<Core, Scalar, LZ, LU, LTheta, NF>::step(
    const Eigen::Matrix<Scalar, LZ, 1>& z, const Eigen::MatrixBase<Derived>& phi,
    const Eigen::Matrix<Scalar, LU, 1>& u_prev) noexcept {
  Core& core = static_cast<Core&>(*this);
  return core.kernel_.step(core, z, phi, u_prev);
}

}  // namespace rcac::detail
