// ResidualCoder: adaptive coding of signed integer residuals over the rANS coder.
//
// Each residual r (|r| <= 2^31 - 1) in context set c is one symbol of the 16-symbol adaptive
// model main[c]:
//   symbol 0: r = 0;  symbol 2k - 1: r = +k;  symbol 2k: r = -k  (k = 1..7);  symbol 15: escape.
// An escape (|r| >= 8) continues with m = |r| - 8 in Exp-Golomb form: n = floor(log2(m + 1)) as
// the symbol min(n, 15) of the adaptive model escape[c] (and n - 15 as 4 raw bits when n >= 15),
// then the n low bits of m + 1 as raw bits, then the sign as 1 raw bit (1: negative).
// One symbol per residual (the escape is rare): no branch per binary decision in the decoder.
// Each context set adapts on its own; the caller picks sets (e.g. layer x axis x neighbourhood
// magnitude class) so that residuals with similar statistics share models.
//
// Part of the frozen bitstream: spec/bitstream-entropy.md.
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "entropy/rans_coder.h"
#include "entropy/symbol_model.h"

namespace strata {

constexpr int kEscapeSymbol = 15;
constexpr int32_t kEscapeMagnitude = 8;  // smallest |r| that needs the escape
// Exp-Golomb length n never exceeds this for |r| <= 2^31 - 1; a decoder seeing more is corrupt.
constexpr int kMaxGolombLength = 30;
constexpr int32_t kMaxResidual = 2147483647;  // |r| <= 2^31 - 1; INT32_MIN is not codable

// The residual of each symbol below the escape.
constexpr int32_t kSymbolResidual[kEscapeSymbol] = {0, 1, -1, 2, -2, 3, -3, 4, -4, 5, -5, 6, -6, 7, -7};

class ResidualCoder {
 public:
  // contexts >= 1 context sets, all starting from the uniform model. Throws Error if contexts < 1.
  explicit ResidualCoder(int contexts);

  int contexts() const { return int(main_.size()); }

  // Models per context set (for memory accounting).
  static constexpr size_t kBytesPerSet = 2 * sizeof(SymbolModel);

  // Codes value with context set ctx (0 <= ctx < contexts(), value != INT32_MIN; checked in
  // debug builds only: the caller derives both from its own state).
  void encode(RansEncoder& e, int32_t value, int ctx) {
    assert(ctx >= 0 && size_t(ctx) < main_.size() && value != INT32_MIN);
    const uint32_t magnitude = magnitude_of(value);
    if (magnitude < uint32_t(kEscapeMagnitude))
      encode_symbol(e, main_[size_t(ctx)], symbol_of(value));
    else
      encode_escape(e, value, ctx);
  }

  // Decodes a value with context set ctx (0 <= ctx < contexts(); not checked in release builds,
  // the caller derives ctx from its own state). On a value that cannot be a residual it calls
  // d.mark_corrupt() and returns 0, so garbage input yields bounded garbage, never UB.
  int32_t decode(RansDecoder& d, int ctx) {
    const int s = decode_symbol(d, main_[size_t(ctx)]);
    if (s != kEscapeSymbol) return kSymbolResidual[s];
    return decode_escape(d, ctx);
  }

  // Approximate cost of coding value in context ctx now, in 1/256 bits, from the current
  // frequencies; does not adapt anything. Same preconditions as encode(). The encoder's hot path
  // (RDO and the predictor choice ask for every coordinate): one table look-up below the escape.
  uint32_t cost_bits_q8(int32_t value, int ctx) const {
    assert(ctx >= 0 && size_t(ctx) < main_.size() && value != INT32_MIN);
    const uint32_t magnitude = magnitude_of(value);
    if (magnitude < uint32_t(kEscapeMagnitude)) return cost_[main_[size_t(ctx)].freq(symbol_of(value))];
    return escape_cost(value, ctx);
  }

  // Adapts the models as encode() would, without coding (the static-table encoder's cost model).
  void adapt(int32_t value, int ctx);

  // Returns every context set to its initial state.
  void reset();

 private:
  std::vector<SymbolModel> main_;
  std::vector<SymbolModel> escape_;

  const uint16_t* cost_;  // freq_cost_q8 as a table, indexed by frequency

  static uint32_t magnitude_of(int32_t value) { return value < 0 ? uint32_t(0) - uint32_t(value) : uint32_t(value); }
  static int symbol_of(int32_t value) { return value > 0 ? 2 * value - 1 : -2 * value; }  // |value| < 8

  int32_t decode_escape(RansDecoder& d, int ctx);
  void encode_escape(RansEncoder& e, int32_t value, int ctx);
  uint32_t escape_cost(int32_t value, int ctx) const;
};

// Cost in 1/256 bits of an event of frequency freq / 32768 (1 <= freq <= 32768), exact to about
// 1/256 bit and the same on every platform (integer arithmetic).
uint32_t freq_cost_q8(uint32_t freq);

// Cost in 1/256 bits of coding `bit` with model m (no adaptation).
inline uint32_t bit_cost_q8(const BitModel& m, int bit) { return freq_cost_q8(bit ? kProbOne - m.p : m.p); }

}  // namespace strata
