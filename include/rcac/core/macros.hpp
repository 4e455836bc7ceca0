// Every macro of rcac is defined here, once (every header that needs one includes this): the
// compiler hints and the two feature tests of the target.
//
//   RCAC_UNROLL           before a loop of a small compile-time trip count: unroll it fully. On the
//                         per-step paths (lθ ≤ 12) loop control is a large share of the work.
//   RCAC_ALWAYS_INLINE    a function that must be inlined into its caller (the step's pieces: they
//                         are separate functions for reading, not to be called).
//   RCAC_LIKELY(x)        x is expected to be true (the flown branch first).
//   RCAC_COLD             a function entered only on a rare path (a fault, a degraded loop): kept out
//                         of line and out of the hot text, so the per-step path stays short.
//   RCAC_NOINLINE         a function kept out of line although it is not rare (a per-tick branch
//                         whose body would otherwise be copied into the step).
//
// GCC and Clang get the attributes; another compiler gets plain code with the same meaning.
//
//   RCAC_HAVE_SSE         defined when the build targets SSE2 (__SSE2__: every x86-64 build) and
//                         RCAC_NO_SIMD is not defined: Kernel::sse and simd.hpp exist. It changes
//                         which kernel, and so which type, a default-kernel updater is
//                         (updater_types.hpp, default_kernel()).
//   RCAC_HAVE_MINMAXNM    defined (unless already defined by the build) on cores whose FPU has IEEE
//                         754-2008 minNum/maxNum in single and double precision, which GCC emits for
//                         std::fmin/std::fmax: the Cortex-M7's FPv5-D16 (an M7 built for
//                         fpv5-sp-d16 looks like an M4F here and keeps the compares), 32-bit Armv8
//                         with a double-precision FPU, AArch64 (numeric.hpp, clamp_abs_ordered).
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
#define RCAC_NOINLINE __attribute__((noinline))
#else
#define RCAC_ALWAYS_INLINE inline
#define RCAC_LIKELY(x) (x)
#define RCAC_COLD
#define RCAC_NOINLINE
#endif

#if defined(__SSE2__) && !defined(RCAC_NO_SIMD)
#define RCAC_HAVE_SSE 1
#endif

#if !defined(RCAC_HAVE_MINMAXNM) && defined(__ARM_FP) && (__ARM_FP & 8) &&                   \
    (defined(__ARM_ARCH_7EM__) || (defined(__ARM_ARCH) && __ARM_ARCH >= 8))
#define RCAC_HAVE_MINMAXNM 1
#endif
