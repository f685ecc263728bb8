#include "spherelet/server/wire.h"

#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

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
  EXPECT_EQ(p.first_level(), 3);
  EXPECT_EQ(p.last_level(), 4);
  EXPECT_EQ(p.coefficient_count(), 40u);
  EXPECT_EQ(p.quantum(), 0.5);
  // 12.5 = 2^3.644: 8 x 3.644 = 29.2, rounded up to 30, so code 158 (2^(30 / 8) = 13.45; code
  // 157 would be 12.34, below the bound).
  EXPECT_EQ(p.bound_code(), 158u);
  EXPECT_EQ(p.coefficients(), std::string("\x00\x03\x05\x81\x01", 5));
  EXPECT_EQ(p.children(), std::string("\x00\x80\xff\x07", 4));
}

TEST(WireTest, DeepPatchCarriesItsBandAndTheAppliedBoundAsACode) {
  const std::vector<uint8_t> mask = {0x0b}, bytes = {0x00, 0x04};
  DeepPatchView d;
  d.id = *TriangleId::parse("07-0312");
  d.mask = mask;
  d.coefficients = bytes;
  d.coefficient_count = 3;
  d.stop_bound = 80;
  d.applied_bound = 0.75;  // 2^-0.415: 8 x -0.415 = -3.3, rounded up to -3: code 125
  const spherelet::v1::Patch p = to_proto(d, 3, 0.5);
  EXPECT_EQ(p.id(), d.id.raw());
  EXPECT_EQ(p.first_level(), 5);
  EXPECT_EQ(p.last_level(), 7);
  EXPECT_EQ(p.coefficient_count(), 3u);
  EXPECT_EQ(p.bound_code(), 125u);
  EXPECT_EQ(p.mask(), std::string("\x0b", 1));
  EXPECT_EQ(p.coefficients(), std::string("\x00\x04", 2));
  EXPECT_TRUE(p.children().empty());
}

// The reference for the framing, written here rather than taken from wire.cpp or protobuf: a
// base-128 varint, least significant group first, the high bit set on every byte but the last.
// Splits `stream` into its records; false if it does not end on a record's end.
bool split_records(std::string_view stream, std::vector<std::string_view>& records,
                   std::vector<size_t>* prefix_sizes = nullptr) {
  while (!stream.empty()) {
    uint64_t n = 0;
    size_t i = 0;
    for (int shift = 0;; shift += 7) {
      if (i >= stream.size() || shift > 63) return false;
      const auto byte = static_cast<uint8_t>(stream[i++]);
      n |= uint64_t{byte & 0x7fu} << shift;
      if ((byte & 0x80) == 0) break;
    }
    if (n > stream.size() - i) return false;
    records.push_back(stream.substr(i, n));
    if (prefix_sizes) prefix_sizes->push_back(i);
    stream.remove_prefix(i + n);
  }
  return true;
}

// A Patch whose serialized size is exactly `bytes` (at least 2): coefficient bytes alone, behind
// their tag and length.
spherelet::v1::Patch patch_of_size(size_t bytes) {
  spherelet::v1::Patch p;
  for (size_t n = bytes - 2; n > 0; --n) {
    p.set_coefficients(std::string(n, 'c'));
    if (p.ByteSizeLong() == bytes) return p;
  }
  ADD_FAILURE() << "no Patch of " << bytes << " bytes";
  return p;
}

TEST(WireTest, DelimitedRecordsAreTheSizeAsAVarintThenTheBytes) {
  const std::vector<size_t> sizes = {0, 1, 127, 128, 300, 16383, 16384, 2097151, 2097152};
  std::string stream;
  for (size_t n : sizes) append_delimited(std::string(n, static_cast<char>('a' + n % 26)), stream);
  std::vector<std::string_view> records;
  std::vector<size_t> prefixes;
  ASSERT_TRUE(split_records(stream, records, &prefixes));
  ASSERT_EQ(records.size(), sizes.size());
  for (size_t k = 0; k < sizes.size(); ++k) {
    SCOPED_TRACE(sizes[k]);
    EXPECT_EQ(records[k], std::string(sizes[k], static_cast<char>('a' + sizes[k] % 26)));
    // The shortest varint: one byte per 7 bits of the size.
    const size_t expected = sizes[k] < (1u << 7)    ? 1
                            : sizes[k] < (1u << 14) ? 2
                            : sizes[k] < (1u << 21) ? 3
                                                    : 4;
    EXPECT_EQ(prefixes[k], expected);
  }
  // The bytes themselves for a few sizes (300 is the encoding guide's example).
  const std::pair<size_t, std::string> known[] = {
      {0, std::string(1, '\0')}, {1, "\x01"},       {127, "\x7f"},
      {128, "\x80\x01"},         {300, "\xac\x02"}, {16384, "\x80\x80\x01"}};
  for (const auto& [n, prefix] : known) {
    std::string one;
    append_delimited(std::string(n, 'z'), one);
    EXPECT_EQ(one, prefix + std::string(n, 'z')) << n;
  }
  std::string appended = "kept";
  append_delimited("x", appended);  // appends, never replaces
  EXPECT_EQ(appended, "kept\x01x");
}

TEST(WireTest, DelimitedRecordsAreWhatProtobufWritesForTheMessage) {
  for (size_t n : {8, 127, 128, 129, 16383, 16384, 100000}) {
    SCOPED_TRACE(n);
    const spherelet::v1::Patch p = patch_of_size(n);
    std::string ours;
    append_delimited(p.SerializeAsString(), ours);
    std::string theirs;
    {
      google::protobuf::io::StringOutputStream out(&theirs);
      ASSERT_TRUE(google::protobuf::util::SerializeDelimitedToZeroCopyStream(p, &out));
    }
    EXPECT_EQ(ours, theirs);
    std::vector<std::string_view> records;
    ASSERT_TRUE(split_records(ours, records));
    ASSERT_EQ(records.size(), 1u);
    EXPECT_EQ(records[0].size(), n);
  }
}

TEST(WireTest, ReadDelimitedParsesEachRecordInTurn) {
  std::vector<spherelet::v1::Patch> sent;
  sent.push_back(spherelet::v1::Patch());  // an empty message: a record of size 0
  sent.push_back(to_proto(sample_patch({1, 2, 3}), 1));
  for (size_t n : {127, 128, 20000}) sent.push_back(patch_of_size(n));
  std::string stream;
  for (const auto& p : sent) append_delimited(p.SerializeAsString(), stream);
  std::string_view rest = stream;
  spherelet::v1::Patch back;
  for (const auto& p : sent) {
    ASSERT_TRUE(read_delimited(rest, back));
    EXPECT_EQ(back.SerializeAsString(), p.SerializeAsString());
  }
  EXPECT_TRUE(rest.empty());
  EXPECT_FALSE(read_delimited(rest, back));
  // A message read replaces what `back` held (fields are not merged).
  std::string two;
  append_delimited(to_proto(sample_patch({9}), 1).SerializeAsString(), two);
  append_delimited(spherelet::v1::Patch().SerializeAsString(), two);
  rest = two;
  ASSERT_TRUE(read_delimited(rest, back));
  EXPECT_EQ(back.id(), TriangleId::parse("07-03")->raw());
  ASSERT_TRUE(read_delimited(rest, back));
  EXPECT_EQ(back.id(), 0u);
}

TEST(WireTest, ReadDelimitedRefusesTruncatedOrMalformedRecordsAndLeavesThemUntouched) {
  const spherelet::v1::Patch p = patch_of_size(300);
  std::string stream;
  append_delimited(p.SerializeAsString(), stream);
  spherelet::v1::Patch back;
  for (size_t cut : {size_t{1}, size_t{2}, size_t{100}, stream.size() - 1}) {
    std::string_view part = std::string_view(stream).substr(0, cut);
    EXPECT_FALSE(read_delimited(part, back)) << cut;
    EXPECT_EQ(part.size(), cut);
  }
  std::string_view lone = "\x80";  // a varint that never ends
  EXPECT_FALSE(read_delimited(lone, back));
  EXPECT_EQ(lone.size(), 1u);
  const std::string overlong(11, '\xff');
  std::string_view o = overlong;
  EXPECT_FALSE(read_delimited(o, back));
  EXPECT_EQ(o.size(), 11u);
  // A whole record whose bytes are not a Patch: field 11 (children) says 5 bytes, has 1.
  const std::string bad = "\x03\x5a\x05\x00";
  std::string_view b = bad;
  EXPECT_FALSE(read_delimited(b, back));
  EXPECT_EQ(b.size(), bad.size());
  // A good record, then junk: the record is read, the junk stays.
  std::string then_junk = stream + "\x80";
  std::string_view j = then_junk;
  ASSERT_TRUE(read_delimited(j, back));
  EXPECT_EQ(back.SerializeAsString(), p.SerializeAsString());
  EXPECT_EQ(j, "\x80");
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

// A regional forest's holes as runs (row, first column, end), rows rising; a mask of more than
// kMaxInfoHoleRuns runs is left out, its samples still counted.
TEST(WireTest, InfoCarriesTheHoleMaskUpToItsCap) {
  auto info_of = [](int width, int height, auto hole) {
    const HoleMask::Grid g{
        .lon0 = 60.5, .lat0 = 49.5, .dlon = 0.5, .dlat = -0.5, .width = width, .height = height};
    std::vector<bool> flags;
    for (int r = 0; r < height; ++r) {
      for (int c = 0; c < width; ++c) flags.push_back(hole(r, c));
    }
    ForestHeader h;
    h.footprint = LatLonBox{60.5, 40, 70, 49.5};
    h.holes = HoleMask(g, flags);
    return nlohmann::json::parse(to_json(make_info(h, {0}, "d")));
  };
  const auto small =
      info_of(10, 4, [](int r, int c) { return (r == 1 && c >= 2 && c < 5) || c == 9; });
  EXPECT_EQ(small["holes"]["width"], 10);
  EXPECT_EQ(small["holes"]["dlat"], -0.5);
  EXPECT_EQ(small["holes"]["runs"],
            nlohmann::json({0, 9, 10, 1, 2, 5, 1, 9, 10, 2, 9, 10, 3, 9, 10}));
  EXPECT_EQ(small["hole_samples"], "7");
  // Every other sample of 512 rows of 512: 131,072 runs, over the cap.
  const auto big = info_of(512, 512, [](int, int c) { return c % 2 == 0; });
  EXPECT_FALSE(big.contains("holes"));
  EXPECT_EQ(big["hole_samples"], std::to_string(512 * 256));
}

TEST(WireTest, ErrorJsonEscapesAndSurvivesInvalidUtf8) {
  const auto j = nlohmann::json::parse(error_json("bad_name", "bad \"name\" \xff"));
  EXPECT_EQ(j["error"]["code"], "bad_name");
  EXPECT_NE(j["error"]["message"].get<std::string>().find("\"name\""), std::string::npos);
}

}  // namespace
}  // namespace spherelet::server
