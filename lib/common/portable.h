// Compiler portability: the GCC/clang builtins and attributes the codec uses, each with an MSVC
// and a plain C++ fallback that computes the same value (the decoded bytes never depend on which
// branch is taken; only speed does).
#pragma once

#include <cstdint>

#if defined(_MSC_VER) && !defined(__clang__)
#include <intrin.h>
#endif

// Forces inlining of the per-vertex hot paths (the coder's inner loop is a template callback).
#if defined(__GNUC__) || defined(__clang__)
#define STRATA_ALWAYS_INLINE __attribute__((always_inline)) inline
#elif defined(_MSC_VER)
#define STRATA_ALWAYS_INLINE __forceinline
#else
#define STRATA_ALWAYS_INLINE inline
#endif

// SSE2 code paths: GCC and clang define __SSE2__; MSVC never does, but every x64 target and an
// x86 one built with /arch:SSE2 (_M_IX86_FP >= 2) has it.
#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#define STRATA_HAVE_SSE2 1
#else
#define STRATA_HAVE_SSE2 0
#endif

namespace strata {

// Number of leading zero bits of x != 0 (64-bit).
inline int leading_zeros(uint64_t x) {
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_clzll(x);
#elif defined(_MSC_VER) && (defined(_M_X64) || defined(_M_ARM64))
  unsigned long index;
  _BitScanReverse64(&index, x);
  return 63 - int(index);
#else
  int n = 0;
  for (uint64_t bit = uint64_t(1) << 63; !(x & bit); bit >>= 1) ++n;
  return n;
#endif
}

// Number of trailing zero bits of x != 0 (32-bit).
inline int trailing_zeros(uint32_t x) {
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_ctz(x);
#elif defined(_MSC_VER)
  unsigned long index;
  _BitScanForward(&index, x);
  return int(index);
#else
  int n = 0;
  for (; !(x & 1u); x >>= 1) ++n;
  return n;
#endif
}

}  // namespace strata
