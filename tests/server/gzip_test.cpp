#include "spherelet/server/gzip.h"

#include <gtest/gtest.h>

#include <random>

namespace spherelet::server {
namespace {

TEST(AcceptsGzipTest, FollowsTokensAndQValues) {
  EXPECT_TRUE(accepts_gzip("gzip"));
  EXPECT_TRUE(accepts_gzip("deflate, gzip;q=0.5, br"));
  EXPECT_TRUE(accepts_gzip("GZip"));
  EXPECT_TRUE(accepts_gzip("x-gzip"));
  EXPECT_TRUE(accepts_gzip("*"));
  EXPECT_FALSE(accepts_gzip(""));
  EXPECT_FALSE(accepts_gzip("identity"));
  EXPECT_FALSE(accepts_gzip("br, deflate"));
  EXPECT_FALSE(accepts_gzip("gzip;q=0"));
  EXPECT_FALSE(accepts_gzip("gzip; q=0.000"));
  EXPECT_FALSE(accepts_gzip("*;q=0"));
  // An explicit gzip entry wins over the wildcard.
  EXPECT_FALSE(accepts_gzip("gzip;q=0, *"));
  EXPECT_TRUE(accepts_gzip("*;q=0, gzip"));
  EXPECT_FALSE(accepts_gzip("gzipx"));
}

TEST(GzipTest, RoundTripsAndShrinksRepetitiveData) {
  std::string data;
  for (int i = 0; i < 2000; ++i) data += "spherelet " + std::to_string(i % 17) + "\n";
  const std::string gz = gzip_compress(data);
  EXPECT_LT(gz.size(), data.size() / 4);
  EXPECT_EQ(static_cast<unsigned char>(gz[0]), 0x1f);  // the gzip magic, not zlib's
  EXPECT_EQ(static_cast<unsigned char>(gz[1]), 0x8b);
  std::string out;
  ASSERT_TRUE(gzip_decompress(gz, out));
  EXPECT_EQ(out, data);
}

TEST(GzipTest, EmptyInputIsAValidStream) {
  std::string out = "x";
  ASSERT_TRUE(gzip_decompress(gzip_compress(""), out));
  EXPECT_TRUE(out.empty());
}

TEST(GzipTest, DecompressRefusesTruncatedCorruptAndOversizedInput) {
  std::mt19937 rng(7);
  std::string data(100000, '\0');
  for (char& c : data) c = static_cast<char>(rng() % 4);
  const std::string gz = gzip_compress(data);
  std::string out;
  EXPECT_FALSE(gzip_decompress(gz.substr(0, gz.size() - 5), out));
  EXPECT_FALSE(gzip_decompress("not gzip at all", out));
  EXPECT_FALSE(gzip_decompress(gz + "trailing", out));
  EXPECT_FALSE(gzip_decompress(gz, out, 1000));
  EXPECT_TRUE(gzip_decompress(gz, out, data.size()));
}

TEST(GzipStreamTest, EachWriteInflatesOnItsOwnAndTheWholeIsOneStream) {
  GzipStream stream(1);
  const std::string a(5000, 'a'), b = "then something else";
  const std::string first = stream.write(a);
  const std::string second = stream.write(b);
  const std::string end = stream.finish();
  // Z_SYNC_FLUSH: the first piece alone already carries all of `a`.
  EXPECT_FALSE(first.empty());
  std::string out;
  ASSERT_TRUE(gzip_decompress(first + second + end, out));
  EXPECT_EQ(out, a + b);
  EXPECT_THROW(stream.write("late"), std::logic_error);
}

}  // namespace
}  // namespace spherelet::server
