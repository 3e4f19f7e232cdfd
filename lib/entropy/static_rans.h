// Static-table rANS (stream version 4): symbols of 16-symbol tables fixed per chunk segment, four
// interleaved 32-bit states, 16-bit renormalization and 12-bit probabilities.
//
// Why static tables: an adaptive model makes every symbol depend on every symbol before it (the
// decoder must update the model before it can decode the next one, and a frame cannot start
// before its predecessors are decoded). With tables fixed per segment, decoding a symbol is a
// compare against the table, one multiply and one add; and four states decoded in turn give the
// CPU four independent dependency chains. The price: the tables travel in the segment (a few
// bytes each, coded compactly below), and they cannot follow statistics that drift inside a
// segment.
//
// A table is 16 frequencies summing to 2^12, every symbol the encoder uses > 0. It is sent as
// "weights" q[s] (small integers, see write_table) from which encoder and decoder compute the
// same frequencies with normalize_weights() (integers only).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/portable.h"
#if STRATA_HAVE_SSE2
#include <emmintrin.h>
#endif

namespace strata {

constexpr int kEscapeSymbol = 15;
constexpr int32_t kEscapeMagnitude = 8;  // smallest |r| that needs the escape
// Exp-Golomb length n never exceeds this for |r| <= 2^31 - 1; a decoder seeing more is corrupt.
constexpr int kMaxGolombLength = 30;
constexpr int32_t kMaxResidual = 2147483647;  // |r| <= 2^31 - 1; INT32_MIN is not codable
// The residual of each symbol below the escape.
constexpr int32_t kSymbolResidual[kEscapeSymbol] = {0, 1, -1, 2, -2, 3, -3, 4, -4, 5, -5, 6, -6, 7, -7};

constexpr int kTableBits = 12;
constexpr uint32_t kTableTotal = 1u << kTableBits;  // 4096
constexpr int kTableSymbols = 16;
constexpr int kRansStates = 4;
constexpr uint32_t kStaticRansLow = 1u << 16;
// Largest weight a table may send (a corrupt table block is refused above it).
constexpr uint32_t kMaxTableWeight = 1u << 13;

// A static table: cdf[0] = 0, cdf[16] = 4096, symbol s is [cdf[s], cdf[s+1]). A table the
// segment does not use is symbol 0 with frequency 4096 (a conforming stream never decodes with
// it; a corrupt one gets bounded values and fails its checksum anyway).
struct StaticTable {
  alignas(16) uint16_t cdf[kTableSymbols + 1] = {0, 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096,
                                                 4096, 4096, 4096, 4096, 4096, 4096, 4096, 4096};

  uint32_t start(int s) const { return cdf[s]; }
  uint32_t freq(int s) const { return uint32_t(cdf[s + 1]) - cdf[s]; }

  // The symbol whose interval holds slot (0 <= slot < 4096): the number of i in 1..15 with
  // cdf[i] <= slot. Symbols of frequency 0 have empty intervals and are never found.
  int find(uint32_t slot) const {
#if STRATA_HAVE_SSE2
    const __m128i v = _mm_set1_epi16(int16_t(slot));
    const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cdf + 1));
    const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cdf + 9));
    // cdf values are <= 4096: signed 16-bit compares are exact. Lane 15 (cdf[16]) is 4096 > slot.
    const __m128i gt = _mm_packs_epi16(_mm_cmpgt_epi16(lo, v), _mm_cmpgt_epi16(hi, v));
    return trailing_zeros(uint32_t(_mm_movemask_epi8(gt)) | 0x8000u);
#else
    int s = 0;
    for (int i = 1; i < kTableSymbols; ++i) s += cdf[i] <= slot;
    return s;
#endif
  }
};

// Frequencies from weights (spec/bitstream-entropy.md): f[s] = 0 where w[s] = 0, else
// max(1, floor(w[s] * 4096 / W)) with W the sum of the weights; then the symbol with the largest f
// (the lowest such s) takes 4096 - sum(f). W = 0 (an unused table) gives f[0] = 4096.
StaticTable normalize_weights(const uint32_t weight[kTableSymbols]);

// Bit-level writer and reader of the table block (least significant bit first in each byte).
class BitWriter {
 public:
  void put(uint32_t value, int count);  // the low `count` bits (0..32) of value
  void put_gamma(uint32_t value);       // Elias gamma of value >= 1
  std::vector<uint8_t> finish();        // pads the last byte with zeros

 private:
  std::vector<uint8_t> bytes_;
  uint64_t acc_ = 0;
  int bits_ = 0;
};

class BitReader {
 public:
  BitReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint32_t get(int count);  // 0..32 bits; past the end reads zeros and sets overrun
  uint32_t get_gamma();     // 0 (and overrun) on a code longer than 32 bits
  bool overrun() const { return overrun_; }
  void fail() { overrun_ = true; }
  size_t bytes_used() const { return (pos_ + 7) / 8; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;  // in bits
  bool overrun_ = false;
};

// Table set coding: for each table in order, 1 bit "used"; a used table sends the index `last`
// of its last used symbol (4 bits), then gamma(w[s] + 1) for s < last and gamma(w[last]) (w[last]
// >= 1). The encoder picks, per table, the scale T (not sent) whose weights
// w[s] = counts ? max(1, round(count[s] * 2^T / N)) : 0 minimize table bits plus coded bits.
// choose_weights returns the weights for the counts (all zero for an unused table).
void choose_weights(const uint32_t count[kTableSymbols], uint32_t weight[kTableSymbols]);
void write_table(BitWriter& w, const uint32_t weight[kTableSymbols]);
// Reads one table; returns false for an unused table. Sets r's overrun on an invalid one.
bool read_table(BitReader& r, uint32_t weight[kTableSymbols]);

// Cost in 1/256 bits of a symbol of frequency f / 4096 (1 <= f <= 4096).
uint32_t table_cost_q8(uint32_t f);

class StaticRansEncoder {
 public:
  void put(uint32_t start, uint32_t freq) { symbols_.push_back(start | (freq << 16)); }
  void put_symbol(const StaticTable& t, int s) { put(t.start(s), t.freq(s)); }
  // `count` (0..32) raw bits, most significant first, in symbols of at most 12 bits (the first
  // takes count mod 12 bits when that is not 0).
  void put_bits(uint32_t value, int count);
  // The chunk: 4 final states (u32 each, state 0 first), then the 16-bit words in read order.
  std::vector<uint8_t> finish();

 private:
  std::vector<uint32_t> symbols_;
};

// Width of the first raw symbol of a field of `count` bits.
constexpr int static_raw_first_bits(int count) {
  return count % kTableBits != 0 ? count % kTableBits : count < kTableBits ? count : kTableBits;
}

class StaticRansDecoder {
 public:
  StaticRansDecoder() = default;
  StaticRansDecoder(const uint8_t* data, size_t size) : ptr_(data), end_(data + size), corrupt_(false) {
    if (size < 4 * kRansStates || (size & 1)) {
      corrupt_ = true;
      ptr_ = end_;
      return;
    }
    for (int i = 0; i < kRansStates; ++i) {
      x_[i] = uint32_t(ptr_[0]) | (uint32_t(ptr_[1]) << 8) | (uint32_t(ptr_[2]) << 16) | (uint32_t(ptr_[3]) << 24);
      corrupt_ |= x_[i] < kStaticRansLow;
      ptr_ += 4;
    }
  }

  uint32_t slot() const { return x_[0] & (kTableTotal - 1); }

  // Consumes [start, start + freq) (freq >= 1) and rotates to the next state.
  void advance(uint32_t start, uint32_t freq) {
    uint32_t x = freq * (x_[0] >> kTableBits) + slot() - start;
    const bool refill = x < kStaticRansLow;
    const bool available = end_ - ptr_ >= 2;
    const uint8_t* src = available ? ptr_ : kZeros;
    const uint32_t word = uint32_t(src[0]) | (uint32_t(src[1]) << 8);
    corrupt_ |= refill & !available;
    x = refill ? (x << 16) | word : x;
    ptr_ += (refill & available) ? 2 : 0;
    // (x >= L now: the states start >= L, so freq * (x_[0] >> 12) >= 16 before the refill.)
    x_[0] = x_[1];
    x_[1] = x_[2];
    x_[2] = x_[3];
    x_[3] = x;
  }

  // (Every table has an interval for every slot: normalize_weights gives an unused table all of
  // it in symbol 0.)
  int decode(const StaticTable& t) {
    const int s = t.find(slot());
    advance(t.start(s), t.freq(s));
    return s;
  }

  uint32_t decode_bits(int count) {
    if (count < 0 || count > 32) {
      corrupt_ = true;
      return 0;
    }
    uint32_t value = 0;
    for (int left = count, n = static_raw_first_bits(count); left > 0; left -= n, n = kTableBits) {
      const uint32_t shift = uint32_t(kTableBits - n);
      const uint32_t v = slot() >> shift;
      advance(v << shift, 1u << shift);
      value = uint32_t((uint64_t(value) << n) | v);
    }
    return value;
  }

  bool overrun() const { return corrupt_; }
  bool finished() const {
    bool at_low = true;
    for (uint32_t x : x_) at_low &= x == kStaticRansLow;
    return !corrupt_ && ptr_ == end_ && at_low;
  }
  void mark_corrupt() { corrupt_ = true; }

 private:
  static constexpr uint8_t kZeros[2] = {0, 0};
  const uint8_t* ptr_ = nullptr;
  const uint8_t* end_ = nullptr;
  uint32_t x_[kRansStates] = {0, 0, 0, 0};
  bool corrupt_ = true;  // a decoder without data decodes nothing
};

// Residuals over static tables, as version 3 binarized them: |r| <= 7 one symbol of the
// context's main table (0 for 0, 2k - 1 for +k, 2k for -k); otherwise symbol 15, then with
// m = |r| - 8 and n = floor(log2(m + 1)) the symbol min(n, 15) of the escape table, n - 15 in 4
// raw bits when n >= 15, the low n bits of m + 1, and the sign (1: negative).
//
// The encoder logs a layer stream's symbols by table index while it codes, so that the tables
// can be built from the whole segment first (SymbolLog::count) and the symbols coded with them
// afterwards (SymbolLog::code).
class SymbolLog {
 public:
  void symbol(uint32_t table, int s) { events_.push_back((table << 4) | uint32_t(s)); }
  void bits(uint32_t value, int count) {
    events_.push_back(kRawEvent | uint32_t(count));
    events_.push_back(value);
  }
  void residual(int32_t value, uint32_t main_table, uint32_t escape_table);
  // Adds the symbol counts per table (counts[table][symbol]).
  void count(std::vector<uint32_t>& counts) const;
  // The rANS chunk of the logged symbols with these tables.
  std::vector<uint8_t> code(const std::vector<StaticTable>& tables) const;

 private:
  static constexpr uint32_t kRawEvent = 0x80000000u;
  std::vector<uint32_t> events_;
};

// The rest of a residual after its main symbol was the escape. Inline too: a call that takes
// the decoder's address would keep its states in memory over the whole layer.
inline int32_t decode_escape(StaticRansDecoder& d, const StaticTable& escape) {
  int n = d.decode(escape);
  if (n == 15) n += int(d.decode_bits(4));  // n <= 30
  const uint64_t m1 = (uint64_t(1) << n) | d.decode_bits(n);
  const uint64_t magnitude = m1 - 1 + uint64_t(kEscapeMagnitude);
  const bool negative = d.decode_bits(1) != 0;
  if (magnitude > uint64_t(kMaxResidual)) {
    d.mark_corrupt();
    return 0;
  }
  return negative ? -int32_t(magnitude) : int32_t(magnitude);
}

// Decodes a residual; on a value that cannot be one, marks d corrupt and returns 0. Inline: the
// decoder's hot path, so that the states stay in registers over a layer.
inline int32_t decode_residual(StaticRansDecoder& d, const StaticTable& main, const StaticTable& escape) {
  const int s = d.decode(main);
  return s != kEscapeSymbol ? kSymbolResidual[s] : decode_escape(d, escape);
}

// CRC-32 (ISO-HDLC / zlib: reflected polynomial 0xEDB88320, initial value and final xor
// 0xFFFFFFFF) of a byte range.
uint32_t crc32(const uint8_t* data, size_t size);

}  // namespace strata
