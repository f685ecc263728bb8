#include "spherelet/core/coefficient_codec.h"

#include "spherelet/core/varint.h"

namespace spherelet {
namespace {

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
