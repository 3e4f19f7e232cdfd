// ResidualCoder: encoder side, cost estimate and the bit cost table.
#include "entropy/residual_coder.h"

#include <array>

#include "common/error.h"

namespace strata {

namespace {

// cost_table[x] = round(256 * (15 - log2(x))) for x in 1..32768: the cost in 1/256 bits of an
// event of probability x / 32768. Computed in integers (once, on first use) so that it and every
// encoder decision made from it are identical on every platform.
uint32_t log2_q16(uint32_t x) {  // floor(65536 * log2(x)) for x >= 1
  int ip = 0;
  while ((x >> (ip + 1)) != 0) ++ip;
  uint64_t y = (uint64_t(x) << 30) >> ip;  // x / 2^ip in Q30, in [1, 2)
  uint32_t frac = 0;
  for (int i = 0; i < 16; ++i) {
    y = (y * y) >> 30;
    frac <<= 1;
    if (y >= (uint64_t(2) << 30)) {
      y >>= 1;
      frac |= 1;
    }
  }
  return (uint32_t(ip) << 16) | frac;
}

std::array<uint16_t, kProbOne + 1> make_cost_table() {
  std::array<uint16_t, kProbOne + 1> t{};
  t[0] = uint16_t(256 * 16);  // never used: probabilities are never 0; a large finite cost
  for (uint32_t x = 1; x <= kProbOne; ++x) {
    uint32_t bits_q16 = (uint32_t(kProbBits) << 16) - log2_q16(x);
    t[x] = uint16_t((bits_q16 + 128) >> 8);
  }
  return t;
}

const std::array<uint16_t, kProbOne + 1>& cost_table() {
  static const std::array<uint16_t, kProbOne + 1> table = make_cost_table();
  return table;
}

}  // namespace

uint32_t bit_cost_q8(const BitModel& m, int bit) {
  return cost_table()[bit ? kProbOne - m.p : m.p];
}

ResidualCoder::ResidualCoder(int contexts) {
  require(contexts >= 1, "residual coder: need at least one context set");
  sets_.resize(size_t(contexts));
}

void ResidualCoder::reset() {
  for (ContextSet& s : sets_) s = ContextSet();
}

namespace {

uint32_t magnitude_minus_one(int32_t value) {
  return (value < 0 ? uint32_t(0) - uint32_t(value) : uint32_t(value)) - 1;
}

int golomb_length(uint32_t e_plus_one) {  // floor(log2(e_plus_one)), e_plus_one >= 1
  int n = 0;
  while ((e_plus_one >> (n + 1)) != 0) ++n;
  return n;
}

}  // namespace

void ResidualCoder::encode(RangeEncoder& rc, int32_t value, int ctx) {
  require(ctx >= 0 && size_t(ctx) < sets_.size(), "residual coder: context set out of range");
  require(value >= -kMaxResidual, "residual coder: INT32_MIN is not a codable residual");
  ContextSet& s = sets_[size_t(ctx)];
  rc.encode_bit(s.zero, value == 0);
  if (value == 0) return;
  rc.encode_bit(s.sign, value < 0);
  uint32_t m = magnitude_minus_one(value);
  for (uint32_t i = 0; i < uint32_t(kUnaryBins); ++i) {
    int more = m > i;
    rc.encode_bit(s.unary[i], more);
    if (!more) return;
  }
  uint32_t e1 = m - uint32_t(kUnaryBins) + 1;  // <= 2^31 - 14, so n <= 30
  int n = golomb_length(e1);
  for (int i = 0; i < n; ++i) rc.encode_bit(s.prefix[i < kPrefixModels ? i : kPrefixModels - 1], 1);
  rc.encode_bit(s.prefix[n < kPrefixModels ? n : kPrefixModels - 1], 0);
  rc.encode_direct(e1 - (uint32_t(1) << n), n);
}

uint32_t ResidualCoder::cost_bits_q8(int32_t value, int ctx) const {
  require(ctx >= 0 && size_t(ctx) < sets_.size(), "residual coder: context set out of range");
  require(value >= -kMaxResidual, "residual coder: INT32_MIN is not a codable residual");
  // The encoder's hot path (RDO and the predictor choice ask for every coordinate): one table
  // look-up per binary decision, the same values as bit_cost_q8().
  const uint16_t* table = cost_table().data();
  auto bit_cost = [table](const BitModel& m, int bit) -> uint32_t { return table[bit ? kProbOne - m.p : m.p]; };
  const ContextSet& s = sets_[size_t(ctx)];
  if (value == 0) return bit_cost(s.zero, 1);
  uint32_t cost = bit_cost(s.zero, 0) + bit_cost(s.sign, value < 0);
  uint32_t m = magnitude_minus_one(value);
  for (uint32_t i = 0; i < uint32_t(kUnaryBins); ++i) {
    int more = m > i;
    cost += bit_cost(s.unary[i], more);
    if (!more) return cost;
  }
  uint32_t e1 = m - uint32_t(kUnaryBins) + 1;
  int n = golomb_length(e1);
  for (int i = 0; i < n; ++i) cost += bit_cost(s.prefix[i < kPrefixModels ? i : kPrefixModels - 1], 1);
  cost += bit_cost(s.prefix[n < kPrefixModels ? n : kPrefixModels - 1], 0);
  return cost + uint32_t(n) * 256;
}

}  // namespace strata
