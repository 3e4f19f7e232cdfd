// Static-table rANS: table normalization and coding, the backwards coding pass, CRC-32.
#include "entropy/static_rans.h"

#include <array>

#include "common/error.h"
#include "entropy/cost_model.h"

namespace strata {

constexpr uint8_t StaticRansDecoder::kZeros[2];

StaticTable normalize_weights(const uint32_t weight[kTableSymbols]) {
  uint64_t total = 0;
  for (int s = 0; s < kTableSymbols; ++s) total += weight[s];
  uint32_t f[kTableSymbols];
  uint32_t sum = 0;
  int largest = 0;
  for (int s = 0; s < kTableSymbols; ++s) {
    f[s] = 0;
    if (weight[s] != 0 && total != 0) {
      const uint64_t v = uint64_t(weight[s]) * kTableTotal / total;
      f[s] = v == 0 ? 1u : uint32_t(v);
    }
    sum += f[s];
    if (f[s] > f[largest]) largest = s;
  }
  StaticTable t;
  if (sum == 0) return t;  // unused: symbol 0 takes everything
  // At most 16 symbols are raised to 1, so the largest keeps more than 4096 / 16 - 16 > 0.
  f[largest] = uint32_t(int64_t(f[largest]) + int64_t(kTableTotal) - int64_t(sum));
  uint32_t c = 0;
  for (int s = 0; s < kTableSymbols; ++s) {
    t.cdf[s] = uint16_t(c);
    c += f[s];
  }
  t.cdf[kTableSymbols] = uint16_t(c);
  return t;
}

void BitWriter::put(uint32_t value, int count) {
  if (count == 0) return;
  acc_ |= uint64_t(value & (count == 32 ? 0xFFFFFFFFu : ((1u << count) - 1))) << bits_;
  bits_ += count;
  while (bits_ >= 8) {
    bytes_.push_back(uint8_t(acc_));
    acc_ >>= 8;
    bits_ -= 8;
  }
}

void BitWriter::put_gamma(uint32_t value) {
  int n = 0;
  while ((value >> (n + 1)) != 0) ++n;
  put(0, n);
  put(1, 1);
  put(value & ((1u << n) - 1), n);  // low n bits, least significant first
}

std::vector<uint8_t> BitWriter::finish() {
  if (bits_ > 0) bytes_.push_back(uint8_t(acc_));
  acc_ = 0;
  bits_ = 0;
  std::vector<uint8_t> out;
  out.swap(bytes_);
  return out;
}

uint32_t BitReader::get(int count) {
  uint32_t v = 0;
  for (int i = 0; i < count; ++i, ++pos_) {
    if (pos_ >= size_ * 8) {
      overrun_ = true;
      continue;
    }
    v |= uint32_t((data_[pos_ >> 3] >> (pos_ & 7)) & 1) << i;
  }
  return v;
}

uint32_t BitReader::get_gamma() {
  int n = 0;
  while (get(1) == 0) {
    if (++n > 31 || overrun_) {
      overrun_ = true;
      return 0;
    }
  }
  return (1u << n) | get(n);
}

namespace {

int bit_length(uint32_t v) {
  int n = 0;
  while (v >> n) ++n;
  return n;
}
uint32_t gamma_bits(uint32_t v) { return uint32_t(2 * bit_length(v) - 1); }

uint32_t table_bits(const uint32_t w[kTableSymbols]) {
  int last = 0;
  for (int s = 0; s < kTableSymbols; ++s)
    if (w[s]) last = s;
  uint32_t bits = 1 + 4 + gamma_bits(w[last]);
  for (int s = 0; s < last; ++s) bits += gamma_bits(w[s] + 1);
  return bits;
}

}  // namespace

uint32_t table_cost_q8(uint32_t f) { return freq_cost_q8(f << (kProbBits - kTableBits)); }

void choose_weights(const uint32_t count[kTableSymbols], uint32_t weight[kTableSymbols]) {
  uint64_t n = 0;
  for (int s = 0; s < kTableSymbols; ++s) n += count[s];
  for (int s = 0; s < kTableSymbols; ++s) weight[s] = 0;
  if (n == 0) return;
  uint64_t best = ~uint64_t(0);
  for (int scale = 0; scale <= kTableBits; ++scale) {
    uint32_t w[kTableSymbols];
    for (int s = 0; s < kTableSymbols; ++s) {
      const uint64_t q = count[s] == 0 ? 0 : ((uint64_t(count[s]) << scale) + n / 2) / n;
      w[s] = count[s] == 0 ? 0 : q == 0 ? 1u : uint32_t(q);
    }
    const StaticTable t = normalize_weights(w);
    uint64_t cost = uint64_t(table_bits(w)) * 256;
    for (int s = 0; s < kTableSymbols; ++s)
      if (count[s]) cost += uint64_t(count[s]) * table_cost_q8(t.freq(s));
    if (cost < best) {
      best = cost;
      for (int s = 0; s < kTableSymbols; ++s) weight[s] = w[s];
    }
    if ((uint64_t(1) << scale) > 2 * n) break;  // finer scales only repeat the counts
  }
}

void write_table(BitWriter& w, const uint32_t weight[kTableSymbols]) {
  int last = -1;
  for (int s = 0; s < kTableSymbols; ++s)
    if (weight[s]) last = s;
  w.put(last >= 0 ? 1 : 0, 1);
  if (last < 0) return;
  w.put(uint32_t(last), 4);
  for (int s = 0; s < last; ++s) w.put_gamma(weight[s] + 1);
  w.put_gamma(weight[last]);
}

bool read_table(BitReader& r, uint32_t weight[kTableSymbols]) {
  for (int s = 0; s < kTableSymbols; ++s) weight[s] = 0;
  if (r.get(1) == 0) return false;
  const int last = int(r.get(4));
  for (int s = 0; s < last; ++s) weight[s] = r.get_gamma() - 1;
  weight[last] = r.get_gamma();
  bool valid = weight[last] != 0;
  for (int s = 0; s <= last; ++s) valid &= weight[s] <= kMaxTableWeight;
  if (!valid) {
    r.fail();
    for (int s = 0; s < kTableSymbols; ++s) weight[s] = 0;
  }
  return true;
}

void StaticRansEncoder::put_bits(uint32_t value, int count) {
  require(count >= 0 && count <= 32, "rANS encoder: raw bit count outside 0..32");
  for (int left = count, n = static_raw_first_bits(count); left > 0; left -= n, n = kTableBits) {
    const uint32_t v = uint32_t((uint64_t(value) >> (left - n)) & ((uint64_t(1) << n) - 1));
    const uint32_t shift = uint32_t(kTableBits - n);
    put(v << shift, 1u << shift);
  }
}

std::vector<uint8_t> StaticRansEncoder::finish() {
  std::vector<uint32_t> symbols;
  symbols.swap(symbols_);
  uint32_t x[kRansStates] = {kStaticRansLow, kStaticRansLow, kStaticRansLow, kStaticRansLow};
  std::vector<uint16_t> words;
  words.reserve(symbols.size() / 2 + 4);
  for (size_t i = symbols.size(); i-- > 0;) {
    const uint32_t start = symbols[i] & 0xFFFFu, freq = symbols[i] >> 16;
    uint32_t& s = x[i % kRansStates];
    if (uint64_t(s) >= (uint64_t(freq) << (32 - kTableBits))) {  // keeps the state below 2^32 after coding
      words.push_back(uint16_t(s & 0xFFFFu));
      s >>= 16;
    }
    s = ((s / freq) << kTableBits) + (s % freq) + start;
  }
  std::vector<uint8_t> out;
  out.reserve(4 * kRansStates + 2 * words.size());
  for (uint32_t v : x)
    for (int b = 0; b < 4; ++b) out.push_back(uint8_t(v >> (8 * b)));
  for (size_t i = words.size(); i-- > 0;) {
    out.push_back(uint8_t(words[i] & 0xFF));
    out.push_back(uint8_t(words[i] >> 8));
  }
  return out;
}

void SymbolLog::residual(int32_t value, uint32_t main_table, uint32_t escape_table) {
  const uint32_t magnitude = value < 0 ? uint32_t(0) - uint32_t(value) : uint32_t(value);
  if (magnitude < uint32_t(kEscapeMagnitude)) {
    symbol(main_table, value > 0 ? 2 * value - 1 : -2 * value);
    return;
  }
  symbol(main_table, kEscapeSymbol);
  const uint32_t m1 = magnitude - uint32_t(kEscapeMagnitude) + 1;  // <= 2^31 - 8: n <= 30
  int n = 0;
  while ((m1 >> (n + 1)) != 0) ++n;
  symbol(escape_table, n < 15 ? n : 15);
  if (n >= 15) bits(uint32_t(n - 15), 4);
  bits(m1 - (uint32_t(1) << n), n);
  bits(value < 0 ? 1 : 0, 1);
}

void SymbolLog::count(std::vector<uint32_t>& counts) const {
  for (size_t i = 0; i < events_.size(); ++i) {
    if (events_[i] & kRawEvent) {
      ++i;
      continue;
    }
    ++counts[events_[i]];  // table * 16 + symbol
  }
}

std::vector<uint8_t> SymbolLog::code(const std::vector<StaticTable>& tables) const {
  StaticRansEncoder e;
  for (size_t i = 0; i < events_.size(); ++i) {
    const uint32_t ev = events_[i];
    if (ev & kRawEvent) {
      e.put_bits(events_[++i], int(ev & 0xFF));
      continue;
    }
    e.put_symbol(tables[ev >> 4], int(ev & 15));
  }
  return e.finish();
}

namespace {
std::array<uint32_t, 256> make_crc_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
}  // namespace

uint32_t crc32(const uint8_t* data, size_t size) {
  static const std::array<uint32_t, 256> table = make_crc_table();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

}  // namespace strata
