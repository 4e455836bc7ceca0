// The RCAC step written the obvious way (the baseline): dynamic-size Eigen, the textbook formula of
// docs/algorithm.md §2 term by term, and a general inverse of the 2×2 (or 1×1) block
//
//     S   = λ R̄⁻¹ + Φ̃ P Φ̃ᵀ
//     P_k = (1/λ) [ P − P Φ̃ᵀ S⁻¹ Φ̃ P ]
//     θ_k = θ − P_k [ Φ_fᵀ R_z (z + Φ_f θ − u_f) + φᵀ R_u φ θ ]
//
// evaluated left to right as written (so P Φ̃ᵀ S⁻¹ Φ̃ P is an O(n³) chain), with heap-allocated
// temporaries. It is what the library is measured against, and the reference its θ sequence must match
// (tests/test_baseline_equivalence.cpp); it is not meant to be fast, and it is host-only (it allocates).
// History and warm-up semantics are those of rcac::Rcac::step(): shift the histories (φ_{k−1} and the
// applied u_{k−1}), update only after `warmup` samples, then u_k = φ_k θ_k.
#pragma once

#include <Eigen/Dense>

namespace rcac_bench {

template <class Scalar>
class BaselineRcac {
 public:
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  /// p0: n×n, theta0: n, filter: N_1 … N_nf. No validation: the library's configure() does that.
  void configure(const Mat& p0, const Vec& theta0, Scalar rz, Scalar ru, Scalar lambda, const Vec& filter,
                 int warmup) {
    p0_ = p0;
    theta0_ = theta0;
    rz_ = rz;
    ru_ = ru;
    lambda_ = lambda;
    filter_ = filter;
    warmup_ = warmup;
    reset();
  }

  void reset() {
    const Eigen::Index n = theta0_.size();
    P_ = p0_;
    theta_ = theta0_;
    phi_hist_ = Mat::Zero(n, filter_.size());  // column i−1 holds φ_{k−i}
    u_hist_ = Vec::Zero(filter_.size());       // entry i−1 holds u_{k−i}
    phi_last_ = Vec::Zero(n);
    samples_ = 0;
  }

  /// One step; phi is φ_k as a column. Returns u_k = φ_k θ_k.
  Scalar step(Scalar z, const Vec& phi, Scalar u_prev) {
    const Eigen::Index nf = filter_.size();
    for (Eigen::Index i = nf - 1; i > 0; --i) {
      phi_hist_.col(i) = phi_hist_.col(i - 1);
      u_hist_(i) = u_hist_(i - 1);
    }
    phi_hist_.col(0) = phi_last_;
    u_hist_(0) = u_prev;
    phi_last_ = phi;

    if (samples_ < warmup_) {
      ++samples_;
    } else {
      const Vec phi_f = phi_hist_ * filter_;  // Φ_fᵀ
      const Scalar u_f = filter_.dot(u_hist_);
      const bool two_row = ru_ > Scalar(0);
      const Eigen::Index rows = two_row ? 2 : 1;

      Mat Phi(rows, theta_.size());  // Φ̃
      Phi.row(0) = phi_f.transpose();
      Mat Rbar_inv = Mat::Zero(rows, rows);
      Rbar_inv(0, 0) = Scalar(1) / rz_;
      if (two_row) {
        Phi.row(1) = phi.transpose();
        Rbar_inv(1, 1) = Scalar(1) / ru_;
      }
      const Mat S = lambda_ * Rbar_inv + Phi * P_ * Phi.transpose();
      const Mat P_new = (P_ - P_ * Phi.transpose() * S.inverse() * Phi * P_) / lambda_;

      Vec g = phi_f * (rz_ * (z + phi_f.dot(theta_) - u_f));
      if (two_row) g += phi * (ru_ * phi.dot(theta_));
      theta_ = theta_ - P_new * g;
      P_ = P_new;
    }
    return phi.dot(theta_);
  }

  const Vec& theta() const { return theta_; }
  const Mat& covariance() const { return P_; }

 private:
  Mat p0_, P_, phi_hist_;
  Vec theta0_, theta_, filter_, u_hist_, phi_last_;
  Scalar rz_ = Scalar(1), ru_ = Scalar(0), lambda_ = Scalar(1);
  int warmup_ = 0;
  int samples_ = 0;
};

}  // namespace rcac_bench
