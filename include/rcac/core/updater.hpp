// The RCAC recursive-least-squares updater (docs/algorithm.md; rcac.md §2–3).
//
// One instance adapts the gains θ of one scalar control channel u_k = φ_k θ_k. Each step minimises,
// exactly, the retrospective cost
//
//     J_k(θ) = Σ_j λ^{k−j} [ R_z ẑ_j(θ)² + R_u (φ_j θ)² ] + λ^m (θ − θ₀)ᵀ P₀⁻¹ (θ − θ₀),
//     ẑ_j(θ) = z_j + Σ_i N_i (φ_{j−i} θ − u_{j−i}),
//
// (sum over the steps that updated, m of them) by the recursion of docs/algorithm.md §3. Fixed sizes,
// no heap, no exceptions, no general inverse: the only inverse is a closed-form 2×2 (R_u > 0, the
// "two-row" form) or a scalar (R_u = 0, the "one-row" form).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac {

/// What one step did. Every status still returns a finite control u.
enum class StepStatus : std::uint8_t {
  updated,           ///< θ and P were updated; u = φ_k θ_k
  warming_up,        ///< not enough history yet (or warm-up steps); θ = θ₀ kept
  frozen,            ///< adaptation frozen by the caller; u = φ_k θ
  non_finite_input,  ///< z, φ or u_prev non-finite: θ, P untouched, history restarted
  numerical_guard,   ///< the update would have produced a non-finite or non-positive P: rejected
  not_configured,    ///< configure() has not succeeded; u = 0
};

constexpr const char* to_string(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::updated: return "updated";
    case StepStatus::warming_up: return "warming_up";
    case StepStatus::frozen: return "frozen";
    case StepStatus::non_finite_input: return "non_finite_input";
    case StepStatus::numerical_guard: return "numerical_guard";
    case StepStatus::not_configured: return "not_configured";
  }
  return "unknown";
}

template <class Scalar>
struct StepResult {
  Scalar u;           ///< control to apply: φ_k θ_k (0 when φ_k is not finite)
  StepStatus status;  ///< what the step did

  constexpr bool updated() const noexcept { return status == StepStatus::updated; }
};

/// Hyperparameters of one updater (rcac.md §2, §8). Defaults are valid except `filter`, which has
/// no sensible default: its sign encodes the sign of the plant's response and must be chosen.
template <class Scalar, int NTheta, int NF>
struct RcacConfig {
  using Vector = Eigen::Matrix<Scalar, NTheta, 1>;
  using Matrix = Eigen::Matrix<Scalar, NTheta, NTheta>;
  using Filter = Eigen::Matrix<Scalar, NF, 1>;

  Matrix p0 = Matrix::Identity();   ///< P₀ ≻ 0, the initial covariance (inverse regularisation)
  Vector theta0 = Vector::Zero();   ///< θ₀, the initial gains (and the regularisation centre)
  Scalar rz = Scalar(1);            ///< R_z > 0, weight of the retrospective performance ẑ
  Scalar ru = Scalar(0);            ///< R_u ≥ 0, weight of the control φθ (0: one-row form)
  Scalar lambda = Scalar(1);        ///< λ ∈ (0, 1], forgetting factor
  Filter filter = Filter::Zero();   ///< N_1 … N_nf of G_f(q) = Σ N_i q^{−i}; at least one ≠ 0
  int warmup = NF;                  ///< steps without update after (re)start; ≥ 0

  RcacConfig& set_p0(Scalar p) {
    p0 = p * Matrix::Identity();
    return *this;
  }
};

/// RCAC updater for one channel. Scalar: float or double. NTheta = lθ (number of gains).
/// NF = n_f (taps of the target filter). Sizes are compile-time; the object holds all its state.
template <class Scalar, int NTheta, int NF = 2>
class Rcac {
  static_assert(NTheta >= 1, "RCAC needs at least one gain");
  static_assert(NF >= 1, "the target filter G_f must be strictly proper with at least one tap");

 public:
  using Config = RcacConfig<Scalar, NTheta, NF>;
  using Vector = typename Config::Vector;
  using Matrix = typename Config::Matrix;
  using Filter = typename Config::Filter;
  using Regressor = Eigen::Matrix<Scalar, 1, NTheta>;
  using scalar_type = Scalar;
  static constexpr int n_theta = NTheta;
  static constexpr int n_filter = NF;

  Rcac() = default;
  /// Validates and applies a configuration; on error the updater keeps its previous configuration.
  ConfigError configure(const Config& config) noexcept;

  /// One RCAC step (docs/algorithm.md §4): z = z_k (performance variable, possibly deadzoned),
  /// phi = φ_k, u_prev = u_{k−1}, the control that was actually applied at the previous step
  /// (after saturation). Returns u_k = φ_k θ_k and what the step did.
  template <class Derived>
  StepResult<Scalar> step(Scalar z, const Eigen::MatrixBase<Derived>& phi, Scalar u_prev) noexcept;

  /// θ = θ₀, P = P₀, histories cleared. Call at every take-off.
  void reset() noexcept;
  /// Keep u = φθ but stop adapting (histories keep shifting, so unfreezing resumes cleanly).
  void freeze(bool frozen = true) noexcept { frozen_ = frozen; }
  bool frozen() const noexcept { return frozen_; }

  /// Applies f(θ, P) to copies of θ and P, and keeps the result only if it is finite with a
  /// positive diagonal of P (the drift protections of protection.hpp go through this).
  template <class F>
  bool adjust(F&& f) noexcept;

  const Vector& theta() const noexcept { return theta_; }
  const Matrix& covariance() const noexcept { return P_; }
  /// ẑ_k(θ_{k−1}): the retrospective performance of the last updating step, before its update.
  Scalar residual() const noexcept { return residual_; }
  const Config& config() const noexcept { return config_; }
  bool configured() const noexcept { return configured_; }
  bool two_row() const noexcept { return two_row_; }
  /// Finite samples since the last (re)start of the histories (saturates).
  int samples() const noexcept { return samples_; }

 private:
  using History = Eigen::Matrix<Scalar, NF, NTheta>;  // row i−1 holds φ_{k−i}

  bool update(Scalar z, const Regressor& phi) noexcept;
  void clear_history() noexcept;
  static bool healthy(const Vector& theta, const Matrix& P) noexcept;
  static bool positive_definite(const Matrix& A) noexcept;

  Config config_{};
  Vector theta_ = Vector::Zero();
  Matrix P_ = Matrix::Identity();
  History phi_hist_ = History::Zero();
  Filter u_hist_ = Filter::Zero();               // entry i−1 holds u_{k−i}
  Regressor phi_last_ = Regressor::Zero();       // φ_{k−1}, pushed into phi_hist_ next step
  Scalar residual_ = Scalar(0);
  Scalar lambda_over_rz_ = Scalar(1);            // λ / R_z
  Scalar lambda_over_ru_ = Scalar(0);            // λ / R_u (two-row form only)
  Scalar lambda_inv_ = Scalar(1);                // 1 / λ
  int samples_ = 0;
  bool two_row_ = false;
  bool forgetting_ = false;                      // λ < 1
  bool frozen_ = false;
  bool configured_ = false;
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <class Scalar, int NTheta, int NF>
ConfigError Rcac<Scalar, NTheta, NF>::configure(const Config& c) noexcept {
  if (!all_finite(c.p0)) return config_error(ErrorCode::non_finite, "p0", "P0 has a non-finite entry");
  if (!all_finite(c.theta0))
    return config_error(ErrorCode::non_finite, "theta0", "theta0 has a non-finite entry");
  if (!all_finite(c.rz)) return config_error(ErrorCode::non_finite, "rz", "R_z must be finite");
  if (!all_finite(c.ru)) return config_error(ErrorCode::non_finite, "ru", "R_u must be finite");
  if (!all_finite(c.lambda)) return config_error(ErrorCode::non_finite, "lambda", "lambda must be finite");
  if (!all_finite(c.filter))
    return config_error(ErrorCode::non_finite, "filter", "the target filter has a non-finite N_i");
  if (!(c.rz > Scalar(0))) return config_error(ErrorCode::not_positive, "rz", "R_z must be > 0");
  if (c.ru < Scalar(0)) return config_error(ErrorCode::negative, "ru", "R_u must be >= 0");
  if (!(c.lambda > Scalar(0)) || c.lambda > Scalar(1))
    return config_error(ErrorCode::out_of_range, "lambda", "lambda must lie in (0, 1]");
  if (!(c.filter.cwiseAbs().maxCoeff() > Scalar(0)))
    return config_error(ErrorCode::all_zero, "filter", "all N_i of the target filter are zero");
  if (c.warmup < 0) return config_error(ErrorCode::negative, "warmup", "warmup must be >= 0");
  // P0 must be symmetric (to rounding) and positive definite: a Cholesky factorisation succeeds.
  const Scalar asym = (c.p0 - c.p0.transpose()).cwiseAbs().maxCoeff();
  if (asym > Scalar(64) * Eigen::NumTraits<Scalar>::epsilon() * c.p0.cwiseAbs().maxCoeff())
    return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be symmetric");
  if (!positive_definite(c.p0))
    return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be positive definite");
  const Scalar l_rz = c.lambda / c.rz;
  const Scalar l_ru = c.ru > Scalar(0) ? c.lambda / c.ru : Scalar(0);
  if (!all_finite(l_rz) || !all_finite(l_ru))
    return config_error(ErrorCode::out_of_range, "rz", "lambda/R_z or lambda/R_u overflows");

  config_ = c;
  config_.p0 = Scalar(0.5) * (c.p0 + c.p0.transpose());
  lambda_over_rz_ = l_rz;
  lambda_over_ru_ = l_ru;
  lambda_inv_ = Scalar(1) / c.lambda;
  two_row_ = c.ru > Scalar(0);
  forgetting_ = c.lambda < Scalar(1);
  configured_ = true;
  reset();
  return config_ok();
}

template <class Scalar, int NTheta, int NF>
void Rcac<Scalar, NTheta, NF>::reset() noexcept {
  theta_ = config_.theta0;
  P_ = config_.p0;
  residual_ = Scalar(0);
  clear_history();
}

template <class Scalar, int NTheta, int NF>
void Rcac<Scalar, NTheta, NF>::clear_history() noexcept {
  phi_hist_.setZero();
  u_hist_.setZero();
  phi_last_.setZero();
  samples_ = 0;
}

template <class Scalar, int NTheta, int NF>
template <class Derived>
StepResult<Scalar> Rcac<Scalar, NTheta, NF>::step(Scalar z, const Eigen::MatrixBase<Derived>& phi_in,
                                                 Scalar u_prev) noexcept {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, NTheta);
  const Regressor phi = phi_in.transpose().template cast<Scalar>().transpose();
  if (!configured_) return {Scalar(0), StepStatus::not_configured};

  const bool phi_ok = all_finite(phi);
  if (!phi_ok || !all_finite(z) || !all_finite(u_prev)) {
    // Nothing non-finite may reach θ or P, and no later update may pair samples across the gap:
    // restart the histories (the next update waits for a fresh warm-up). θ and P are untouched.
    clear_history();
    return {phi_ok ? Scalar(phi.dot(theta_.transpose())) : Scalar(0), StepStatus::non_finite_input};
  }

  // Shift the histories: φ_{k−1} (kept from the previous step) and the applied u_{k−1}.
  for (int i = NF - 1; i > 0; --i) {
    phi_hist_.row(i) = phi_hist_.row(i - 1);
    u_hist_(i) = u_hist_(i - 1);
  }
  phi_hist_.row(0) = phi_last_;
  u_hist_(0) = u_prev;
  phi_last_ = phi;

  StepStatus status;
  if (samples_ < config_.warmup) {
    status = StepStatus::warming_up;
  } else if (frozen_) {
    status = StepStatus::frozen;
  } else {
    status = update(z, phi) ? StepStatus::updated : StepStatus::numerical_guard;
  }
  if (samples_ < config_.warmup) ++samples_;
  return {phi.dot(theta_.transpose()), status};
}

// The recursion (docs/algorithm.md §3). With a = Φ_f and b = φ_k, P a and P b are the only O(n²)
// products; the 2×2 S = λR̄⁻¹ + Φ̃PΦ̃ᵀ is inverted in closed form, the gain K = PΦ̃ᵀS⁻¹ has two
// columns k1, k2, and
//     θ_k = θ_{k−1} − k1 ẑ_k(θ_{k−1}) − k2 (b θ_{k−1}),      P_k = (P − k1 (Pa)ᵀ − k2 (Pb)ᵀ) / λ,
// of which only the upper triangle is computed and then mirrored, so P stays exactly symmetric.
template <class Scalar, int NTheta, int NF>
bool Rcac<Scalar, NTheta, NF>::update(Scalar z, const Regressor& b) noexcept {
  const Regressor a = config_.filter.transpose() * phi_hist_;  // Φ_f = Σ N_i φ_{k−i}
  const Scalar uf = config_.filter.dot(u_hist_);                // u_f = Σ N_i u_{k−i}
  const Scalar zhat = z + a.dot(theta_.transpose()) - uf;       // ẑ_k(θ_{k−1})

  const Vector Pa = P_ * a.transpose();
  const Scalar saa = a.dot(Pa.transpose()) + lambda_over_rz_;

  Vector theta_new;
  Matrix P_new;
  if (two_row_) {
    const Vector Pb = P_ * b.transpose();
    const Scalar sab = b.dot(Pa.transpose());
    const Scalar sbb = b.dot(Pb.transpose()) + lambda_over_ru_;
    const Scalar det = saa * sbb - sab * sab;
    if (!(det > Scalar(0)) || !all_finite(det)) return false;
    const Scalar inv_det = Scalar(1) / det;
    const Vector k1 = (sbb * inv_det) * Pa - (sab * inv_det) * Pb;
    const Vector k2 = (saa * inv_det) * Pb - (sab * inv_det) * Pa;
    const Scalar eb = b.dot(theta_.transpose());
    theta_new = theta_ - k1 * zhat - k2 * eb;
    for (int j = 0; j < NTheta; ++j) {
      for (int i = 0; i <= j; ++i) P_new(i, j) = P_(i, j) - k1(i) * Pa(j) - k2(i) * Pb(j);
    }
  } else {
    if (!(saa > Scalar(0)) || !all_finite(saa)) return false;
    const Vector k1 = Pa * (Scalar(1) / saa);
    theta_new = theta_ - k1 * zhat;
    for (int j = 0; j < NTheta; ++j) {
      for (int i = 0; i <= j; ++i) P_new(i, j) = P_(i, j) - k1(i) * Pa(j);
    }
  }
  for (int j = 0; j < NTheta; ++j) {
    if (forgetting_) {
      for (int i = 0; i <= j; ++i) P_new(i, j) *= lambda_inv_;
    }
    for (int i = 0; i < j; ++i) P_new(j, i) = P_new(i, j);
  }
  if (!healthy(theta_new, P_new)) return false;
  theta_ = theta_new;
  P_ = P_new;
  residual_ = zhat;
  return true;
}

template <class Scalar, int NTheta, int NF>
bool Rcac<Scalar, NTheta, NF>::healthy(const Vector& theta, const Matrix& P) noexcept {
  // The diagonal of a positive definite P is positive; a finite trace and θ rule out overflow.
  return all_finite(theta) && all_finite(P.diagonal()) && P.diagonal().minCoeff() > Scalar(0);
}

// Cholesky factorisation A = L Lᵀ by columns; it succeeds (every pivot > 0) iff the symmetric A is
// positive definite. Written out rather than Eigen::LLT: configure() is not on the per-step path,
// but this keeps the code (and compile time, per instantiation) small on a microcontroller.
template <class Scalar, int NTheta, int NF>
bool Rcac<Scalar, NTheta, NF>::positive_definite(const Matrix& A) noexcept {
  Matrix L = Matrix::Zero();
  for (int j = 0; j < NTheta; ++j) {
    Scalar d = A(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > Scalar(0))) return false;
    const Scalar ljj = std::sqrt(d);
    L(j, j) = ljj;
    for (int i = j + 1; i < NTheta; ++i) {
      Scalar v = A(i, j);
      for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
      L(i, j) = v / ljj;
    }
  }
  return true;
}

template <class Scalar, int NTheta, int NF>
template <class F>
bool Rcac<Scalar, NTheta, NF>::adjust(F&& f) noexcept {
  Vector theta = theta_;
  Matrix P = P_;
  f(theta, P);
  if (!healthy(theta, P) || !all_finite(P)) return false;
  theta_ = theta;
  P_ = Scalar(0.5) * (P + P.transpose());
  return true;
}

}  // namespace rcac
