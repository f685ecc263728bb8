#pragma once

// The hashes of the project's open-addressing tables and direct-mapped caches, in one place.
//
// - mix64: splitmix64's finaliser, a bijection of 64 bits whose every output bit depends on every
//   input bit; for keys whose low bits alone say little (triangle ids differ above their sentinel).
// - fibonacci_slot: the top `bits` bits of key * 2^64 / phi (Knuth's multiplicative hashing), the
//   slot of a direct-mapped cache of 2^bits entries.
// - position_hash / same_bits: vertices are named by their positions' bits (the sparse forests
//   compute every vertex with the dense forest's arithmetic, so equal vertices have equal bits).

#include <bit>
#include <cstdint>

#include "spherelet/core/vec3.h"

namespace spherelet {

constexpr uint64_t mix64(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// REQUIRES: 0 <= bits <= 64 (0: the one slot 0).
constexpr uint64_t fibonacci_slot(uint64_t key, int bits) {
  return bits == 0 ? 0 : (key * 0x9e3779b97f4a7c15ULL) >> (64 - bits);
}

inline uint64_t position_hash(const Vec3& p) {
  return mix64(std::bit_cast<uint64_t>(p.x) ^
               mix64(std::bit_cast<uint64_t>(p.y) ^ mix64(std::bit_cast<uint64_t>(p.z))));
}

// Bitwise equality: the same vertex has the same bits wherever it is computed (and unlike ==,
// it tells -0 from +0, never matching two different computations by accident).
inline bool same_bits(const Vec3& a, const Vec3& b) {
  return std::bit_cast<uint64_t>(a.x) == std::bit_cast<uint64_t>(b.x) &&
         std::bit_cast<uint64_t>(a.y) == std::bit_cast<uint64_t>(b.y) &&
         std::bit_cast<uint64_t>(a.z) == std::bit_cast<uint64_t>(b.z);
}

}  // namespace spherelet
