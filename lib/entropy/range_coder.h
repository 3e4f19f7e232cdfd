// Binary adaptive range coder (LZMA "rc" style): 32-bit range, 64-bit low with carry propagation,
// 15-bit adaptive bit probabilities and equiprobable "direct" bits.
//
// This is part of the frozen bitstream; spec/bitstream-entropy.md describes it byte for byte and
// any change here must change the spec (and the golden bytes test) with it.
//
// Stream conventions, chosen to keep small chunks small:
// - The leading byte LZMA always writes (it is provably 0) is not stored.
// - finish() writes only as many bytes as needed to pin a value inside the final interval; the
//   decoder reads 0x00 for every byte past the end. An empty stream is 0 bytes.
// - A valid stream never makes the decoder consume more than 4 padding bytes, and the decoder's
//   code value always stays below its range. Either violation marks the stream corrupt; so does a
//   model that decodes an impossible value (RangeDecoder::mark_corrupt()). The caller checks
//   overrun() after a chunk and throws; the decoder itself never throws, never reads outside its
//   buffer, and every call does bounded work, so garbage input cannot crash or hang it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace strata {

// Probability precision and adaptation rate of every adaptive bit. A model adapts fast while it is
// young and slower as it has seen more bits: shift 2 for its first 8 updates, 3 for the next 8,
// ... 6 from its 33rd update on (the spec gives the measurements: a fixed shift 5 was 1% larger
// on Cow, a fixed shift 6 learnt too slowly in short contexts).
constexpr int kProbBits = 15;
constexpr uint32_t kProbOne = 1u << kProbBits;  // 32768
constexpr int kFirstShift = 2;
constexpr int kLastShift = 6;
constexpr int kUpdatesPerShift = 8;
constexpr uint8_t kWarmUpUpdates = (kLastShift - kFirstShift) * kUpdatesPerShift;  // 32
// Largest count accepted by encode_direct / decode_direct.
constexpr int kMaxDirectBits = 32;

// An adaptive binary model: p is the probability of a 0 bit in units of 1/32768, updates the
// number of updates so far (saturating at kWarmUpUpdates).
// Invariant: the update rule keeps p in [63, 32705], so both bits always have a nonzero range.
struct BitModel {
  uint16_t p = kProbOne / 2;
  uint8_t updates = 0;

  // The one update rule, shared by encoder and decoder.
  void update(int bit) {
    const int shift = kFirstShift + updates / kUpdatesPerShift;
    updates = uint8_t(updates + (updates < kWarmUpUpdates));
    if (bit)
      p = uint16_t(p - (p >> shift));
    else
      p = uint16_t(p + ((kProbOne - p) >> shift));
  }
};

class RangeEncoder {
 public:
  RangeEncoder() = default;

  // Codes one bit (0 or 1) with model m and adapts m.
  void encode_bit(BitModel& m, int bit) {
    uint32_t bound = (range_ >> kProbBits) * m.p;
    if (bit) {
      low_ += bound;
      range_ -= bound;
    } else {
      range_ = bound;
    }
    m.update(bit);
    while (range_ < kTop) {
      range_ <<= 8;
      shift_low();
    }
  }

  // Codes the low `count` bits of value, most significant first, each with probability 1/2.
  // 0 <= count <= kMaxDirectBits (throws Error otherwise); bits above `count` must be zero.
  void encode_direct(uint32_t value, int count);

  // Terminates the stream and returns it. The encoder is reset to empty afterwards.
  std::vector<uint8_t> finish();

  // Bytes the stream holds so far (written plus pending); finish() adds at most 4 more.
  size_t bytes_so_far() const { return out_.size() + size_t(cache_size_) - (first_ ? 1 : 0); }

 private:
  static constexpr uint32_t kTop = 1u << 24;
  void shift_low();

  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;  // pending bytes: the cache byte plus cache_size_ - 1 bytes 0xFF
  bool first_ = true;        // the first byte LZMA would write is always 0 and is dropped
  std::vector<uint8_t> out_;
};

class RangeDecoder {
 public:
  // Decodes from [data, data + size); the buffer must outlive the decoder. size may be 0.
  RangeDecoder(const uint8_t* data, size_t size) : begin_(data), ptr_(data), end_(data + size) {
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  }

  // Decodes one bit with model m and adapts m. Branch-light: the hot path of the codec.
  int decode_bit(BitModel& m) {
    uint32_t bound = (range_ >> kProbBits) * m.p;
    int bit = code_ >= bound;
    uint32_t mask = 0u - uint32_t(bit);
    code_ -= bound & mask;
    range_ = bit ? range_ - bound : bound;
    m.update(bit);
    if (range_ < kTop) normalize();
    return bit;
  }

  // Decodes `count` equiprobable bits, most significant first. A count outside
  // [0, kMaxDirectBits] marks the stream corrupt and returns 0.
  // Inline (like decode_bit) so that a decoder copied into a local stays in registers.
  uint32_t decode_direct(int count) {
    if (count < 0 || count > kMaxDirectBits) {
      corrupt_ = true;
      return 0;
    }
    uint32_t value = 0;
    for (int i = 0; i < count; ++i) {
      range_ >>= 1;
      uint32_t bit = code_ >= range_;
      code_ -= range_ & (0u - bit);
      value = (value << 1) | bit;
      if (range_ < kTop) normalize();
    }
    return value;
  }

  // True once the stream has proved truncated or corrupt: more than 4 bytes of zero padding
  // were consumed, the code value left the range, or mark_corrupt() was called.
  bool overrun() const { return corrupt_ || padding_ > 4 || code_ >= range_; }

  // For models built on the coder: records that a decoded value was impossible.
  void mark_corrupt() { corrupt_ = true; }

  // Bytes of the buffer consumed so far (including the 4 bytes of look-ahead, excluding padding).
  size_t bytes_consumed() const { return size_t(ptr_ - begin_); }

 private:
  static constexpr uint32_t kTop = 1u << 24;

  uint32_t next_byte() {
    if (ptr_ < end_) return *ptr_++;
    if (padding_ <= 4) ++padding_;  // saturates: overrun() only needs "more than 4"
    return 0;
  }
  void normalize() {
    // A valid stream keeps code < range; shifting would lose the evidence, so record it here.
    corrupt_ |= code_ >= range_;
    do {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    } while (range_ < kTop);
  }

  const uint8_t* begin_;
  const uint8_t* ptr_;
  const uint8_t* end_;
  uint32_t range_ = 0xFFFFFFFFu;
  uint32_t code_ = 0;
  uint32_t padding_ = 0;
  bool corrupt_ = false;
};

}  // namespace strata
