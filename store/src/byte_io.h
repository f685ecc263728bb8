#pragma once

// Little-endian writing and bounds-checked reading of the forest file's fixed-width fields
// (docs/format.md). A read past the end yields zeros and clears ok(): callers check once at the
// end instead of after every field, and never read outside the buffer.

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/varint.h"

namespace spherelet {

// zlib's CRC-32 of b, in pieces of 1 GiB (zlib takes a uInt length).
inline uint32_t crc(std::span<const uint8_t> b) {
  uLong c = crc32(0L, Z_NULL, 0);
  size_t pos = 0;
  while (pos < b.size()) {
    const size_t n = std::min<size_t>(b.size() - pos, size_t{1} << 30);
    c = crc32(c, b.data() + pos, static_cast<uInt>(n));
    pos += n;
  }
  return static_cast<uint32_t>(c);
}

class ByteWriter {
 public:
  void u8(uint8_t v) { bytes_.push_back(v); }
  void u32(uint32_t v) { put(v); }
  void u64(uint64_t v) { put(v); }
  void f32(float v) { put(std::bit_cast<uint32_t>(v)); }
  void f64(double v) { put(std::bit_cast<uint64_t>(v)); }
  void varint(uint64_t v) { put_varint(v, bytes_); }
  void str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  std::vector<uint8_t> take() { return std::move(bytes_); }

 private:
  template <typename T>
  void put(T v) {
    for (size_t i = 0; i < sizeof(T); ++i) bytes_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::vector<uint8_t> bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const uint8_t> b) : b_(b) {}
  uint8_t u8() { return get<uint8_t>(); }
  uint32_t u32() { return get<uint32_t>(); }
  uint64_t u64() { return get<uint64_t>(); }
  float f32() { return std::bit_cast<float>(get<uint32_t>()); }
  double f64() { return std::bit_cast<double>(get<uint64_t>()); }
  uint64_t varint() {
    uint64_t v = 0;
    if (ok_ && !get_varint(b_, pos_, v)) ok_ = false;
    return ok_ ? v : 0;
  }
  std::string str() {
    const uint32_t n = u32();
    if (!ok_ || n > b_.size() - pos_) {
      ok_ = false;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(b_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  bool ok() const { return ok_; }
  bool at_end() const { return pos_ == b_.size(); }
  size_t remaining() const { return b_.size() - pos_; }

 private:
  template <typename T>
  T get() {
    if (!ok_ || sizeof(T) > b_.size() - pos_) {
      ok_ = false;
      return 0;
    }
    T v = 0;
    for (size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(T{b_[pos_ + i]} << (8 * i));
    pos_ += sizeof(T);
    return v;
  }
  std::span<const uint8_t> b_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace spherelet
