#include "spherelet/core/varint.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace spherelet {
namespace {

// The bytes protobuf's documentation gives: 1 is 01, 150 is 96 01, 300 is ac 02; the largest
// value takes ten bytes, the tenth 01.
TEST(Varint, WritesProtobufsBytes) {
  auto bytes = [](uint64_t v) {
    std::vector<uint8_t> out;
    put_varint(v, out);
    return out;
  };
  EXPECT_EQ(bytes(0), std::vector<uint8_t>{0x00});
  EXPECT_EQ(bytes(1), std::vector<uint8_t>{0x01});
  EXPECT_EQ(bytes(150), (std::vector<uint8_t>{0x96, 0x01}));
  EXPECT_EQ(bytes(300), (std::vector<uint8_t>{0xac, 0x02}));
  const auto max = bytes(std::numeric_limits<uint64_t>::max());
  ASSERT_EQ(max.size(), 10u);
  EXPECT_EQ(max.back(), 0x01);
}

// Random values of every width read back, one after another in one buffer.
TEST(Varint, ReadsBackWhatItWrites) {
  std::mt19937_64 rng(7);
  std::vector<uint64_t> values;
  for (int bits = 0; bits <= 64; ++bits) {
    for (int k = 0; k < 20; ++k)
      values.push_back(bits == 64 ? rng() : (bits == 0 ? 0 : rng() >> (64 - bits)));
  }
  std::vector<uint8_t> out;
  for (uint64_t v : values) put_varint(v, out);
  size_t pos = 0;
  for (uint64_t v : values) {
    uint64_t got = 0;
    ASSERT_TRUE(get_varint(out, pos, got));
    EXPECT_EQ(got, v);
  }
  EXPECT_EQ(pos, out.size());
}

// A truncated varint, an eleventh byte, and a tenth byte past 64 bits are refused, with no read
// past the buffer.
TEST(Varint, RefusesTruncatedAndOverlongBytes) {
  uint64_t v = 0;
  size_t pos = 0;
  const std::vector<uint8_t> truncated = {0x96};
  EXPECT_FALSE(get_varint(truncated, pos, v));
  EXPECT_LE(pos, truncated.size());
  pos = 0;
  const std::vector<uint8_t> eleven(11, 0x80);
  EXPECT_FALSE(get_varint(eleven, pos, v));
  pos = 0;
  std::vector<uint8_t> past(9, 0xff);
  past.push_back(0x02);
  EXPECT_FALSE(get_varint(past, pos, v));
  pos = 0;
  const std::vector<uint8_t> empty;
  EXPECT_FALSE(get_varint(empty, pos, v));
}

// Zigzag interleaves the signs (0, -1, 1, -2, 2 ...) and inverts exactly, the extremes included.
TEST(Varint, ZigzagInterleavesTheSigns) {
  EXPECT_EQ(zigzag(0), 0u);
  EXPECT_EQ(zigzag(-1), 1u);
  EXPECT_EQ(zigzag(1), 2u);
  EXPECT_EQ(zigzag(-2), 3u);
  EXPECT_EQ(zigzag(std::numeric_limits<int64_t>::max()), std::numeric_limits<uint64_t>::max() - 1);
  EXPECT_EQ(zigzag(std::numeric_limits<int64_t>::min()), std::numeric_limits<uint64_t>::max());
  for (int64_t v : {int64_t{0}, int64_t{-1}, int64_t{12345}, int64_t{-98765},
                    std::numeric_limits<int64_t>::max(), std::numeric_limits<int64_t>::min()})
    EXPECT_EQ(unzigzag(zigzag(v)), v);
}

}  // namespace
}  // namespace spherelet
