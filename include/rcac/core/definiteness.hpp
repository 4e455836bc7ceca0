// The positive-definiteness tests of the updater core (updater_core.hpp): the acceptance test of a
// step, which every kernel applies to the θ and P it computed before writing anything, and the
// factorisations configure() uses to validate the weights R_z, R_u and P₀.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "rcac/core/macros.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac::detail {

/// Whether the symmetric N × N matrix with upper triangle upper(i, j), i ≤ j, and a finite diagonal
/// is positive definite, by the cheapest test that is exact for its size:
///   N = 1: P_00 > 0;
///   N = 2: P_00 > 0 and P_00 P_11 > P_01² (two products compared, not subtracted: rounding is
///          monotone, so fl(P_00 P_11) > fl(P_01²) implies P_00 P_11 > P_01², and an expression
///          without a subtraction cannot be contracted into a fused multiply-add);
///   N ≥ 3: the pivots of the root-free Cholesky factorisation L D Lᵀ of P − c·diag(P) all > 0,
///          c = 2(N + 1)ε. The factorisation is backward stable (it is exact for a matrix within
///          about (N + 1)ε·√(P_ii P_jj) of P entry by entry), and the shift makes its success imply
///          that of the exact P in practice (tests/test_robustness.cpp checks every committed P in
///          long double, for every kernel); without it, float P at the edge were accepted.
template <class Scalar, int N, class Upper>
RCAC_ALWAYS_INLINE bool positive_definite_upper(Upper&& upper) noexcept {
  if constexpr (N == 1) {
    return upper(0, 0) > Scalar(0);
  } else if constexpr (N == 2) {
    const Scalar p00 = upper(0, 0), p01 = upper(0, 1), p11 = upper(1, 1);
    return p00 > Scalar(0) && p00 * p11 > p01 * p01;
  } else {
    // Row j of L D (w) and of L (l) from the rows above: w_jk = P_kj − Σ_{m<k} w_jm l_km,
    // l_jk = w_jk / d_k, d_j = P_jj − Σ_{k<j} w_jk l_jk.
    Eigen::Matrix<Scalar, N, N> w, l;
    Eigen::Matrix<Scalar, N, 1> dinv;
    constexpr Scalar keep = Scalar(1) - Scalar(2 * (N + 1)) * std::numeric_limits<Scalar>::epsilon();
    RCAC_UNROLL
    for (int j = 0; j < N; ++j) {
      Scalar d = keep * upper(j, j);
      RCAC_UNROLL
      for (int k = 0; k < j; ++k) {
        Scalar v = upper(k, j);
        RCAC_UNROLL
        for (int m = 0; m < k; ++m) v -= w(j, m) * l(k, m);
        w(j, k) = v;
        l(j, k) = v * dinv(k);
        d -= v * l(j, k);
      }
      if (!(d > Scalar(0))) return false;  // also rejects NaN
      dinv(j) = Scalar(1) / d;
    }
    return true;
  }
}

/// The acceptance test of an update (docs/algorithm.md §3, "What a committed state satisfies"): θ_k
/// and the diagonal of P_k finite (one NaN test: x·0 is NaN exactly for a non-finite x) and P_k
/// positive definite by positive_definite_upper(), tested on the computed entries themselves, so
/// nothing the rounding did is assumed away. With a finite diagonal, a passed test also implies finite
/// off-diagonal entries (an infinite or NaN P_ij makes a later pivot −inf or NaN). th(i) reads θ_k and
/// upper(i, j), i ≤ j, P_k.
template <class Scalar, int N, class Theta, class Upper>
RCAC_ALWAYS_INLINE bool accept_update(Theta&& th, Upper&& upper) noexcept {
  Scalar probe = th(0) * Scalar(0) + upper(0, 0) * Scalar(0);
  RCAC_UNROLL
  for (int i = 1; i < N; ++i) probe += th(i) * Scalar(0) + upper(i, i) * Scalar(0);
  return !std::isnan(probe) && positive_definite_upper<Scalar, N>(upper);
}

/// Whether a symmetric A (P₀ in configure(), a protection's P in adjust()) is positive definite, by
/// the same test as a step's acceptance: a P₀ or an adjusted P that a step would then reject as
/// indefinite must not be accepted either (a plain working-precision Cholesky accepted float matrices
/// at the edge that are not positive definite in exact arithmetic).
template <class Scalar, int N>
bool positive_definite(const Eigen::Matrix<Scalar, N, N>& A) noexcept {
  return positive_definite_upper<Scalar, N>([&A](int i, int j) { return A(i, j); });
}

/// True when A is symmetric to rounding: max |A − Aᵀ| ≤ 64ε max |A|.
template <class Scalar, int N>
inline bool symmetric(const Eigen::Matrix<Scalar, N, N>& A) noexcept {
  const Scalar asym = (A - A.transpose()).cwiseAbs().maxCoeff();
  return !(asym > Scalar(64) * Eigen::NumTraits<Scalar>::epsilon() * A.cwiseAbs().maxCoeff());
}

/// Outer-product Cholesky of a symmetric A: rows w_cᵀ of W with A = Σ_c w_c w_cᵀ = WᵀW. Without
/// pivoting (R_z) every pivot must be > 0 and W is upper triangular; returns N, or −1 if A is not
/// positive definite. With pivoting (R_u) the largest remaining diagonal is taken each time and the
/// factorisation stops when it is ≤ tol (relative to the largest entry): the rest of the Schur
/// complement must then be ≈ 0, else A is indefinite (−1); returns the numerical rank, and the rows of
/// W beyond it are zero.
template <class Scalar, int N>
int gram_factor(const Eigen::Matrix<Scalar, N, N>& A_in, bool pivot,
                Eigen::Matrix<Scalar, N, N>& W) noexcept {
  Eigen::Matrix<Scalar, N, N> A =
      Scalar(0.5) * (A_in + A_in.transpose());  // finite: entries bounded by configure()
  W.setZero();
  const Scalar tol = Scalar(64 * N) * Eigen::NumTraits<Scalar>::epsilon() * A.cwiseAbs().maxCoeff();
  bool used[dim(N)] = {};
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

}  // namespace rcac::detail
