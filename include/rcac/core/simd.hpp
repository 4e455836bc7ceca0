// Four-lane float helpers for the packed updater kernel (updater.hpp, Kernel::sse).
//
// x86-64 only (SSE2 is part of its baseline; FMA is used when the build enables it), detected by
// GCC's and Clang's __SSE2__ (RCAC_HAVE_SSE, macros.hpp). On other targets or compilers, or with
// RCAC_NO_SIMD defined, nothing here is compiled and every updater uses the scalar kernel. Lanes at and beyond a vector's length n
// are kept at zero by every helper that loads, so a product over four lanes equals the product over n.
#pragma once

#include "rcac/core/macros.hpp"

#if defined(RCAC_HAVE_SSE)
#include <emmintrin.h>
#if defined(__FMA__)
#include <immintrin.h>
#endif
#include <cstring>
#include <type_traits>

namespace rcac::simd {

using f4 = __m128;

inline f4 zero() noexcept { return _mm_setzero_ps(); }
inline f4 splat(float x) noexcept { return _mm_set1_ps(x); }
inline f4 add(f4 a, f4 b) noexcept { return _mm_add_ps(a, b); }
inline f4 mul(f4 a, f4 b) noexcept { return _mm_mul_ps(a, b); }

/// a·b + c, fused when the build has FMA (as GCC contracts the scalar kernel's expressions then).
inline f4 mul_add(f4 a, f4 b, f4 c) noexcept {
#if defined(__FMA__)
  return _mm_fmadd_ps(a, b, c);
#else
  return _mm_add_ps(_mm_mul_ps(a, b), c);
#endif
}

/// c − a·b.
inline f4 neg_mul_add(f4 a, f4 b, f4 c) noexcept {
#if defined(__FMA__)
  return _mm_fnmadd_ps(a, b, c);
#else
  return _mm_sub_ps(c, _mm_mul_ps(a, b));
#endif
}

/// Lane L of v in all four lanes. pshufd rather than shufps: it does not overwrite its source, so
/// no register copy is needed (one instruction instead of two).
template <int L>
inline f4 lane(f4 v) noexcept {
  return _mm_castsi128_ps(_mm_shuffle_epi32(_mm_castps_si128(v), _MM_SHUFFLE(L, L, L, L)));
}

/// The sums of the first N lanes of four vectors at once: (Σ x0, Σ x1, Σ x2, Σ x3), each summed
/// as sum<N> does ((v0 + v2) + (v1 + v3), lane 3 zero for N = 3; v0 + v1 for N = 2).
template <int N>
inline f4 sums(f4 x0, f4 x1, f4 x2, f4 x3) noexcept {
  static_assert(N >= 2 && N <= 4, "two to four lanes");
  f4 s01 = _mm_unpacklo_ps(x0, x1);  // (x0[0], x1[0], x0[1], x1[1])
  f4 s23 = _mm_unpacklo_ps(x2, x3);
  if constexpr (N > 2) {
    s01 = _mm_add_ps(s01, _mm_unpackhi_ps(x0, x1));  // (x0[0] + x0[2], x1[0] + x1[2], x0[1] + x0[3], …)
    s23 = _mm_add_ps(s23, _mm_unpackhi_ps(x2, x3));
  }
  return _mm_add_ps(_mm_movelh_ps(s01, s23), _mm_movehl_ps(s23, s01));
}

/// Sum of the first N lanes: with N = 3 lane 3 must be zero (it is added), with N = 2 lanes 2 and 3
/// are ignored.
template <int N>
inline float sum(f4 v) noexcept {
  static_assert(N >= 2 && N <= 4, "two to four lanes");
  if constexpr (N == 2) {
    return _mm_cvtss_f32(_mm_add_ss(v, lane<1>(v)));
  } else {
    // (v0 + v2) + (v1 + v3); with N = 3, v3 = 0.
    const f4 s = _mm_add_ps(v, _mm_movehl_ps(v, v));
    return _mm_cvtss_f32(_mm_add_ss(s, lane<1>(s)));
  }
}

// Two floats as one 8-byte lane pair (memcpy: no aliasing of float storage through double*).
inline f4 load2(const float* p) noexcept {
  double d;
  std::memcpy(&d, p, sizeof d);
  return _mm_castpd_ps(_mm_set_sd(d));
}

/// The first N floats at p, zero above. p needs no alignment; only N floats are read.
template <int N>
inline f4 load(const float* p) noexcept {
  static_assert(N >= 2 && N <= 4, "two to four lanes");
  if constexpr (N == 2) {
    return load2(p);
  } else if constexpr (N == 3) {
    return _mm_movelh_ps(load2(p), _mm_load_ss(p + 2));
  } else {
    return _mm_loadu_ps(p);
  }
}

/// Lane j of column j, for j < N: the diagonal of a matrix held as N column registers.
template <int N>
inline f4 diagonal(const f4* c) noexcept {
  static_assert(N >= 2 && N <= 4, "two to four columns");
  const f4 d01 = _mm_move_ss(c[1], c[0]);  // (c0[0], c1[1], c1[2], c1[3])
  if constexpr (N == 2) {
    return d01;
  } else if constexpr (N == 3) {
    return _mm_shuffle_ps(d01, c[2], _MM_SHUFFLE(3, 2, 1, 0));  // (…, c2[2], c2[3])
  } else {
    const f4 d23 = _mm_shuffle_ps(c[2], c[3], _MM_SHUFFLE(3, 3, 2, 2));  // (c2[2], c2[2], c3[3], c3[3])
    return _mm_shuffle_ps(d01, d23, _MM_SHUFFLE(2, 0, 1, 0));
  }
}

/// Makes the N column registers of a symmetric matrix exactly symmetric: every entry below the
/// diagonal becomes a copy of its mirror above it (in registers: a store and partial reload through
/// memory would stall store-to-load forwarding). Lanes ≥ N of the columns are zero on entry and
/// stay zero.
template <int N>
inline void mirror_upper(f4* c) noexcept {
  static_assert(N >= 2 && N <= 4, "two to four columns");
  if constexpr (N == 2) {
    c[0] = _mm_movelh_ps(_mm_unpacklo_ps(c[0], c[1]), _mm_setzero_ps());  // (c0[0], c1[0], 0, 0)
  } else if constexpr (N == 3) {
    const f4 t2 = _mm_unpacklo_ps(c[2], _mm_setzero_ps());                 // (c2[0], 0, c2[1], 0)
    c[0] = _mm_movelh_ps(_mm_unpacklo_ps(c[0], c[1]), t2);                 // (c0[0], c1[0], c2[0], 0)
    c[1] = _mm_shuffle_ps(c[1], t2, _MM_SHUFFLE(1, 2, 1, 0));              // (c1[0], c1[1], c2[1], 0)
  } else {
    const f4 t23 = _mm_unpacklo_ps(c[2], c[3]);                            // (c2[0], c3[0], c2[1], c3[1])
    const f4 u23 = _mm_unpackhi_ps(c[2], c[3]);                            // (c2[2], c3[2], …)
    c[0] = _mm_movelh_ps(_mm_unpacklo_ps(c[0], c[1]), t23);                // (c0[0], c1[0], c2[0], c3[0])
    c[1] = _mm_shuffle_ps(c[1], t23, _MM_SHUFFLE(3, 2, 1, 0));             // (c1[0], c1[1], c2[1], c3[1])
    c[2] = _mm_shuffle_ps(c[2], u23, _MM_SHUFFLE(1, 0, 1, 0));             // (c2[0], c2[1], c2[2], c3[2])
  }
}

/// True when every one of the first N lanes is > 0 (false for NaN).
template <int N>
inline bool all_positive(f4 v) noexcept {
  constexpr int mask = (1 << N) - 1;
  return (_mm_movemask_ps(_mm_cmpgt_ps(v, _mm_setzero_ps())) & mask) == mask;
}

/// True when some lane is NaN.
inline bool any_nan(f4 v) noexcept { return _mm_movemask_ps(_mm_cmpunord_ps(v, v)) != 0; }

/// f(std::integral_constant<int, I>{}) for I = Begin … End − 1, in order.
template <int Begin, int End, class F>
inline void for_each(F&& f) noexcept {
  if constexpr (Begin < End) {
    f(std::integral_constant<int, Begin>{});
    for_each<Begin + 1, End>(f);
  }
}

}  // namespace rcac::simd

#endif
