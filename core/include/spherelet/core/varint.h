#pragma once

// Base-128 varints, protobuf's encoding, the one the project writes integers of any size with: 7
// bits a byte, least significant first, the top bit set on every byte but the last. A value
// below 2^7 takes one byte, any 64-bit value at most ten. zigzag maps small magnitudes of either
// sign to small unsigned values (protobuf's sint64). Used by the coefficients' packing
// (coefficient_codec.h) and the part files (forest_part.h).
//
// Decoding reads untrusted bytes: it never reads past the buffer and refuses a varint that is
// truncated or longer than 64 bits.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace spherelet {

inline void put_varint(uint64_t v, std::vector<uint8_t>& out) {
  while (v >= 0x80) {
    out.push_back(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<uint8_t>(v));
}

// Reads one varint at bytes[pos] into v and moves pos past it; false (pos anywhere within the
// buffer) if it is truncated or longer than ten bytes or 64 bits.
inline bool get_varint(std::span<const uint8_t> bytes, size_t& pos, uint64_t& v) {
  v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (pos >= bytes.size()) return false;
    const uint8_t b = bytes[pos++];
    if (shift == 63 && b > 1) return false;
    v |= static_cast<uint64_t>(b & 0x7f) << shift;
    if (!(b & 0x80)) return true;
  }
  return false;
}

constexpr uint64_t zigzag(int64_t v) {
  return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63);
}
constexpr int64_t unzigzag(uint64_t u) {
  return static_cast<int64_t>(u >> 1) ^ -static_cast<int64_t>(u & 1);
}

}  // namespace spherelet
