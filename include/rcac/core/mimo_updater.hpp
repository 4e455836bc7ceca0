// The MIMO RCAC updater (docs/algorithm.md §8).
//
// One instance adapts the gains θ ∈ R^{lθ} of l_u coupled controls u_k = Φ_k θ_k (Φ_k ∈ R^{l_u×lθ})
// from l_z performance variables z_k ∈ R^{l_z}. Each step minimises, exactly, the retrospective cost
//
//     J_k(θ) = Σ_j λ^{k−j} [ ẑ_jᵀ R_z ẑ_j + (Φ_j θ)ᵀ R_u (Φ_j θ) ] + λ^m (θ − θ₀)ᵀ P₀⁻¹ (θ − θ₀),
//     ẑ_j(θ) = z_j + Σ_i N_i (Φ_{j−i} θ − u_{j−i}),        N_i ∈ R^{l_z×l_u},
//
// over the steps that updated (m of them), with the index convention of the SISO `Rcac`
// (updater.hpp). R_z must be symmetric positive definite, R_u symmetric positive semi-definite (zero
// or singular included). With R̄ = blkdiag(R_z, R_u) = WᵀW (W from Cholesky factorisations computed in
// configure()) and Ψ = W [Φ_f; Φ_k], the step is
//
//     S = λI + Ψ P Ψᵀ = L D Lᵀ      (r × r, r = l_z + l_u, or l_z when R_u = 0; SPD for any R_u ⪰ 0)
//     G = P Ψᵀ L⁻ᵀ,   θ_k = θ − G D⁻¹ L⁻¹ W ε,   P_k = (P − G D⁻¹ Gᵀ) / λ,
//
// ε = [ẑ_k(θ); Φ_k θ]. The only inverse is the LDLᵀ factorisation of S: r divisions, no square root on
// the per-step path, no general inverse. Fixed sizes, no heap, no exceptions; float and double.
// For l_z = l_u = 1 it computes what Rcac computes (tests/test_mimo_updater.cpp, to rounding).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/core/updater.hpp"  // StepStatus, RCAC_UNROLL, RCAC_ALWAYS_INLINE

namespace rcac {

/// Hyperparameters of a MIMO updater. Defaults are valid except `filter` (all zero: it encodes the
/// sign and delay of the plant's response and must be chosen).
template <class Scalar, int LZ, int LU, int LTheta, int NF>
struct MimoRcacConfig {
  using Vector = Eigen::Matrix<Scalar, LTheta, 1>;       ///< θ's type, lθ × 1
  using Matrix = Eigen::Matrix<Scalar, LTheta, LTheta>;  ///< P's type, lθ × lθ
  using Tap = Eigen::Matrix<Scalar, LZ, LU>;             ///< one tap N_i, l_z × l_u
  /// The taps side by side: [N_1 N_2 … N_nf], l_z × (n_f·l_u).
  using Filter = Eigen::Matrix<Scalar, LZ, LU * NF>;

  Matrix p0 = Matrix::Identity();                           ///< P₀ ≻ 0
  Vector theta0 = Vector::Zero();                           ///< θ₀
  Eigen::Matrix<Scalar, LZ, LZ> rz = Eigen::Matrix<Scalar, LZ, LZ>::Identity();  ///< R_z ≻ 0
  Eigen::Matrix<Scalar, LU, LU> ru = Eigen::Matrix<Scalar, LU, LU>::Zero();      ///< R_u ⪰ 0
  Scalar lambda = Scalar(1);                                ///< λ ∈ (0, 1]
  Filter filter = Filter::Zero();                           ///< N_1 … N_nf; at least one entry ≠ 0
  int warmup = NF;                                          ///< steps without update after (re)start

  /// N_i, i = 1 … n_f (a writable block of `filter`).
  auto tap(int i) noexcept { return filter.template block<LZ, LU>(0, (i - 1) * LU); }
  /// N_i, i = 1 … n_f (a read-only block of `filter`).
  auto tap(int i) const noexcept { return filter.template block<LZ, LU>(0, (i - 1) * LU); }
  /// P₀ = p·I (p > 0 for configure() to accept it); returns *this for chaining.
  MimoRcacConfig& set_p0(Scalar p) {
    p0 = p * Matrix::Identity();
    return *this;
  }
};

/// The controls and status one MimoRcac::step() returns.
template <class Scalar, int LU>
struct MimoStepResult {
  Eigen::Matrix<Scalar, LU, 1> u;  ///< control to apply: Φ_k θ_k (an entry whose row of Φ_k is not finite: 0)
  StepStatus status;               ///< what the step did

  /// True when θ and P were updated (status == StepStatus::updated).
  bool updated() const noexcept { return status == StepStatus::updated; }
};

/// RCAC updater for l_u coupled controls. Scalar: float or double. LZ = l_z, LU = l_u,
/// LTheta = lθ, NF = n_f. Sizes are compile-time; the object holds all its state.
template <class Scalar, int LZ, int LU, int LTheta, int NF = 1>
class MimoRcac {
  static_assert(LZ >= 1 && LU >= 1 && LTheta >= 1, "sizes must be positive");
  static_assert(NF >= 1, "the target filter G_f must be strictly proper with at least one tap");
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");

 public:
  using Config = MimoRcacConfig<Scalar, LZ, LU, LTheta, NF>;  ///< the hyperparameters configure() takes
  using Vector = typename Config::Vector;                     ///< θ's type, lθ × 1
  using Matrix = typename Config::Matrix;                     ///< P's type, lθ × lθ
  using Regressor = Eigen::Matrix<Scalar, LU, LTheta>;  ///< Φ_k
  using ZVector = Eigen::Matrix<Scalar, LZ, 1>;         ///< z_k, l_z × 1
  using UVector = Eigen::Matrix<Scalar, LU, 1>;         ///< u_k, l_u × 1
  using Result = MimoStepResult<Scalar, LU>;            ///< what step() returns
  using scalar_type = Scalar;                           ///< float or double
  static constexpr int n_z = LZ;         ///< l_z, the number of performance variables
  static constexpr int n_u = LU;         ///< l_u, the number of controls
  static constexpr int n_theta = LTheta;  ///< lθ, the number of gains
  static constexpr int n_filter = NF;    ///< n_f, the number of taps of the target filter
  static constexpr int n_rows = LZ + LU;  ///< r, the size of S with R_u ≠ 0

  /// Not configured: step() returns u = 0, StepStatus::not_configured until configure() succeeds.
  MimoRcac() = default;
  /// Validates and applies a configuration; on error the updater keeps its previous configuration.
  /// Accepted: everything finite; λ ∈ (0, 1]; some entry of the filter ≠ 0; warmup ≥ 0; P₀ and R_z
  /// symmetric positive definite, R_u symmetric positive semi-definite (to rounding); and the factors
  /// of R_z, R_u and the taps W_z N_i finite.
  ConfigError configure(const Config& config) noexcept;

  /// One step (docs/algorithm.md §3 and §8): z = z_k, phi = Φ_k, u_prev = u_{k−1} as applied.
  Result step(const ZVector& z, const Regressor& phi, const UVector& u_prev) noexcept;

  /// θ = θ₀, P = P₀, target-filter state cleared.
  void reset() noexcept;
  /// Keep u = Φθ but stop adapting (the filter state keeps advancing).
  void freeze(bool frozen = true) noexcept {
    frozen_ = frozen;
    set_mode();
  }
  /// True while adaptation is frozen (freeze()).
  bool frozen() const noexcept { return frozen_; }

  /// Applies f(θ, P) to copies and keeps the result only if finite with a positive diagonal of P.
  template <class F>
  bool adjust(F&& f) noexcept;

  /// θ_k.
  const Vector& theta() const noexcept { return theta_; }
  /// P_k, exactly symmetric (the step writes both triangles from one computation).
  const Matrix& covariance() const noexcept { return P_; }
  /// ẑ_k(θ_{k−1}) of the last updating step (recovered from W_z ẑ by a triangular solve).
  ZVector residual() const noexcept;
  /// The configuration of the last successful configure() (P₀ symmetrised), the defaults before.
  const Config& config() const noexcept { return config_; }
  /// True once configure() has succeeded.
  bool configured() const noexcept { return configured_; }
  /// True when R_u ≠ 0: S has l_z + l_u rows (else l_z).
  bool control_rows() const noexcept { return ru_rank_ > 0; }
  /// Finite samples since the last (re)start of the filter state (saturates at the warm-up).
  int samples() const noexcept { return samples_; }

 private:
  enum class Mode : std::uint8_t { not_configured, warming_up, frozen, z_only, z_only_forgetting, full, full_forgetting };
  using ZMatrix = Eigen::Matrix<Scalar, LZ, LZ>;
  using UMatrix = Eigen::Matrix<Scalar, LU, LU>;

  template <bool Full, bool Forgetting>
  bool update(const Scalar* ez, const Regressor& phi) noexcept;
  void set_mode() noexcept;
  void clear_history() noexcept;
  Result restart(const Regressor& phi) const noexcept;
  static bool healthy(const Vector& theta, const Matrix& P) noexcept;
  template <int N>
  static bool symmetric(const Eigen::Matrix<Scalar, N, N>& A) noexcept;
  template <int N>
  static int gram_factor(const Eigen::Matrix<Scalar, N, N>& A, bool pivot, Eigen::Matrix<Scalar, N, N>& W) noexcept;

  Config config_{};
  Vector theta_ = Vector::Zero();
  Matrix P_ = Matrix::Identity();
  // W_z (upper triangular, W_zᵀW_z = R_z) and W_u (W_uᵀW_u = R_u; rows beyond rank(R_u) zero).
  ZMatrix wz_ = ZMatrix::Identity();
  UMatrix wu_ = UMatrix::Zero();
  int ru_rank_ = 0;
  // The filter with W_z folded in, taps N'_i = W_z N_i, and its transposed-direct-form state
  // (as in Rcac): acc_[j] = Σ_{i=j+1..nf} N'_i Φ_{k+j+1−i} (acc_[0] is the next step's Ψ_z = W_z Φ_f),
  // uacc_[j] = Σ_{i=j+2..nf} N'_i u_{k+j+1−i} (uacc_[0] completes W_z u_f; the last stays 0).
  Scalar taps_[detail::dim(NF)][detail::dim(LZ)][detail::dim(LU)] = {};
  Scalar acc_[detail::dim(NF)][detail::dim(LZ)][detail::dim(LTheta)] = {};
  Scalar uacc_[detail::dim(NF)][detail::dim(LZ)] = {};
  Scalar ez_last_[detail::dim(LZ)] = {};  // W_z ẑ of the last update
  Scalar lambda_inv_ = Scalar(1);
  int samples_ = 0;
  bool frozen_ = false;
  bool configured_ = false;
  Mode mode_ = Mode::not_configured;
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <class Scalar, int LZ, int LU, int LT, int NF>
template <int N>
bool MimoRcac<Scalar, LZ, LU, LT, NF>::symmetric(const Eigen::Matrix<Scalar, N, N>& A) noexcept {
  const Scalar asym = (A - A.transpose()).cwiseAbs().maxCoeff();
  return !(asym > Scalar(64) * Eigen::NumTraits<Scalar>::epsilon() * A.cwiseAbs().maxCoeff());
}

// Outer-product Cholesky of a symmetric A: rows w_cᵀ of W with A = Σ_c w_c w_cᵀ = WᵀW. Without
// pivoting (R_z, P₀) every pivot must be > 0 and W is upper triangular; returns N, or −1 if A is not
// positive definite. With pivoting (R_u) the largest remaining diagonal is taken each time and the
// factorisation stops when it is ≤ tol (relative to the largest entry): the rest of the Schur
// complement must then be ≈ 0, else A is indefinite (−1); returns the numerical rank, and the rows of
// W beyond it are zero.
template <class Scalar, int LZ, int LU, int LT, int NF>
template <int N>
int MimoRcac<Scalar, LZ, LU, LT, NF>::gram_factor(const Eigen::Matrix<Scalar, N, N>& A_in, bool pivot,
                                                  Eigen::Matrix<Scalar, N, N>& W) noexcept {
  Eigen::Matrix<Scalar, N, N> A = Scalar(0.5) * (A_in + A_in.transpose());
  W.setZero();
  const Scalar tol = Scalar(64 * N) * Eigen::NumTraits<Scalar>::epsilon() * A.cwiseAbs().maxCoeff();
  bool used[detail::dim(N)] = {};
  for (int c = 0; c < N; ++c) {
    int p = c;
    if (pivot) {
      p = -1;
      for (int i = 0; i < N; ++i)
        if (!used[i] && (p < 0 || A(i, i) > A(p, p))) p = i;
      if (!(A(p, p) > tol)) {
        // Numerically rank c: what is left must be negligible (and no diagonal clearly negative).
        for (int i = 0; i < N; ++i)
          for (int j = 0; j < N; ++j)
            if (!used[i] && !used[j] && std::fabs(A(i, j)) > tol) return -1;
        return c;
      }
    } else if (!(A(p, p) > Scalar(0))) {
      return -1;
    }
    used[p] = true;
    const Scalar s = std::sqrt(A(p, p));
    for (int i = 0; i < N; ++i) W(c, i) = used[i] && i != p ? Scalar(0) : A(i, p) / s;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) A(i, j) -= W(c, i) * W(c, j);
  }
  return N;
}

template <class Scalar, int LZ, int LU, int LT, int NF>
ConfigError MimoRcac<Scalar, LZ, LU, LT, NF>::configure(const Config& c) noexcept {
  if (auto e = check_finite(c.p0, "p0")) return e;
  if (auto e = check_finite(c.theta0, "theta0")) return e;
  if (auto e = check_finite(c.rz, "rz")) return e;
  if (auto e = check_finite(c.ru, "ru")) return e;
  if (auto e = check_finite(c.lambda, "lambda")) return e;
  if (auto e = check_finite(c.filter, "filter")) return e;
  if (!(c.lambda > Scalar(0)) || c.lambda > Scalar(1))
    return config_error(ErrorCode::out_of_range, "lambda", "lambda must lie in (0, 1]");
  if (!(c.filter.cwiseAbs().maxCoeff() > Scalar(0)))
    return config_error(ErrorCode::all_zero, "filter", "all N_i of the target filter are zero");
  if (c.warmup < 0) return config_error(ErrorCode::negative, "warmup", "warmup must be >= 0");
  if (!symmetric(c.p0)) return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be symmetric");
  Matrix wp;
  if (gram_factor(c.p0, false, wp) < 0)
    return config_error(ErrorCode::not_positive_definite, "p0", "P0 must be positive definite");
  if (!symmetric(c.rz)) return config_error(ErrorCode::not_positive_definite, "rz", "R_z must be symmetric");
  ZMatrix wz;
  if (gram_factor(c.rz, false, wz) < 0)
    return config_error(ErrorCode::not_positive_definite, "rz", "R_z must be positive definite");
  if (!symmetric(c.ru)) return config_error(ErrorCode::not_positive_definite, "ru", "R_u must be symmetric");
  UMatrix wu;
  const int rank = gram_factor(c.ru, true, wu);
  if (rank < 0) return config_error(ErrorCode::not_positive_definite, "ru", "R_u must be positive semi-definite");
  if (!all_finite(wz) || !all_finite(wu))
    return config_error(ErrorCode::out_of_range, "rz", "the factors of R_z or R_u overflow");
  Scalar taps[detail::dim(NF)][detail::dim(LZ)][detail::dim(LU)];
  bool taps_finite = true;
  for (int t = 0; t < NF; ++t)
    for (int i = 0; i < LZ; ++i)
      for (int j = 0; j < LU; ++j) {
        Scalar v = Scalar(0);
        for (int l = 0; l < LZ; ++l) v += wz(i, l) * c.filter(l, t * LU + j);
        taps[t][i][j] = v;
        taps_finite = taps_finite && all_finite(v);
      }
  if (!taps_finite) return config_error(ErrorCode::out_of_range, "filter", "W_z N_i overflows");

  config_ = c;
  config_.p0 = Scalar(0.5) * (c.p0 + c.p0.transpose());
  wz_ = wz;
  wu_ = wu;
  ru_rank_ = rank;
  for (int t = 0; t < NF; ++t)
    for (int i = 0; i < LZ; ++i)
      for (int j = 0; j < LU; ++j) taps_[t][i][j] = taps[t][i][j];
  lambda_inv_ = Scalar(1) / c.lambda;
  configured_ = true;
  reset();
  return config_ok();
}

template <class Scalar, int LZ, int LU, int LT, int NF>
void MimoRcac<Scalar, LZ, LU, LT, NF>::reset() noexcept {
  theta_ = config_.theta0;
  P_ = config_.p0;
  for (Scalar& e : ez_last_) e = Scalar(0);
  clear_history();
}

template <class Scalar, int LZ, int LU, int LT, int NF>
void MimoRcac<Scalar, LZ, LU, LT, NF>::set_mode() noexcept {
  const bool forgetting = config_.lambda < Scalar(1);
  if (!configured_)
    mode_ = Mode::not_configured;
  else if (samples_ < config_.warmup)
    mode_ = Mode::warming_up;
  else if (frozen_)
    mode_ = Mode::frozen;
  else if (ru_rank_ > 0)
    mode_ = forgetting ? Mode::full_forgetting : Mode::full;
  else
    mode_ = forgetting ? Mode::z_only_forgetting : Mode::z_only;
}

template <class Scalar, int LZ, int LU, int LT, int NF>
void MimoRcac<Scalar, LZ, LU, LT, NF>::clear_history() noexcept {
  for (auto& a : acc_)
    for (auto& row : a)
      for (Scalar& v : row) v = Scalar(0);
  for (auto& a : uacc_)
    for (Scalar& v : a) v = Scalar(0);
  samples_ = 0;
  set_mode();
}

// A non-finite input: θ, P untouched, histories restarted (as Rcac::restart); each control whose
// row of Φ_k θ is finite is returned, the others are 0.
template <class Scalar, int LZ, int LU, int LT, int NF>
typename MimoRcac<Scalar, LZ, LU, LT, NF>::Result MimoRcac<Scalar, LZ, LU, LT, NF>::restart(
    const Regressor& phi) const noexcept {
  Result r{UVector::Zero(), StepStatus::non_finite_input};
  for (int i = 0; i < LU; ++i) {
    Scalar u = Scalar(0);
    for (int j = 0; j < LT; ++j) u += phi(i, j) * theta_(j);
    r.u(i) = all_finite(u) ? u : Scalar(0);
  }
  return r;
}

template <class Scalar, int LZ, int LU, int LT, int NF>
typename MimoRcac<Scalar, LZ, LU, LT, NF>::Result MimoRcac<Scalar, LZ, LU, LT, NF>::step(
    const ZVector& z, const Regressor& phi, const UVector& u_prev) noexcept {
  const Mode mode = mode_;
  if (mode == Mode::not_configured) return {UVector::Zero(), StepStatus::not_configured};
  {
    // One test for every input: x·0 is 0 for finite x and NaN otherwise.
    Scalar probe = Scalar(0);
    RCAC_UNROLL
    for (int i = 0; i < LZ; ++i) probe += z(i) * Scalar(0);
    RCAC_UNROLL
    for (int i = 0; i < LU; ++i) {
      probe += u_prev(i) * Scalar(0);
      RCAC_UNROLL
      for (int j = 0; j < LT; ++j) probe += phi(i, j) * Scalar(0);
    }
    if (std::isnan(probe)) {
      clear_history();
      return restart(phi);
    }
  }

  StepStatus status;
  if (mode == Mode::warming_up) {
    ++samples_;
    set_mode();
    status = StepStatus::warming_up;
  } else if (mode == Mode::frozen) {
    status = StepStatus::frozen;
  } else {
    // e_z = W_z ẑ_k(θ_{k−1}) = W_z z + Ψ_z θ − W_z u_f, with Ψ_z = acc_[0] and W_z u_f completed
    // from uacc_[0] by the newest tap and u_{k−1}.
    Scalar ez[detail::dim(LZ)];
    RCAC_UNROLL
    for (int i = 0; i < LZ; ++i) {
      Scalar v = Scalar(0);
      RCAC_UNROLL
      for (int l = i; l < LZ; ++l) v += wz_(i, l) * z(l);  // W_z is upper triangular
      Scalar uf = uacc_[0][i];
      RCAC_UNROLL
      for (int j = 0; j < LU; ++j) uf += taps_[0][i][j] * u_prev(j);
      RCAC_UNROLL
      for (int j = 0; j < LT; ++j) v += acc_[0][i][j] * theta_(j);
      ez[i] = v - uf;
    }
    bool ok;
    if (mode == Mode::full)
      ok = update<true, false>(ez, phi);
    else if (mode == Mode::full_forgetting)
      ok = update<true, true>(ez, phi);
    else if (mode == Mode::z_only)
      ok = update<false, false>(ez, phi);
    else
      ok = update<false, true>(ez, phi);
    status = ok ? StepStatus::updated : StepStatus::numerical_guard;
  }

  // Advance the filter state with Φ_k and u_{k−1}: acc_[j] = acc_[j+1] + N'_{j+1} Φ_k.
  RCAC_UNROLL
  for (int t = 0; t < NF; ++t) {
    RCAC_UNROLL
    for (int i = 0; i < LZ; ++i) {
      RCAC_UNROLL
      for (int j = 0; j < LT; ++j) {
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
    for (int j = 0; j < LT; ++j) u += phi(i, j) * theta_(j);
    r.u(i) = u;
  }
  return r;
}

// The block update (docs/algorithm.md §8). Rows of Ψ: the l_z rows Ψ_z = acc_[0], then (Full) the
// l_u rows Ψ_u = W_u Φ_k. M = PΨᵀ, S = λI + ΨM = LDLᵀ (unit lower L), G = M L⁻ᵀ,
// y = D⁻¹ L⁻¹ e with e = [e_z; Ψ_u θ], θ_k = θ − G y, P_k = (P − G D⁻¹ Gᵀ)/λ. P is read and written
// as its upper triangle and mirrored, so it stays exactly symmetric.
template <class Scalar, int LZ, int LU, int LT, int NF>
template <bool Full, bool Forgetting>
bool MimoRcac<Scalar, LZ, LU, LT, NF>::update(const Scalar* ez, const Regressor& phi) noexcept {
  constexpr int n = LT;
  constexpr int r = Full ? LZ + LU : LZ;
  Scalar psi[detail::dim(r)][detail::dim(n)];
  Scalar e[detail::dim(r)];
  RCAC_UNROLL
  for (int i = 0; i < LZ; ++i) {
    e[i] = ez[i];
    RCAC_UNROLL
    for (int j = 0; j < n; ++j) psi[i][j] = acc_[0][i][j];
  }
  if constexpr (Full) {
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
  Scalar M[detail::dim(n)][detail::dim(r)];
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
  Scalar S[detail::dim(r)][detail::dim(r)];
  RCAC_UNROLL
  for (int a = 0; a < r; ++a) {
    RCAC_UNROLL
    for (int b = 0; b <= a; ++b) {
      Scalar v = a == b ? config_.lambda : Scalar(0);
      RCAC_UNROLL
      for (int j = 0; j < n; ++j) v += psi[a][j] * M[j][b];
      S[a][b] = v;
    }
  }
  Scalar dinv[detail::dim(r)];
  RCAC_UNROLL
  for (int j = 0; j < r; ++j) {
    Scalar d = S[j][j];
    RCAC_UNROLL
    for (int k = 0; k < j; ++k) d -= S[j][k] * S[j][k] * S[k][k];  // S[j][k] holds L_jk, S[k][k] D_k
    if (!(d > Scalar(0))) return false;                              // also rejects NaN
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
  Scalar y[detail::dim(r)];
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
  // H = G D⁻¹; θ_k = θ − G y; the new diagonal of P checked before anything is written.
  Scalar H[detail::dim(n)][detail::dim(r)];
  Vector th, diag;
  Scalar probe = Scalar(0);
  bool positive = true;
  RCAC_UNROLL
  for (int i = 0; i < n; ++i) {
    Scalar t = theta_(i);
    Scalar d = P_(i, i);
    RCAC_UNROLL
    for (int c = 0; c < r; ++c) {
      H[i][c] = M[i][c] * dinv[c];
      t -= M[i][c] * y[c];
      d -= H[i][c] * M[i][c];
    }
    if (Forgetting) d *= lambda_inv_;
    th(i) = t;
    diag(i) = d;
    positive = positive && d > Scalar(0);
    probe += t * Scalar(0);
    if (Forgetting) probe += d * Scalar(0);  // with λ = 1, P_k ⪯ P_{k−1}: no overflow
  }
  if (!positive || std::isnan(probe)) return false;
  RCAC_UNROLL
  for (int j = 0; j < n; ++j) {
    RCAC_UNROLL
    for (int i = 0; i < j; ++i) {
      Scalar v = P_(i, j);
      RCAC_UNROLL
      for (int c = 0; c < r; ++c) v -= H[i][c] * M[j][c];
      if (Forgetting) v *= lambda_inv_;
      P_(i, j) = v;
      P_(j, i) = v;
    }
    P_(j, j) = diag(j);
  }
  theta_ = th;
  for (int i = 0; i < LZ; ++i) ez_last_[i] = ez[i];
  return true;
}

template <class Scalar, int LZ, int LU, int LT, int NF>
typename MimoRcac<Scalar, LZ, LU, LT, NF>::ZVector MimoRcac<Scalar, LZ, LU, LT, NF>::residual() const noexcept {
  ZVector z;  // W_z z = e_z, W_z upper triangular: back substitution
  for (int i = LZ - 1; i >= 0; --i) {
    Scalar v = ez_last_[i];
    for (int l = i + 1; l < LZ; ++l) v -= wz_(i, l) * z(l);
    z(i) = v / wz_(i, i);
  }
  return z;
}

template <class Scalar, int LZ, int LU, int LT, int NF>
bool MimoRcac<Scalar, LZ, LU, LT, NF>::healthy(const Vector& theta, const Matrix& P) noexcept {
  return all_finite(theta) && all_finite(P) && P.diagonal().minCoeff() > Scalar(0);
}

template <class Scalar, int LZ, int LU, int LT, int NF>
template <class F>
bool MimoRcac<Scalar, LZ, LU, LT, NF>::adjust(F&& f) noexcept {
  Vector theta = theta_;
  Matrix P = P_;
  f(theta, P);
  if (!healthy(theta, P)) return false;
  theta_ = theta;
  P_ = Scalar(0.5) * (P + P.transpose());
  return true;
}

}  // namespace rcac
