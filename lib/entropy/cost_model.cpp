// The encoder's cost model: the cost table and the escape's cost.
#include "entropy/cost_model.h"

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

ResidualCostModel::ResidualCostModel(int contexts) : cost_(cost_table().data()) {
  require(contexts >= 1, "residual cost model: need at least one context set");
  main_.resize(size_t(contexts));
  escape_.resize(size_t(contexts));
}

void ResidualCostModel::adapt(int32_t value, int ctx) {
  const uint32_t magnitude = magnitude_of(value);
  if (magnitude < uint32_t(kEscapeMagnitude)) {
    main_[size_t(ctx)].update(symbol_of(value));
    return;
  }
  main_[size_t(ctx)].update(kEscapeSymbol);
  const int n = golomb_length(magnitude - uint32_t(kEscapeMagnitude) + 1);
  escape_[size_t(ctx)].update(n < 15 ? n : 15);
}

uint32_t ResidualCostModel::escape_cost(int32_t value, int ctx) const {
  const uint32_t m1 = magnitude_of(value) - uint32_t(kEscapeMagnitude) + 1;
  const int n = golomb_length(m1);
  const int s = n < 15 ? n : 15;
  return cost_[main_[size_t(ctx)].freq(kEscapeSymbol)] + cost_[escape_[size_t(ctx)].freq(s)] +
         256u * uint32_t(n + 1 + (n >= 15 ? 4 : 0));
}

}  // namespace strata
