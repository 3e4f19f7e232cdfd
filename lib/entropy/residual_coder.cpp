// ResidualCoder: encoder side, the escape, the cost estimate and its table.
#include "entropy/residual_coder.h"

#include <array>

#include "common/error.h"

namespace strata {

const SymbolTargets kSymbolTargets;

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
  t[0] = uint16_t(256 * 16);  // never used: frequencies are never 0; a large finite cost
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

int golomb_length(uint32_t m_plus_one) {  // floor(log2(m_plus_one)), m_plus_one >= 1
  int n = 0;
  while ((m_plus_one >> (n + 1)) != 0) ++n;
  return n;
}

}  // namespace

uint32_t freq_cost_q8(uint32_t freq) { return cost_table()[freq]; }

ResidualCoder::ResidualCoder(int contexts) : cost_(cost_table().data()) {
  require(contexts >= 1, "residual coder: need at least one context set");
  main_.resize(size_t(contexts));
  escape_.resize(size_t(contexts));
}

void ResidualCoder::reset() {
  for (SymbolModel& m : main_) m = SymbolModel();
  for (SymbolModel& m : escape_) m = SymbolModel();
}

void ResidualCoder::encode_escape(RansEncoder& e, int32_t value, int ctx) {
  const uint32_t magnitude = magnitude_of(value);
  encode_symbol(e, main_[size_t(ctx)], kEscapeSymbol);
  const uint32_t m1 = magnitude - uint32_t(kEscapeMagnitude) + 1;  // <= 2^31 - 8, so n <= 30
  const int n = golomb_length(m1);
  encode_symbol(e, escape_[size_t(ctx)], n < 15 ? n : 15);
  if (n >= 15) e.put_bits(uint32_t(n - 15), 4);
  e.put_bits(m1 - (uint32_t(1) << n), n);
  e.put_bits(value < 0 ? 1 : 0, 1);
}

void ResidualCoder::adapt(int32_t value, int ctx) {
  const uint32_t magnitude = magnitude_of(value);
  if (magnitude < uint32_t(kEscapeMagnitude)) {
    main_[size_t(ctx)].update(symbol_of(value));
    return;
  }
  main_[size_t(ctx)].update(kEscapeSymbol);
  const int n = golomb_length(magnitude - uint32_t(kEscapeMagnitude) + 1);
  escape_[size_t(ctx)].update(n < 15 ? n : 15);
}

int32_t ResidualCoder::decode_escape(RansDecoder& d, int ctx) {
  int n = decode_symbol(d, escape_[size_t(ctx)]);
  if (n == 15) n += int(d.decode_bits(4));  // n <= 30 = kMaxGolombLength
  const uint64_t m1 = (uint64_t(1) << n) | d.decode_bits(n);
  const uint64_t magnitude = m1 - 1 + uint64_t(kEscapeMagnitude);
  const bool negative = d.decode_bits(1) != 0;
  if (magnitude > uint64_t(kMaxResidual)) {
    d.mark_corrupt();
    return 0;
  }
  return negative ? -int32_t(magnitude) : int32_t(magnitude);
}

uint32_t ResidualCoder::escape_cost(int32_t value, int ctx) const {
  const uint32_t m1 = magnitude_of(value) - uint32_t(kEscapeMagnitude) + 1;
  const int n = golomb_length(m1);
  const int s = n < 15 ? n : 15;
  return cost_[main_[size_t(ctx)].freq(kEscapeSymbol)] + cost_[escape_[size_t(ctx)].freq(s)] +
         256u * uint32_t(n + 1 + (n >= 15 ? 4 : 0));
}

}  // namespace strata
