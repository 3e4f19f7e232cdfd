// SymbolModel: an adaptive model of a 16-symbol alphabet, as a cumulative frequency table in
// units of 1/32768 (spec/bitstream-entropy.md section 3).
//
// cdf[0] = 0, cdf[16] = 32768, and symbol s is the interval [cdf[s], cdf[s + 1]). Every symbol
// keeps a frequency of at least 1, so any symbol can be coded at any time.
//
// After a symbol s is coded the table moves a fraction 2^-shift of the way towards the table that
// gives s all but 15/32768 of the mass and every other symbol 1/32768:
//   target[i] = i for i <= s, 32768 - (16 - i) for i > s
//   d = target[i] - cdf[i];  cdf[i] += d / 2^shift rounded away from zero      for i = 1..15
// Rounding away from zero moves every entry at least one step while it differs from its target,
// so a long run of one symbol reaches the target exactly (the floor of the other symbols is
// 1/32768 each); and because both tables have every frequency >= 1, so has the result (the spec
// has the proof). The shift grows with the model's age as BitModel's does: a young model learns
// fast.
//
// Finding the symbol of a slot and the update are the codec's hot path; with SSE2 both work on
// all 15 entries at once, otherwise on scalar loops with identical results (integers only).
#pragma once

#include <cstdint>

#include "common/portable.h"
#if STRATA_HAVE_SSE2
#include <emmintrin.h>
#endif

#include "entropy/rans_coder.h"

namespace strata {

constexpr int kSymbols = 16;
constexpr int kSymbolFirstShift = 3;
constexpr int kSymbolLastShift = 7;
constexpr int kSymbolUpdatesPerShift = 8;
constexpr uint8_t kSymbolWarmUp = (kSymbolLastShift - kSymbolFirstShift) * kSymbolUpdatesPerShift;

constexpr uint16_t kSymbolInitialCdf[kSymbols + 1] = {0,     10946, 16420, 21894, 24632, 27369, 28738, 30108, 30793,
                                                      31478, 31821, 32164, 32336, 32508, 32594, 32681, 32768};

// The update targets, one row per coded symbol: entries 1..16 of the target table (entry 16 is
// 32768 and never changes cdf[16]).
struct SymbolTargets {
  alignas(16) int16_t row[kSymbols][kSymbols];
  SymbolTargets() {
    for (int s = 0; s < kSymbols; ++s)
      for (int i = 1; i <= kSymbols; ++i) row[s][i - 1] = int16_t(uint16_t(i <= s ? i : int(kProbOne) - (kSymbols - i)));
  }
};
extern const SymbolTargets kSymbolTargets;

struct SymbolModel {
  // cdf[0..16]; cdf[16] = 32768 is stored as the uint16 32768 (the SSE2 path reads it as -32768
  // and never changes it).
  uint16_t cdf[kSymbols + 1];
  uint8_t updates = 0;

  // The initial table: roughly geometric, each pair of symbols (+k, -k) half as likely as the
  // pair before, symbol 0 twice as likely as +1 (residuals are mostly small; a fresh context
  // then costs less while it learns).
  SymbolModel() {
    for (int i = 0; i <= kSymbols; ++i) cdf[i] = kSymbolInitialCdf[i];
  }

  uint32_t start(int s) const { return cdf[s]; }
  uint32_t freq(int s) const { return uint32_t(cdf[s + 1]) - cdf[s]; }

  // The symbol whose interval holds slot (0 <= slot < 32768): the number of i in 1..15 with
  // cdf[i] <= slot.
  int find(uint32_t slot) const {
#if STRATA_HAVE_SSE2
    const __m128i v = _mm_set1_epi16(int16_t(slot));
    const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cdf + 1));
    const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cdf + 9));
    // Lanes with cdf[i] > slot; cdf[16] (read as -32768) compares false and is forced true.
    const __m128i gt = _mm_packs_epi16(_mm_cmpgt_epi16(lo, v), _mm_cmpgt_epi16(hi, v));
    const uint32_t mask = uint32_t(_mm_movemask_epi8(gt)) | 0x8000u;
    return trailing_zeros(mask);  // the table is increasing: lanes > slot are a suffix
#else
    return find_portable(slot);
#endif
  }

  // Adapts the table to a coded symbol s (the file comment has the rule).
  void update(int s) {
    const int shift = kSymbolFirstShift + updates / kSymbolUpdatesPerShift;
    updates = uint8_t(updates + (updates < kSymbolWarmUp));
#if STRATA_HAVE_SSE2
    // d / 2^shift away from zero: d >> shift (floor) where d <= 0, ((d - 1) >> shift) + 1
    // (ceiling) where d > 0; arithmetic shifts. With the mask g = -1 where d > 0, else 0, both are
    // ((d + g) >> shift) - g. d is in (-32768, 32768) and d + g >= 0 where g = -1: no overflow in
    // 16 bits.
    const int16_t* t = kSymbolTargets.row[s];
    const __m128i count = _mm_cvtsi32_si128(shift);
    const __m128i zero = _mm_setzero_si128();
    __m128i* p = reinterpret_cast<__m128i*>(cdf + 1);
    const __m128i lo = _mm_loadu_si128(p), hi = _mm_loadu_si128(p + 1);
    const __m128i dlo = _mm_sub_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(t)), lo);
    const __m128i dhi = _mm_sub_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(t + 8)), hi);
    auto away = [&](__m128i d) {
      const __m128i g = _mm_cmpgt_epi16(d, zero);
      return _mm_sub_epi16(_mm_sra_epi16(_mm_add_epi16(d, g), count), g);
    };
    _mm_storeu_si128(p, _mm_add_epi16(lo, away(dlo)));
    _mm_storeu_si128(p + 1, _mm_add_epi16(hi, away(dhi)));
#else
    update_portable(s, shift);
#endif
  }

  // The same two operations in plain C++ (used where SSE2 is not available, e.g. WebAssembly;
  // always compiled so that a test can hold the two paths to the same results).
  int find_portable(uint32_t slot) const {
    int s = 0;
    for (int i = 1; i < kSymbols; ++i) s += cdf[i] <= slot;
    return s;
  }
  void update_portable(int s, int shift) {
    const int16_t* t = kSymbolTargets.row[s];
    const int round = (1 << shift) - 1;
    for (int i = 1; i < kSymbols; ++i) {
      const int d = int(t[i - 1]) - int(cdf[i]);  // in (-32768, 32768)
      // d / 2^shift rounded away from zero, without the right shift of a negative int
      const int step = d >= 0 ? (d + round) >> shift : -((-d + round) >> shift);
      cdf[i] = uint16_t(int(cdf[i]) + step);
    }
  }
};

// Decodes a symbol with model m and adapts m.
inline int decode_symbol(RansDecoder& d, SymbolModel& m) {
  const int s = m.find(d.slot());
  d.advance(m.start(s), m.freq(s));
  m.update(s);
  return s;
}

inline void encode_symbol(RansEncoder& e, SymbolModel& m, int s) {
  e.put(m.start(s), m.freq(s));
  m.update(s);
}

}  // namespace strata
