#include "spherelet/server/wire.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace spherelet::server {
namespace {

PatchView sample_patch(const std::vector<uint8_t>& bytes) {
  PatchView p;
  p.id = *TriangleId::parse("07-03");
  p.first_level = 3;
  p.last_level = 4;
  p.coefficient_count = 40;
  p.coefficients = bytes;
  p.bound = 12.5;
  p.child_bounds = {0, 128, 255, 7};
  return p;
}

TEST(WireTest, PatchCarriesTheStoredBytesVerbatim) {
  const std::vector<uint8_t> bytes = {0x00, 0x03, 0x05, 0x81, 0x01};
  const spherelet::v1::Patch p = to_proto(sample_patch(bytes), 0.5);
  EXPECT_EQ(p.id(), TriangleId::parse("07-03")->raw());
  EXPECT_EQ(p.name(), "07-03");
  EXPECT_EQ(p.first_level(), 3);
  EXPECT_EQ(p.last_level(), 4);
  EXPECT_EQ(p.coefficient_count(), 40u);
  EXPECT_EQ(p.quantum(), 0.5);
  EXPECT_EQ(p.bound(), 12.5);
  EXPECT_EQ(p.coefficients(), std::string("\x00\x03\x05\x81\x01", 5));
  EXPECT_EQ(p.child_bounds(), std::string("\x00\x80\xff\x07", 4));
}

TEST(WireTest, DelimitedRecordsRoundTripAcrossVarintSizes) {
  std::string stream;
  const std::vector<size_t> sizes = {0, 1, 127, 128, 300, 20000};
  for (size_t n : sizes) append_delimited(std::string(n, 'x'), stream);
  EXPECT_EQ(static_cast<uint8_t>(stream[0]), 0);  // an empty record is one zero byte
  std::string_view rest = stream, record;
  for (size_t n : sizes) {
    ASSERT_TRUE(read_delimited(rest, record));
    EXPECT_EQ(record.size(), n);
  }
  EXPECT_TRUE(rest.empty());
  EXPECT_FALSE(read_delimited(rest, record));
}

TEST(WireTest, ReadDelimitedRefusesTruncatedRecordsAndLeavesThemUntouched) {
  std::string stream;
  append_delimited(std::string(300, 'y'), stream);
  std::string_view cut = std::string_view(stream).substr(0, 100), record;
  EXPECT_FALSE(read_delimited(cut, record));
  EXPECT_EQ(cut.size(), 100u);
  std::string_view lone = "\x80";  // a varint that never ends
  EXPECT_FALSE(read_delimited(lone, record));
  const std::string overlong(11, '\xff');
  std::string_view o = overlong;
  EXPECT_FALSE(read_delimited(o, record));
}

TEST(WireTest, DelimitedFramingIsProtobufs) {
  spherelet::v1::Patch p = to_proto(sample_patch({1, 2, 3}), 1);
  std::string stream;
  append_delimited(p.SerializeAsString(), stream);
  std::string_view rest = stream, record;
  ASSERT_TRUE(read_delimited(rest, record));
  spherelet::v1::Patch back;
  ASSERT_TRUE(back.ParseFromArray(record.data(), static_cast<int>(record.size())));
  EXPECT_EQ(back.name(), "07-03");
  // The prefix is the message size as a varint, as protobuf's writeDelimited puts it.
  EXPECT_EQ(static_cast<size_t>(static_cast<uint8_t>(stream[0])), p.ByteSizeLong());
}

TEST(WireTest, InfoMapsTheHeader) {
  ForestHeader h;
  h.level = 10;
  h.band = 3;
  h.quantum = 0.25;
  h.source = "etopo5";
  h.min_value = -10000;
  h.max_value = 8000;
  h.representation_error = {40, 5, 0.01};
  h.coefficient_count = 10485750;
  h.root_lambda = {1, 2, 3};
  const auto info = make_info(h, {0, 1, 4, 7}, "abc123");
  EXPECT_EQ(info.forest_version(), "abc123");
  EXPECT_EQ(info.shape(), "icosahedron");
  EXPECT_EQ(info.basis(), "lifted-butterfly");
  EXPECT_EQ(info.lifting_integrals(), lifting_integrals_name(h.lifting));
  EXPECT_EQ(info.patch_levels_size(), 4);
  EXPECT_EQ(info.min_max_error(), 0);
  const auto j = nlohmann::json::parse(to_json(info));
  EXPECT_EQ(j["level"], 10);
  EXPECT_EQ(j["coefficient_count"], "10485750");  // 64-bit integers are strings in JSON
  EXPECT_EQ(j["representation_error"]["rms"], 5);
  EXPECT_EQ(j["root_lambda"], nlohmann::json({1, 2, 3}));
  EXPECT_EQ(j["dataset"], "etopo5");
  EXPECT_EQ(j["nonzero_count"], "0");  // defaults are printed too
}

TEST(WireTest, ErrorJsonEscapesAndSurvivesInvalidUtf8) {
  const auto j = nlohmann::json::parse(error_json("bad_name", "bad \"name\" \xff"));
  EXPECT_EQ(j["error"]["code"], "bad_name");
  EXPECT_NE(j["error"]["message"].get<std::string>().find("\"name\""), std::string::npos);
}

}  // namespace
}  // namespace spherelet::server
