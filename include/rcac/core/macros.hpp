// The compiler hints of the core, defined once (every header of rcac that needs one includes this).
//
//   RCAC_UNROLL           before a loop of a small compile-time trip count: unroll it fully. On the
//                         per-step paths (lθ ≤ 12) loop control is a large share of the work.
//   RCAC_ALWAYS_INLINE    a function that must be inlined into its caller (the step's pieces: they
//                         are separate functions for reading, not to be called).
//   RCAC_LIKELY(x)        x is expected to be true (the flown branch first).
//   RCAC_COLD             a function entered only on a rare path (a fault, a degraded loop): kept out
//                         of line and out of the hot text, so the per-step path stays short.
//
// GCC and Clang get the attributes; another compiler gets plain code with the same meaning.
#pragma once

#if defined(__GNUC__) && !defined(__clang__)
#define RCAC_PRAGMA(x) _Pragma(#x)
#define RCAC_UNROLL RCAC_PRAGMA(GCC unroll 16)
#elif defined(__clang__)
#define RCAC_UNROLL _Pragma("unroll")
#else
#define RCAC_UNROLL
#endif

#if defined(__GNUC__) || defined(__clang__)
#define RCAC_ALWAYS_INLINE inline __attribute__((always_inline))
#define RCAC_LIKELY(x) __builtin_expect(!!(x), 1)
#define RCAC_COLD __attribute__((noinline, cold))
#else
#define RCAC_ALWAYS_INLINE inline
#define RCAC_LIKELY(x) (x)
#define RCAC_COLD
#endif
