#include "spherelet/core/coefficient_codec.h"

namespace spherelet {
namespace {

void put_varint(uint64_t v, std::vector<uint8_t>& out) {
  while (v >= 0x80) {
    out.push_back(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<uint8_t>(v));
}

// Protobuf's zigzag: small magnitudes of either sign take few bytes.
uint64_t zigzag(int64_t v) {
  return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63);
}
int64_t unzigzag(uint64_t u) {
  return static_cast<int64_t>(u >> 1) ^ -static_cast<int64_t>(u & 1);
}

// Reads one varint at bytes[pos]; false if truncated or longer than 10 bytes / 64 bits.
bool get_varint(std::span<const uint8_t> bytes, size_t& pos, uint64_t& v) {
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

bool fail(std::string* error, const char* why) {
  if (error) *error = why;
  return false;
}

}  // namespace

void encode_coefficients(std::span<const int64_t> q, std::vector<uint8_t>& out) {
  uint64_t run = 0;
  for (int64_t v : q) {
    if (v == 0) {
      ++run;
      continue;
    }
    put_varint(run, out);
    put_varint(zigzag(v), out);
    run = 0;
  }
}

bool decode_coefficients(std::span<const uint8_t> bytes, size_t n, std::vector<int64_t>& q,
                         std::string* error) {
  q.assign(n, 0);
  size_t pos = 0, i = 0;
  while (pos < bytes.size()) {
    uint64_t run = 0, value = 0;
    if (!get_varint(bytes, pos, run)) return fail(error, "truncated or overlong zero run");
    if (i >= n || run >= n - i) return fail(error, "a zero run goes past the patch's coefficients");
    i += run;
    if (!get_varint(bytes, pos, value)) return fail(error, "truncated or overlong coefficient");
    if (value == 0) return fail(error, "an explicit zero coefficient (not canonical)");
    q[i++] = unzigzag(value);
  }
  return true;
}

}  // namespace spherelet
