// Fuzzes decode_coefficients, which reads a patch's packed gammas from the network or a damaged
// file (coefficient_codec.h): it must refuse bad bytes with a reason, never read past them, and
// whatever it accepts must encode back to bytes that decode to the same integers.

#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/coefficient_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  // The first two bytes give n, the coefficient count that travels beside the bytes: up to 4096
  // (a patch of band 3 has at most 20 x 4^3 x 3 / 2 = 1,920 gammas; larger n only slows runs).
  const size_t n = (size_t{data[0]} | size_t{data[1]} << 8) % 4097;
  const std::span<const uint8_t> bytes(data + 2, size - 2);
  std::vector<int64_t> q;
  std::string why;
  if (!spherelet::decode_coefficients(bytes, n, q, &why)) {
    if (why.empty()) std::abort();
    return 0;
  }
  if (q.size() != n) std::abort();
  std::vector<uint8_t> again;
  spherelet::encode_coefficients(q, again);
  std::vector<int64_t> q2;
  if (!spherelet::decode_coefficients(again, n, q2, &why) || q2 != q) std::abort();
  // The encoder is canonical, so its bytes are never longer than what was accepted.
  if (again.size() > bytes.size()) std::abort();
  return 0;
}
