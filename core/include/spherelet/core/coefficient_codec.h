#pragma once

// The packing of one patch's quantized wavelet coefficients (docs/design.md, "Patches";
// docs/format.md): the integers q_i = round(gamma_i / quantum), in canonical order, written as
// pairs (run of zeros before the value, the value), both as base-128 varints, the value zigzag-
// encoded as in protobuf's sint64. A patch of n coefficients with k non-zero ones is k pairs;
// trailing zeros are implied by n, which travels beside the bytes.
//
// Decoding reads untrusted bytes (from the network or a damaged file): it returns an error, never
// throws, never reads past the buffer, and refuses runs past n.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace spherelet {

// Appends the packing of `q` to `out`.
void encode_coefficients(std::span<const int64_t> q, std::vector<uint8_t>& out);

// Decodes exactly n coefficients from `bytes` into `q` (resized to n). On malformed input
// (truncated varint, overlong varint, run past n, bytes left over) returns false and says why.
bool decode_coefficients(std::span<const uint8_t> bytes, size_t n, std::vector<int64_t>& q,
                         std::string* error);

}  // namespace spherelet
