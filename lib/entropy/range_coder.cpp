// RangeEncoder / RangeDecoder: the parts that are not on the per-bit hot path.
#include "entropy/range_coder.h"

#include <utility>

#include "common/error.h"

namespace strata {

// LZMA's byte output with carry propagation: the top byte of low cannot be written while it is
// 0xFF (a later carry could still turn it into 0x00 and bump the byte before it), so it is
// counted in cache_size_ and written once a byte below 0xFF or a carry settles it.
void RangeEncoder::shift_low() {
  if (uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    uint8_t carry = uint8_t(low_ >> 32);
    uint8_t byte = cache_;
    do {
      // The very first byte is the integer part of a code value in [0, 1): always 0, not stored.
      if (first_)
        first_ = false;
      else
        out_.push_back(uint8_t(byte + carry));
      byte = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = uint8_t(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::encode_direct(uint32_t value, int count) {
  require(count >= 0 && count <= kMaxDirectBits, "range coder: direct bit count out of range 0..32");
  require(count == 32 || (value >> count) == 0, "range coder: direct value has bits above its count");
  for (int i = count - 1; i >= 0; --i) {
    range_ >>= 1;
    if ((value >> i) & 1u) low_ += range_;
    if (range_ < kTop) {
      range_ <<= 8;
      shift_low();
    }
  }
}

std::vector<uint8_t> RangeEncoder::finish() {
  // Pick the value in [low, low + range) with the most trailing zero bytes; the decoder pads
  // with zeros, so those bytes need not be stored. n = 4 (value = low) always fits.
  int n = 0;
  for (; n < 4; ++n) {
    uint64_t unit = uint64_t(1) << (32 - 8 * n);
    uint64_t value = (low_ + unit - 1) & ~(unit - 1);
    if (value - low_ < range_) {
      low_ = value;
      break;
    }
  }
  // n significant bytes plus one shift whose top byte is 0, which settles everything pending.
  for (int i = 0; i <= n; ++i) shift_low();
  std::vector<uint8_t> result = std::move(out_);
  *this = RangeEncoder();
  return result;
}

}  // namespace strata
