// Adaptive rANS coder (range asymmetric numeral systems) with two interleaved 32-bit states,
// 16-bit renormalization and 15-bit probabilities.
//
// Why rANS and not a classic range coder: decoding a symbol is one mask, one multiply and one
// add on the state with no division, and symbols of a multi-symbol model are found without a
// branch per binary decision; two states decoded alternately let consecutive symbols overlap in
// the CPU. The price is on the encoder side: rANS codes in reverse, so the encoder records every
// symbol's (start, frequency) while its models adapt forwards and codes them backwards in
// finish().
//
// A symbol is an interval [start, start + freq) of [0, 2^15) with freq >= 1; the models that
// produce intervals live in symbol_model.h (the 16-symbol adaptive model), here (BitModel, an
// adaptive binary model) and as raw bits (equiprobable, up to 15 per symbol).
//
// Part of the frozen bitstream: spec/bitstream-entropy.md describes it byte for byte.
//
// Stream conventions:
// - A chunk holding no symbol is 0 bytes. Otherwise it starts with the two final encoder states
//   (4 bytes each, little-endian, state 0 first), followed by 16-bit little-endian words in the
//   order the decoder reads them. Its length is therefore even and at least 8.
// - Symbol i of a chunk (counting from 0) is coded with state i mod 2.
// - A valid chunk ends with both states back at their initial value L = 2^16 and every byte read.
//   The decoder never reads outside its buffer: a read past the end yields 0 and marks the
//   stream corrupt, as does a state outside [L, 2^32) or a model asked for an impossible value
//   (mark_corrupt()). Every call does bounded work, so garbage input cannot crash or hang it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace strata {

constexpr int kProbBits = 15;
constexpr uint32_t kProbOne = 1u << kProbBits;  // 32768
constexpr uint32_t kRansLow = 1u << 16;         // L: states live in [L, 2^32)
// Largest count of raw bits in one symbol (put_raw / decode_raw split longer values).
constexpr int kMaxRawBitsPerSymbol = 15;
// Largest count accepted by put_bits / decode_bits.
constexpr int kMaxDirectBits = 32;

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

// Raw fields are split into symbols of at most 15 bits, the first symbol taking count mod 15
// bits when that is not 0 (spec/bitstream-entropy.md). The width of the first symbol of a field
// of `count` bits (0 <= count <= 32); encoder and decoder both split by it.
constexpr int raw_first_symbol_bits(int count) {
  return count % kMaxRawBitsPerSymbol != 0 ? count % kMaxRawBitsPerSymbol : count < kMaxRawBitsPerSymbol ? count : kMaxRawBitsPerSymbol;
}

class RansEncoder {
 public:
  // Records the symbol [start, start + freq) of [0, 2^15). freq >= 1, start + freq <= 2^15
  // (the models guarantee it; checked in debug builds only: this is the encoder's hot path).
  void put(uint32_t start, uint32_t freq) { symbols_.push_back(uint32_t(start) | (uint32_t(freq) << 16)); }

  // Codes `bit` with model m and adapts m.
  void put_bit(BitModel& m, int bit) {
    if (bit)
      put(m.p, kProbOne - m.p);
    else
      put(0, m.p);
    m.update(bit);
  }

  // The low `count` bits of value as raw bits, most significant first, in symbols of at most 15
  // bits (the first symbol takes count mod 15 bits when that is not 0). 0 <= count <= 32 (throws
  // Error otherwise); bits above `count` must be zero.
  void put_bits(uint32_t value, int count);

  // Symbols recorded so far.
  size_t symbol_count() const { return symbols_.size(); }

  // Codes every recorded symbol and returns the chunk; the encoder is empty afterwards.
  std::vector<uint8_t> finish();

 private:
  std::vector<uint32_t> symbols_;  // start | freq << 16, in coding order
};

class RansDecoder {
 public:
  // Decodes from [data, data + size); the buffer must outlive the decoder. size may be 0 (a
  // chunk without symbols: any decode then marks the stream corrupt).
  RansDecoder(const uint8_t* data, size_t size) : ptr_(data), end_(data + size) {
    if (size == 0) return;  // states 0: the first symbol marks the stream corrupt
    if (size < 8 || (size & 1)) {
      corrupt_ = true;
      ptr_ = end_;
      return;
    }
    x_[0] = load32(ptr_);
    x_[1] = load32(ptr_ + 4);
    ptr_ += 8;
    corrupt_ = x_[0] < kRansLow || x_[1] < kRansLow;
  }

  // The slot of the next symbol: a value in [0, 2^15) that the model maps to its symbol.
  uint32_t slot() const { return x_[0] & (kProbOne - 1); }

  // Consumes the symbol [start, start + freq) that slot() fell in, and moves on to the next
  // symbol's state. Branch-free: the hot path of the codec.
  void advance(uint32_t start, uint32_t freq) {
    uint32_t x = freq * (x_[0] >> kProbBits) + slot() - start;
    // One 16-bit word at most: a valid state is >= L after the step above times 2^16.
    const bool refill = x < kRansLow;
    const bool available = end_ - ptr_ >= 2;
    const uint8_t* src = available ? ptr_ : kZeros;
    const uint32_t word = uint32_t(src[0]) | (uint32_t(src[1]) << 8);
    corrupt_ |= refill & !available;
    x = refill ? (x << 16) | word : x;
    ptr_ += (refill & available) ? 2 : 0;
    corrupt_ |= x < kRansLow;
    x_[0] = x_[1];
    x_[1] = x;
  }

  // Decodes one bit with model m and adapts m.
  int decode_bit(BitModel& m) {
    const int bit = slot() >= m.p;
    if (bit)
      advance(m.p, kProbOne - m.p);
    else
      advance(0, m.p);
    m.update(bit);
    return bit;
  }

  // Decodes `count` raw bits (put_bits). A count outside [0, 32] marks the stream corrupt.
  uint32_t decode_bits(int count) {
    if (count < 0 || count > kMaxDirectBits) {
      corrupt_ = true;
      return 0;
    }
    uint32_t value = 0;
    for (int left = count, n = raw_first_symbol_bits(count); left > 0; left -= n, n = kMaxRawBitsPerSymbol) {
      const uint32_t shift = uint32_t(kProbBits - n);
      const uint32_t v = slot() >> shift;
      advance(v << shift, 1u << shift);
      value = (value << n) | v;
    }
    return value;
  }

  // True once the stream has proved truncated or corrupt.
  bool overrun() const { return corrupt_; }

  // True when the chunk ended as a valid one must: every byte read and both states at L.
  // (A chunk without symbols is finished from the start.)
  bool finished() const {
    return !corrupt_ && ptr_ == end_ && ((x_[0] == kRansLow && x_[1] == kRansLow) || (x_[0] == 0 && x_[1] == 0));
  }

  // For models built on the coder: records that a decoded value was impossible.
  void mark_corrupt() { corrupt_ = true; }

 private:
  static uint32_t load32(const uint8_t* p) {
    return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
  }
  static constexpr uint8_t kZeros[2] = {0, 0};

  const uint8_t* ptr_;
  const uint8_t* end_;
  uint32_t x_[2] = {0, 0};
  bool corrupt_ = false;
};

}  // namespace strata
