// The encoder's cost model: adaptive models that estimate what a residual will cost while a
// segment is coded, before its static tables exist (the RDO decision and the predictor choice
// need a cost at every coordinate). They are never in the stream and the decoder has none: the
// stream codes with the static tables of static_rans.h, built from the segment afterwards.
//
// The models are version 3's (spec/bitstream-entropy.md section 7 keeps their rules, as the
// informative description of what strata's encoder decides with):
// - BitModel: p is the probability of a 0 bit in units of 1/32768, updated with a shift that
//   grows with the model's age (2 for its first 8 updates, ... 6 from its 33rd on).
// - SymbolModel: a 16-symbol cumulative table in units of 1/32768; after a symbol s the table
//   moves a fraction 2^-shift of the way towards the table that gives s all but 15/32768 of the
//   mass (rounded away from zero, so every frequency stays >= 1; shift 3 .. 7 with age).
// - ResidualCostModel: per context set, a main and an escape SymbolModel over the residual
//   binarization of static_rans.h; cost_bits_q8 is the sum of round(256 * (15 - log2 freq)) over
//   the residual's modelled symbols plus 256 per raw bit, in integers (the same on every
//   platform, so the encoder's decisions are too).
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/portable.h"
#if STRATA_HAVE_SSE2
#include <emmintrin.h>
#endif

#include "entropy/static_rans.h"

namespace strata {

constexpr int kProbBits = 15;
constexpr uint32_t kProbOne = 1u << kProbBits;  // 32768

// Adaptation of the binary model: shift 2 for its first 8 updates, 3 for the next 8, ... 6 from
// its 33rd update on (a young model learns fast, an old one averages over about 64 bits).
constexpr int kBitFirstShift = 2;
constexpr int kBitLastShift = 6;
constexpr int kBitUpdatesPerShift = 8;
constexpr uint8_t kBitWarmUp = (kBitLastShift - kBitFirstShift) * kBitUpdatesPerShift;  // 32

// An adaptive binary model: p is the probability of a 0 bit in units of 1/32768, updates the
// number of updates so far (saturating at kBitWarmUp). Bit 0 is the interval [0, p), bit 1
// [p, 32768). The update keeps p in [63, 32705], so both bits always have a nonzero frequency.
struct BitModel {
  uint16_t p = kProbOne / 2;
  uint8_t updates = 0;

  void update(int bit) {
    const int shift = kBitFirstShift + updates / kBitUpdatesPerShift;
    updates = uint8_t(updates + (updates < kBitWarmUp));
    if (bit)
      p = uint16_t(p - (p >> shift));
    else
      p = uint16_t(p + ((kProbOne - p) >> shift));
  }
};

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

  // The same update in plain C++ (used where SSE2 is not available, e.g. WebAssembly; always
  // compiled so that a test can hold the two paths to the same results).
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


// Cost in 1/256 bits of an event of frequency freq / 32768 (1 <= freq <= 32768), exact to about
// 1/256 bit and the same on every platform (integer arithmetic).
uint32_t freq_cost_q8(uint32_t freq);

// Cost in 1/256 bits of `bit` under model m (no adaptation).
inline uint32_t bit_cost_q8(const BitModel& m, int bit) { return freq_cost_q8(bit ? kProbOne - m.p : m.p); }

class ResidualCostModel {
 public:
  // contexts >= 1 context sets, all starting from the initial table. Throws Error if contexts < 1.
  explicit ResidualCostModel(int contexts);

  int contexts() const { return int(main_.size()); }

  // Approximate cost of coding value in context ctx now, in 1/256 bits; does not adapt anything.
  // 0 <= ctx < contexts(), value != INT32_MIN (checked in debug builds only: the encoder's hot
  // path, one table look-up below the escape).
  uint32_t cost_bits_q8(int32_t value, int ctx) const {
    assert(ctx >= 0 && size_t(ctx) < main_.size() && value != INT32_MIN);
    const uint32_t magnitude = magnitude_of(value);
    if (magnitude < uint32_t(kEscapeMagnitude)) return cost_[main_[size_t(ctx)].freq(symbol_of(value))];
    return escape_cost(value, ctx);
  }

  // Adapts the models to a coded value (same preconditions).
  void adapt(int32_t value, int ctx);

 private:
  std::vector<SymbolModel> main_;
  std::vector<SymbolModel> escape_;
  const uint16_t* cost_;  // freq_cost_q8 as a table, indexed by frequency

  static uint32_t magnitude_of(int32_t value) { return value < 0 ? uint32_t(0) - uint32_t(value) : uint32_t(value); }
  static int symbol_of(int32_t value) { return value > 0 ? 2 * value - 1 : -2 * value; }  // |value| < 8
  uint32_t escape_cost(int32_t value, int ctx) const;
};

}  // namespace strata
