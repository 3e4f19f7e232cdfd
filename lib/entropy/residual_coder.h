// ResidualCoder: adaptive coding of signed integer residuals over the binary range coder.
//
// Binarization of a value r (|r| <= 2^31 - 1), per context set c chosen by the caller:
//   zero flag                     (adaptive, model zero[c]): 1 if r == 0
//   sign                          (adaptive, model sign[c]): 1 if r < 0
//   m = |r| - 1 as truncated unary over kUnaryBins bins: bin i (model unary[c][i]) is 1 if m > i
//   if m >= kUnaryBins: e = m - kUnaryBins as Exp-Golomb k=0: n = floor(log2(e + 1)) coded in
//     unary with adaptive models prefix[c][min(i, kPrefixModels - 1)], then the n low bits of
//     e + 1 as direct bits.
// Each context set adapts on its own; the caller picks sets (e.g. layer x axis x neighbourhood
// magnitude class) so that residuals with similar statistics share models.
//
// Part of the frozen bitstream: spec/bitstream-entropy.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "entropy/range_coder.h"

namespace strata {

// Format constants (see the spec for the measurements behind them).
constexpr int kUnaryBins = 14;
constexpr int kPrefixModels = 20;
// Exp-Golomb length n never exceeds this for |r| <= 2^31 - 1; a decoder seeing more is corrupt.
constexpr int kMaxGolombLength = 30;
constexpr int32_t kMaxResidual = 2147483647;  // |r| <= 2^31 - 1; INT32_MIN is not codable

class ResidualCoder {
 public:
  // contexts >= 1 context sets, all starting at probability 1/2. Throws Error if contexts < 1.
  explicit ResidualCoder(int contexts);

  int contexts() const { return int(sets_.size()); }

  // Models per context set (for memory accounting).
  static constexpr int kModelsPerSet = 2 + kUnaryBins + kPrefixModels;

  // Codes value with context set ctx. Throws Error if ctx is out of range or value == INT32_MIN.
  void encode(RangeEncoder& rc, int32_t value, int ctx);

  // Decodes a value with context set ctx (0 <= ctx < contexts(); not checked in release builds,
  // the caller derives ctx from its own state). On a value that cannot be a residual it calls
  // rc.mark_corrupt() and returns 0, so garbage input yields bounded garbage, never UB.
  int32_t decode(RangeDecoder& rc, int ctx);

  // Approximate cost of coding value in context ctx now, in 1/256 bits, from the current
  // probabilities; does not adapt anything. Same preconditions as encode().
  uint32_t cost_bits_q8(int32_t value, int ctx) const;

  // Returns every context set to its initial state.
  void reset();

 private:
  struct ContextSet {
    BitModel zero;
    BitModel sign;
    BitModel unary[kUnaryBins];
    BitModel prefix[kPrefixModels];
  };
  std::vector<ContextSet> sets_;

  static int32_t decode_in(RangeDecoder& rc, ContextSet& s);
};

// Cost in 1/256 bits of coding `bit` with model m (no adaptation). Exact to about 1/256 bit.
uint32_t bit_cost_q8(const BitModel& m, int bit);

inline int32_t ResidualCoder::decode_in(RangeDecoder& rc, ContextSet& s) {
  if (rc.decode_bit(s.zero)) return 0;
  int negative = rc.decode_bit(s.sign);
  uint32_t m = 0;
  while (m < uint32_t(kUnaryBins) && rc.decode_bit(s.unary[m])) ++m;
  if (m == uint32_t(kUnaryBins)) {
    int n = 0;
    while (rc.decode_bit(s.prefix[n < kPrefixModels ? n : kPrefixModels - 1])) {
      if (++n > kMaxGolombLength) {
        rc.mark_corrupt();
        return 0;
      }
    }
    uint64_t e = ((uint64_t(1) << n) | rc.decode_direct(n)) - 1;
    uint64_t magnitude = e + uint64_t(kUnaryBins) + 1;
    if (magnitude > uint64_t(kMaxResidual)) {
      rc.mark_corrupt();
      return 0;
    }
    m = uint32_t(magnitude - 1);
  }
  int32_t magnitude = int32_t(m + 1);
  return negative ? -magnitude : magnitude;
}

inline int32_t ResidualCoder::decode(RangeDecoder& rc, int ctx) {
  // Work on a local copy: its state then lives in registers for the whole residual instead of
  // going through memory at every binary decision, even when rc itself sits in memory.
  RangeDecoder local = rc;
  int32_t value = decode_in(local, sets_[size_t(ctx)]);
  rc = local;
  return value;
}

}  // namespace strata
