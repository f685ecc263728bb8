#include "spherelet/core/hashing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace spherelet {
namespace {

TEST(Hashing, Mix64SpreadsNeighbouringKeysAndIsInjectiveOnThem) {
  std::set<uint64_t> out;
  for (uint64_t k = 0; k < 100000; ++k) out.insert(mix64(k));
  EXPECT_EQ(out.size(), 100000u);
  // One flipped input bit flips about half of the output bits.
  int flipped = 0;
  for (int b = 0; b < 64; ++b) flipped += std::popcount(mix64(12345) ^ mix64(12345 ^ (1ULL << b)));
  EXPECT_GT(flipped, 64 * 24);
  EXPECT_LT(flipped, 64 * 40);
}

TEST(Hashing, FibonacciSlotStaysInItsTableAndUsesAllOfIt) {
  std::set<uint64_t> slots;
  for (uint64_t k = 0; k < 4096; ++k) {
    const uint64_t s = fibonacci_slot(k << 40, 10);  // keys differing only in high bits
    ASSERT_LT(s, 1024u);
    slots.insert(s);
  }
  EXPECT_EQ(slots.size(), 1024u);
  EXPECT_EQ(fibonacci_slot(987654321, 0), 0u);
}

TEST(Hashing, PositionsAreNamedByTheirBits) {
  const Vec3 a{0.1, 0.2, 0.3};
  const Vec3 b{0.1, 0.2, 0.3};
  EXPECT_TRUE(same_bits(a, b));
  EXPECT_EQ(position_hash(a), position_hash(b));
  const Vec3 c{0.1, 0.2, std::nextafter(0.3, 1.0)};
  EXPECT_FALSE(same_bits(a, c));
  EXPECT_NE(position_hash(a), position_hash(c));
  EXPECT_FALSE(same_bits({0.0, 0, 0}, {-0.0, 0, 0}));  // == would call these equal
}

}  // namespace
}  // namespace spherelet
