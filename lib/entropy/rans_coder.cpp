// RansEncoder: raw bits and the backwards coding pass.
#include "entropy/rans_coder.h"

#include <utility>

#include "common/error.h"

namespace strata {

constexpr uint8_t RansDecoder::kZeros[2];

void RansEncoder::put_bits(uint32_t value, int count) {
  require(count >= 0 && count <= kMaxDirectBits, "rANS encoder: raw bit count outside 0..32");
  for (int left = count, n = raw_first_symbol_bits(count); left > 0; left -= n, n = kMaxRawBitsPerSymbol) {
    const uint32_t v = uint32_t((uint64_t(value) >> (left - n)) & ((uint64_t(1) << n) - 1));
    const uint32_t shift = uint32_t(kProbBits - n);
    put(v << shift, 1u << shift);
  }
}

std::vector<uint8_t> RansEncoder::finish() {
  std::vector<uint32_t> symbols;
  std::swap(symbols, symbols_);
  if (symbols.empty()) return {};
  // Backwards: symbol i with state i mod 2. Before coding a symbol of frequency f, the state is
  // brought below f * 2^17 by emitting its low 16 bits, so that it stays below 2^32 after coding
  // and the decoder, reading that word right after decoding the symbol, gets the state back.
  uint32_t x[2] = {kRansLow, kRansLow};
  std::vector<uint16_t> words;
  words.reserve(symbols.size() / 2 + 4);
  for (size_t i = symbols.size(); i-- > 0;) {
    const uint32_t start = symbols[i] & 0xFFFFu, freq = symbols[i] >> 16;
    uint32_t& s = x[i & 1];
    if (s >= (freq << 17)) {
      words.push_back(uint16_t(s & 0xFFFFu));
      s >>= 16;
    }
    s = ((s / freq) << kProbBits) + (s % freq) + start;
  }
  std::vector<uint8_t> out;
  out.reserve(8 + 2 * words.size());
  for (uint32_t v : {x[0], x[1]})
    for (int b = 0; b < 4; ++b) out.push_back(uint8_t(v >> (8 * b)));
  for (size_t i = words.size(); i-- > 0;) {
    out.push_back(uint8_t(words[i] & 0xFF));
    out.push_back(uint8_t(words[i] >> 8));
  }
  return out;
}

}  // namespace strata
