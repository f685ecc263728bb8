#include "spherelet/core/coefficient_codec.h"

#include <gtest/gtest.h>

#include <random>

namespace spherelet {
namespace {

TEST(CoefficientCodec, RoundTripsRandomSparseIntegers) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<int64_t> q(rng() % 300);
    for (auto& v : q) {
      if (rng() % 3 == 0) v = static_cast<int64_t>(rng() % 100000) - 50000;
    }
    if (!q.empty() && trial % 5 == 0) q[0] = INT64_MIN + 1;
    std::vector<uint8_t> bytes;
    encode_coefficients(q, bytes);
    std::vector<int64_t> back;
    std::string error;
    ASSERT_TRUE(decode_coefficients(bytes, q.size(), back, &error)) << error;
    EXPECT_EQ(back, q);
  }
}

TEST(CoefficientCodec, AllZerosTakeNoBytes) {
  std::vector<uint8_t> bytes;
  encode_coefficients(std::vector<int64_t>(1000, 0), bytes);
  EXPECT_TRUE(bytes.empty());
}

TEST(CoefficientCodec, SmallValuesTakeTwoBytesEach) {
  std::vector<uint8_t> bytes;
  encode_coefficients(std::vector<int64_t>{1, -1, 63, -64}, bytes);
  EXPECT_EQ(bytes.size(), 8u);
}

TEST(CoefficientCodec, DecodeFailsWithTruncatedBuffer) {
  std::vector<uint8_t> bytes;
  encode_coefficients(std::vector<int64_t>{0, 0, 300000}, bytes);
  std::vector<int64_t> q;
  std::string error;
  for (size_t cut = 1; cut < bytes.size(); ++cut) {
    EXPECT_FALSE(decode_coefficients(std::span(bytes).first(cut), 3, q, &error)) << cut;
  }
}

TEST(CoefficientCodec, DecodeFailsWithRunPastTheEnd) {
  const std::vector<uint8_t> bytes = {5, 2};  // five zeros, then a value: needs 6 coefficients
  std::vector<int64_t> q;
  std::string error;
  EXPECT_FALSE(decode_coefficients(bytes, 5, q, &error));
  EXPECT_NE(error.find("past"), std::string::npos);
  EXPECT_TRUE(decode_coefficients(bytes, 6, q, &error));
}

TEST(CoefficientCodec, DecodeFailsWithOverlongVarint) {
  const std::vector<uint8_t> bytes(11, 0xff);
  std::vector<int64_t> q;
  EXPECT_FALSE(decode_coefficients(bytes, 100, q, nullptr));
}

TEST(CoefficientCodec, DecodeFailsWithExplicitZero) {
  const std::vector<uint8_t> bytes = {0, 0};
  std::vector<int64_t> q;
  EXPECT_FALSE(decode_coefficients(bytes, 4, q, nullptr));
}

TEST(CoefficientCodec, DecodeFailsWithValueIntoEmptyPatch) {
  const std::vector<uint8_t> bytes = {0, 2};
  std::vector<int64_t> q;
  EXPECT_FALSE(decode_coefficients(bytes, 0, q, nullptr));
}

}  // namespace
}  // namespace spherelet
