// Analytic floating-point operation counts of the per-step kernels.
//
// Convention: one flop per multiply, add, subtract or divide of two scalars (a square root also counts
// one); comparisons, absolute values, sign flips, copies and the finiteness checks of the library
// (x·0 sums, a guard, not part of the algorithm) do not count. A dot product of length n is n
// multiplies and n − 1 adds, 2n − 1. Counts are of the algorithm as the library states it
// (updater.hpp, docs/algorithm.md §2), not of any particular compiled code, so the same figure stands beside the
// library and the baseline: their ratio of instructions to flops then measures overhead only.
#pragma once

namespace rcac_bench {

/// Flops of one *updating* RCAC step, Rcac<Scalar, n, nf>::step() with status `updated`:
///
///   a  = Σ N_i φ_{k−i}                 n (2nf − 1)
///   u_f = N·u                          2nf − 1
///   ẑ = z + a·θ − u_f                  (2n − 1) + 2
///   Pa = P aᵀ                          n (2n − 1)
///   s_aa = a·Pa + λ/R_z                2n
///  two-row (R_u > 0):
///   Pb = P bᵀ                          n (2n − 1)
///   s_ab = b·Pa, s_bb = b·Pb + λ/R_u    (2n − 1) + 2n
///   det = s_aa s_bb − s_ab²            3
///   1/det, and s_bb/det, s_ab/det, s_aa/det (the entries of S⁻¹)   1 + 3
///   k1, k2 = combinations of Pa, Pb    2 · 3n   (two multiplies and one subtract per entry)
///   e_b = b·θ                          2n − 1
///   θ ← θ − k1 ẑ − k2 e_b              4n
///   P ← P − k1 Paᵀ − k2 Pbᵀ, one triangle  4 · n(n+1)/2
///  one-row (R_u = 0):
///   1/s_aa, k1 = Pa/s_aa               1 + n
///   θ ← θ − k1 ẑ                       2n
///   P ← P − k1 Paᵀ, one triangle       2 · n(n+1)/2
///  both:
///   P ← P/λ (λ < 1 only), one triangle n(n+1)/2
///   u = φ·θ                            2n − 1
///
/// The symmetric update of one triangle is the algorithm (P is symmetric): counting the full square
/// would flatter an implementation that wastes half of it.
constexpr long rcac_step_flops(int n, int nf, bool two_row, bool forgetting) noexcept {
  const long N = n;
  const long F = nf;
  const long tri = N * (N + 1) / 2;
  long f = 0;
  f += N * (2 * F - 1);      // a = Φ_f
  f += 2 * F - 1;            // u_f
  f += (2 * N - 1) + 2;      // ẑ
  f += N * (2 * N - 1);      // Pa
  f += 2 * N;                // s_aa
  if (two_row) {
    f += N * (2 * N - 1);    // Pb
    f += (2 * N - 1) + 2 * N;  // s_ab, s_bb
    f += 3 + 1 + 3;          // det, 1/det, the three distinct entries of S⁻¹ (times 1/det)
    f += 2 * 3 * N;          // k1, k2
    f += 2 * N - 1;          // e_b
    f += 4 * N;              // θ
    f += 4 * tri;            // P, one triangle
  } else {
    f += 1 + N;              // 1/s_aa, k1
    f += 2 * N;              // θ
    f += 2 * tri;            // P, one triangle
  }
  if (forgetting) f += tri;  // P/λ
  f += 2 * N - 1;            // u
  return f;
}

/// Flops of one step of PidRegressor: the integrator γ + e·Δt (2; the clamp is compares) and the
/// difference e − e_prev (1).
constexpr long pid_regressor_flops(bool integral, bool derivative) noexcept {
  return (integral ? 2 : 0) + (derivative ? 1 : 0);
}

/// Flops of one *updating* MimoRcac<Scalar, p, q, n, nf>::step() (docs/algorithm.md §8; r = p + q
/// rows with R_u ≠ 0, r = p with R_u = 0), the parts in the order of the step.
constexpr long mimo_step_flops(int p_, int q_, int n_, int nf, bool control_rows, bool forgetting) noexcept {
  const long p = p_, q = q_, n = n_, f = nf;
  const long r = control_rows ? p + q : p;
  long c = 0;
  c += p * p + 2 * p * q + 2 * p * n;                       // e_z = W_z z + Ψ_z θ − W_z u_f
  if (control_rows) c += q * n * (2 * q - 1) + q * (2 * n - 1);  // Ψ_u = W_u Φ_k, e_u = Ψ_u θ
  c += r * n * (2 * n - 1);                                  // M = P Ψᵀ
  c += r * (r + 1) / 2 * (2 * n - 1) + r;                    // S = λI + Ψ M, one triangle
  for (long j = 0; j < r; ++j) c += 3 * j + 1 + (r - 1 - j) * (3 * j + 1);  // LDLᵀ
  c += r * (r - 1) * (n + 1) + r;                            // y = D⁻¹ L⁻¹ e, G = M L⁻ᵀ
  c += 3 * n * r;                                            // H = G D⁻¹, θ_k = θ − G y
  c += n * (n + 1) * r + n * r;                              // P_k = P − H Gᵀ, one triangle (diag: 2r)
  if (forgetting) c += n * (n + 1) / 2;                      // P_k / λ
  c += p * n * (2 * q * f - 1) + (f - 1) * p * 2 * q;        // filter advance
  c += q * (2 * n - 1);                                      // u = Φ θ
  return c;
}

}  // namespace rcac_bench
