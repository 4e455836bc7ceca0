// rcac-replay's updater for sizes the library is not instantiated at: the block recursion of
// rcac::MimoRcac (include/rcac/core/kernel_block.hpp, docs/algorithm.md §8) with Eigen dynamic-size
// matrices, so that any l_z, l_u, lθ and n_f chosen at run time can be replayed offline.
//
// It is a transcription of the fixed-size block kernel and of the core around it
// (updater_core.hpp), operation for operation in the same order, so that at a size the library is
// built for both give the same θ to rounding (tests/replay/test_replay_mimo.cpp checks ≤ 1e-12
// relative in double):
//   configure()  the core's validation (the same ranges, parameter names and messages), the
//                factors W_z (Cholesky of R_z) and W_u (pivoted, rank-revealing Cholesky of R_u),
//                the weighted taps W_z N_i;
//   step()       every input tested first (a non-finite one restarts the filter history and the
//                warm-up and leaves θ and P bit for bit as they were: non_finite_input), then the
//                mode (warm-up, then the update with or without the control rows and forgetting);
//                the update is kept only if θ_k and diag P_k are finite and P_k passes the step's
//                positive-definiteness test (the root-free Cholesky of definiteness.hpp), else
//                numerical_guard and nothing is written.
// It allocates (its state and work space at configure(), the returned u each step), and is for the
// offline tool only: flight code uses the fixed-size updaters. At the compiled sizes the tool keeps
// using MimoRcac (the fast path); this class serves every other size.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "rcac/rcac.hpp"

namespace rcac_replay {

template <class Scalar>
class DynamicRcac {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  /// The hyperparameters of MimoRcacConfig, sized at run time: p0 n × n, theta0 n, rz l_z × l_z,
  /// ru l_u × l_u, taps N_1 … N_nf each l_z × l_u.
  struct Config {
    int lz = 1, lu = 1, n = 1;
    Matrix p0, rz, ru;
    Vector theta0;
    Scalar lambda = Scalar(1);
    std::vector<Matrix> taps;
    int warmup = 0;
  };
  struct Result {
    Vector u;
    rcac::StepStatus status;
  };

  /// Validates and applies `c` as RcacCore::configure() does (same order of checks, same parameter
  /// names and messages, so the tool maps them to the same flags).
  rcac::ConfigError configure(const Config& c) {
    using rcac::ErrorCode;
    using rcac::config_error;
    const Scalar hi = rcac::config_bound<Scalar>(), lo = Scalar(1) / hi;
    const auto finite = [](const auto& m) { return rcac::all_finite(m); };
    const auto in_range = [&](const Matrix& m) {
      for (Eigen::Index j = 0; j < m.cols(); ++j)
        for (Eigen::Index i = 0; i < m.rows(); ++i) {
          const Scalar a = std::abs(m(i, j));
          if (a > hi || (a > Scalar(0) && a < lo)) return false;
        }
      return true;
    };
    bool taps_finite = true, taps_nonzero = false, taps_in_range = true;
    for (const Matrix& t : c.taps) {
      taps_finite = taps_finite && finite(t);
      taps_nonzero = taps_nonzero || t.cwiseAbs().maxCoeff() > Scalar(0);
      taps_in_range = taps_in_range && in_range(t);
    }
    if (!finite(c.p0)) return config_error(ErrorCode::non_finite, "p0", "P0 has a non-finite entry");
    if (!finite(c.theta0)) return config_error(ErrorCode::non_finite, "theta0", "theta0 has a non-finite entry");
    if (!finite(c.rz)) return config_error(ErrorCode::non_finite, "rz", "R_z must be finite");
    if (!finite(c.ru)) return config_error(ErrorCode::non_finite, "ru", "R_u must be finite");
    if (!rcac::all_finite(c.lambda)) return config_error(ErrorCode::non_finite, "lambda", "lambda must be finite");
    if (!taps_finite) return config_error(ErrorCode::non_finite, "filter", "the target filter has a non-finite N_i");
    if (!in_range(c.rz))
      return config_error(ErrorCode::out_of_range, "rz",
                          "each nonzero entry of R_z must be in range (float: 5.4e-20 to 1.8e19, double: "
                          "7.5e-155 to 1.3e154)");
    if (!in_range(c.ru))
      return config_error(ErrorCode::out_of_range, "ru",
                          "each nonzero entry of R_u must be in range (float: 5.4e-20 to 1.8e19, double: "
                          "7.5e-155 to 1.3e154)");
    if (!(c.lambda >= Scalar(0.5)) || c.lambda > Scalar(1))
      return config_error(ErrorCode::out_of_range, "lambda", "lambda must lie in [0.5, 1]");
    if (!taps_nonzero) return config_error(ErrorCode::all_zero, "filter", "all N_i of the target filter are zero");
    if (!taps_in_range)
      return config_error(ErrorCode::out_of_range, "filter",
                          "each nonzero entry of N_i must be in range (float: 5.4e-20 to 1.8e19, double: "
                          "7.5e-155 to 1.3e154)");
    if (!(c.theta0.cwiseAbs().maxCoeff() <= hi))
      return config_error(ErrorCode::out_of_range, "theta0",
                          "theta0 entries must not exceed 1.8e19 (float) / 1.3e154 (double) in magnitude");
    if (!(c.p0.cwiseAbs().maxCoeff() <= hi))
      return config_error(ErrorCode::out_of_range, "p0",
                          "P0 entries must not exceed 1.8e19 (float) / 1.3e154 (double) in magnitude");
    if (c.warmup < 0) return config_error(ErrorCode::negative, "warmup", "warmup must be >= 0");
    Matrix wz, wu;
    if (!symmetric(c.rz))
      return config_error(ErrorCode::not_positive_definite, "rz", "R_z must be symmetric (to rounding)");
    if (gram_factor(c.rz, false, wz) < 0)
      return config_error(ErrorCode::not_positive_definite, "rz", "R_z must be positive definite");
    if (!symmetric(c.ru))
      return config_error(ErrorCode::not_positive_definite, "ru", "R_u must be symmetric (to rounding)");
    const int rank_u = gram_factor(c.ru, true, wu);
    if (rank_u < 0)
      return config_error(ErrorCode::not_positive_definite, "ru", "R_u must be positive semi-definite");
    if (!symmetric(c.p0)) return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be symmetric");
    const Matrix p0 = Scalar(0.5) * c.p0 + Scalar(0.5) * c.p0.transpose();
    if (!positive_definite_upper(p0)) return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be positive definite");

    lz_ = c.lz;
    lu_ = c.lu;
    n_ = c.n;
    nf_ = static_cast<int>(c.taps.size());
    wz_ = wz;
    wu_ = wu;
    control_rows_ = rank_u > 0;
    // The taps with W_z folded in, N'_i = W_z N_i, summed in the kernel's order.
    taps_.assign(static_cast<std::size_t>(nf_), Matrix::Zero(lz_, lu_));
    for (int t = 0; t < nf_; ++t)
      for (int i = 0; i < lz_; ++i)
        for (int j = 0; j < lu_; ++j) {
          Scalar v = Scalar(0);
          for (int l = 0; l < lz_; ++l) v += wz_(i, l) * c.taps[static_cast<std::size_t>(t)](l, j);
          taps_[static_cast<std::size_t>(t)](i, j) = v;
        }
    lambda_ = c.lambda;
    lambda_inv_ = Scalar(1) / c.lambda;
    warmup_ = c.warmup;
    forgetting_ = c.lambda < Scalar(1);
    theta0_ = c.theta0;
    p0_ = p0;
    acc_.assign(static_cast<std::size_t>(nf_), Matrix::Zero(lz_, n_));
    uacc_.assign(static_cast<std::size_t>(nf_), Vector::Zero(lz_));
    const int r = lz_ + lu_;
    psi_.setZero(r, n_);
    e_.setZero(r);
    M_.setZero(n_, r);
    S_.setZero(r, r);
    dinv_.setZero(r);
    y_.setZero(r);
    H_.setZero(n_, r);
    th_.setZero(n_);
    Pn_.setZero(n_, n_);
    ez_.setZero(lz_);
    w_.setZero(n_, n_);
    l_.setZero(n_, n_);
    pd_dinv_.setZero(n_);
    configured_ = true;
    reset();
    return rcac::config_ok();
  }

  /// θ = θ₀, P = P₀, filter history and warm-up restarted.
  void reset() {
    theta_ = theta0_;
    P_ = p0_;
    clear_history();
  }

  /// One step: z = z_k (l_z), phi = Φ_k (l_u × lθ), u_prev = u_{k−1} (l_u) as applied.
  Result step(const Vector& z, const Matrix& phi, const Vector& u_prev) {
    Result res{Vector::Zero(lu_), rcac::StepStatus::not_configured};
    if (!configured_) return res;
    // One test for every input: x·0 is 0 for finite x and NaN otherwise.
    Scalar probe = Scalar(0);
    for (int i = 0; i < lz_; ++i) probe += z(i) * Scalar(0);
    for (int i = 0; i < lu_; ++i) {
      probe += u_prev(i) * Scalar(0);
      for (int j = 0; j < n_; ++j) probe += phi(i, j) * Scalar(0);
    }
    if (std::isnan(probe)) {
      clear_history();
      // θ, P untouched; each control whose row of Φ_k θ is finite is returned, the others are 0.
      res.status = rcac::StepStatus::non_finite_input;
      for (int i = 0; i < lu_; ++i) {
        Scalar u = Scalar(0);
        for (int j = 0; j < n_; ++j) u += phi(i, j) * theta_(j);
        res.u(i) = rcac::all_finite(u) ? u : Scalar(0);
      }
      return res;
    }
    if (samples_ < warmup_) {
      ++samples_;
      res.status = rcac::StepStatus::warming_up;
    } else {
      // e_z = W_z ẑ_k(θ_{k−1}) = W_z z + Ψ_z θ − W_z u_f (Ψ_z = acc_[0]; W_z u_f from uacc_[0] and
      // the newest tap times u_{k−1}).
      for (int i = 0; i < lz_; ++i) {
        Scalar v = Scalar(0);
        for (int l = i; l < lz_; ++l) v += wz_(i, l) * z(l);  // W_z is upper triangular
        Scalar uf = uacc_[0](i);
        for (int j = 0; j < lu_; ++j) uf += taps_[0](i, j) * u_prev(j);
        for (int j = 0; j < n_; ++j) v += acc_[0](i, j) * theta_(j);
        ez_(i) = v - uf;
      }
      res.status = update(phi) ? rcac::StepStatus::updated : rcac::StepStatus::numerical_guard;
    }
    // Advance the filter state with Φ_k and u_{k−1}: acc_[t] = acc_[t+1] + N'_{t+1} Φ_k.
    for (int t = 0; t < nf_; ++t) {
      const auto ts = static_cast<std::size_t>(t);
      for (int i = 0; i < lz_; ++i) {
        for (int j = 0; j < n_; ++j) {
          Scalar v = t + 1 < nf_ ? acc_[ts + 1](i, j) : Scalar(0);
          for (int l = 0; l < lu_; ++l) v += taps_[ts](i, l) * phi(l, j);
          acc_[ts](i, j) = v;
        }
        if (t + 1 < nf_) {
          Scalar w = t + 2 < nf_ ? uacc_[ts + 1](i) : Scalar(0);
          for (int l = 0; l < lu_; ++l) w += taps_[ts + 1](i, l) * u_prev(l);
          uacc_[ts](i) = w;
        }
      }
    }
    for (int i = 0; i < lu_; ++i) {
      Scalar u = Scalar(0);
      for (int j = 0; j < n_; ++j) u += phi(i, j) * theta_(j);
      res.u(i) = u;
    }
    return res;
  }

  const Vector& theta() const { return theta_; }
  /// P_k, mirrored from its upper triangle (the step writes only that triangle).
  Matrix covariance() const {
    Matrix P = P_;
    P.template triangularView<Eigen::StrictlyLower>() = P_.transpose();
    return P;
  }

 private:
  void clear_history() {
    for (Matrix& a : acc_) a.setZero();
    for (Vector& a : uacc_) a.setZero();
    samples_ = 0;
  }

  // The block update of kernel_block.hpp: rows of Ψ are Ψ_z = acc_[0] and, with R_u ≠ 0, Ψ_u = W_u Φ_k;
  // M = PΨᵀ, S = λI + ΨM = LDLᵀ, G = M L⁻ᵀ, y = D⁻¹ L⁻¹ e (e = [e_z; Ψ_u θ]); θ_k = θ − G y,
  // P_k = (P − G D⁻¹ Gᵀ)/λ (λ = 1: no division), upper triangle only; tested before it is written.
  bool update(const Matrix& phi) {
    const int n = n_;
    const int r = control_rows_ ? lz_ + lu_ : lz_;
    for (int i = 0; i < lz_; ++i) {
      e_(i) = ez_(i);
      for (int j = 0; j < n; ++j) psi_(i, j) = acc_[0](i, j);
    }
    if (control_rows_) {
      for (int i = 0; i < lu_; ++i) {
        Scalar eu = Scalar(0);
        for (int j = 0; j < n; ++j) {
          Scalar v = Scalar(0);
          for (int l = 0; l < lu_; ++l) v += wu_(i, l) * phi(l, j);
          psi_(lz_ + i, j) = v;
          eu += v * theta_(j);
        }
        e_(lz_ + i) = eu;
      }
    }
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < r; ++c) {
        Scalar v = Scalar(0);
        for (int j = 0; j < n; ++j) v += (i <= j ? P_(i, j) : P_(j, i)) * psi_(c, j);
        M_(i, c) = v;
      }
    for (int a = 0; a < r; ++a)
      for (int b = 0; b <= a; ++b) {
        Scalar v = a == b ? lambda_ : Scalar(0);
        for (int j = 0; j < n; ++j) v += psi_(a, j) * M_(j, b);
        S_(a, b) = v;
      }
    for (int j = 0; j < r; ++j) {
      Scalar d = S_(j, j);
      for (int k = 0; k < j; ++k) d -= S_(j, k) * S_(j, k) * S_(k, k);  // S_(j,k) holds L_jk, S_(k,k) D_k
      if (!(d > Scalar(0))) return false;                               // also rejects NaN
      S_(j, j) = d;
      dinv_(j) = Scalar(1) / d;
      for (int i = j + 1; i < r; ++i) {
        Scalar v = S_(i, j);
        for (int k = 0; k < j; ++k) v -= S_(i, k) * S_(j, k) * S_(k, k);
        S_(i, j) = v * dinv_(j);
      }
    }
    for (int j = 0; j < r; ++j) {
      Scalar v = e_(j);
      for (int c = 0; c < j; ++c) v -= S_(j, c) * y_(c);
      y_(j) = v;
      for (int i = 0; i < n; ++i) {
        Scalar g = M_(i, j);
        for (int c = 0; c < j; ++c) g -= S_(j, c) * M_(i, c);
        M_(i, j) = g;
      }
    }
    for (int j = 0; j < r; ++j) y_(j) *= dinv_(j);
    for (int i = 0; i < n; ++i) {
      Scalar t = theta_(i);
      for (int c = 0; c < r; ++c) {
        H_(i, c) = M_(i, c) * dinv_(c);
        t -= M_(i, c) * y_(c);
      }
      th_(i) = t;
    }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i <= j; ++i) {
        Scalar v = P_(i, j);
        for (int c = 0; c < r; ++c) v -= H_(i, c) * M_(j, c);
        if (forgetting_) v *= lambda_inv_;
        Pn_(i, j) = v;
      }
    // The acceptance test (definiteness.hpp, accept_update): θ_k and diag P_k finite, P_k positive
    // definite.
    Scalar probe = Scalar(0);
    for (int i = 0; i < n; ++i) probe += th_(i) * Scalar(0) + Pn_(i, i) * Scalar(0);
    if (std::isnan(probe) || !positive_definite_upper(Pn_)) return false;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i <= j; ++i) P_(i, j) = Pn_(i, j);
    theta_ = th_;
    return true;
  }

  // detail::positive_definite_upper at a run-time size, on the upper triangle of A: N = 1 and 2 by
  // their exact tests, N ≥ 3 by the pivots of the root-free Cholesky of A − 2(N+1)ε·diag(A).
  bool positive_definite_upper(const Matrix& A) {
    const int N = static_cast<int>(A.rows());
    if (N == 1) return A(0, 0) > Scalar(0);
    if (N == 2) return A(0, 0) > Scalar(0) && A(0, 0) * A(1, 1) > A(0, 1) * A(0, 1);
    if (w_.rows() != N) {
      w_.setZero(N, N);
      l_.setZero(N, N);
      pd_dinv_.setZero(N);
    }
    const Scalar keep = Scalar(1) - Scalar(2 * (N + 1)) * std::numeric_limits<Scalar>::epsilon();
    for (int j = 0; j < N; ++j) {
      Scalar d = keep * A(j, j);
      for (int k = 0; k < j; ++k) {
        Scalar v = A(k, j);
        for (int m = 0; m < k; ++m) v -= w_(j, m) * l_(k, m);
        w_(j, k) = v;
        l_(j, k) = v * pd_dinv_(k);
        d -= v * l_(j, k);
      }
      if (!(d > Scalar(0))) return false;  // also rejects NaN
      pd_dinv_(j) = Scalar(1) / d;
    }
    return true;
  }

  // detail::symmetric: max |A − Aᵀ| ≤ 64ε max |A|.
  static bool symmetric(const Matrix& A) {
    const Scalar asym = (A - A.transpose()).cwiseAbs().maxCoeff();
    return !(asym > Scalar(64) * Eigen::NumTraits<Scalar>::epsilon() * A.cwiseAbs().maxCoeff());
  }

  // detail::gram_factor at a run-time size: rows of W with A = WᵀW; without pivoting (R_z) every
  // pivot > 0 (returns N or −1); with pivoting (R_u) the numerical rank, −1 if A is indefinite.
  static int gram_factor(const Matrix& A_in, bool pivot, Matrix& W) {
    const int N = static_cast<int>(A_in.rows());
    Matrix A = Scalar(0.5) * (A_in + A_in.transpose());
    W.setZero(N, N);
    const Scalar tol = Scalar(64 * N) * Eigen::NumTraits<Scalar>::epsilon() * A.cwiseAbs().maxCoeff();
    std::vector<bool> used(static_cast<std::size_t>(N), false);
    const auto u = [&](int i) { return used[static_cast<std::size_t>(i)]; };
    for (int c = 0; c < N; ++c) {
      int p = c;
      if (pivot) {
        p = -1;
        for (int i = 0; i < N; ++i)
          if (!u(i) && (p < 0 || A(i, i) > A(p, p))) p = i;
        if (!(A(p, p) > tol)) {
          for (int i = 0; i < N; ++i)
            for (int j = 0; j < N; ++j)
              if (!u(i) && !u(j) && std::fabs(A(i, j)) > tol) return -1;
          return c;
        }
      } else if (!(A(p, p) > Scalar(0))) {
        return -1;
      }
      used[static_cast<std::size_t>(p)] = true;
      const Scalar s = std::sqrt(A(p, p));
      for (int i = 0; i < N; ++i) W(c, i) = u(i) && i != p ? Scalar(0) : A(i, p) / s;
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) A(i, j) -= W(c, i) * W(c, j);
    }
    return N;
  }

  int lz_ = 1, lu_ = 1, n_ = 1, nf_ = 1, warmup_ = 0, samples_ = 0;
  bool configured_ = false, control_rows_ = false, forgetting_ = false;
  Scalar lambda_ = Scalar(1), lambda_inv_ = Scalar(1);
  Matrix wz_, wu_, P_, p0_;
  Vector theta_, theta0_;
  std::vector<Matrix> taps_, acc_;  // N'_i = W_z N_i; acc_[t] as in kernel_block.hpp
  std::vector<Vector> uacc_;
  // Work space of a step, sized at configure().
  Matrix psi_, M_, S_, H_, Pn_, w_, l_;
  Vector e_, dinv_, y_, th_, ez_, pd_dinv_;
};

}  // namespace rcac_replay
