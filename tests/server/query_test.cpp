#include "spherelet/server/query.h"

#include <gtest/gtest.h>

#include "spherelet/server/api_error.h"

namespace spherelet::server {
namespace {

// The ApiError a call throws (status and code), or a failure if it throws none.
template <typename F>
std::pair<unsigned, std::string> error_of(F&& f) {
  try {
    f();
  } catch (const ApiError& e) {
    return {e.status(), e.code()};
  }
  ADD_FAILURE() << "no ApiError thrown";
  return {0, ""};
}

TEST(PercentDecodeTest, DecodesEscapesAndKeepsPlus) {
  EXPECT_EQ(percent_decode("a%20b%2Fc%2fd+e"), "a b/c/d+e");
  EXPECT_EQ(percent_decode(""), "");
}

TEST(PercentDecodeTest, RefusesMalformedEscapesAndNul) {
  EXPECT_EQ(percent_decode("%"), std::nullopt);
  EXPECT_EQ(percent_decode("%4"), std::nullopt);
  EXPECT_EQ(percent_decode("ab%zz"), std::nullopt);
  EXPECT_EQ(percent_decode("%00"), std::nullopt);
}

TEST(SplitTargetTest, SplitsAtTheFirstQuestionMark) {
  const Target t = split_target("/v1/region?bbox=1,2,3,4&x=?");
  EXPECT_EQ(t.path, "/v1/region");
  EXPECT_EQ(t.query, "bbox=1,2,3,4&x=?");
  EXPECT_EQ(split_target("/healthz").query, "");
  EXPECT_EQ(error_of([] { split_target("http://host/v1/info"); }).second, "bad_target");
  EXPECT_EQ(error_of([] { split_target(""); }).first, 400u);
}

TEST(QueryParamsTest, ParsesDecodedPairsInOrder) {
  const QueryParams q = QueryParams::parse("a=1&b=x%20y&&c=");
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(*q.find("b"), "x y");
  EXPECT_EQ(*q.find("c"), "");
  EXPECT_EQ(q.find("d"), nullptr);
  EXPECT_EQ(q.require("a"), "1");
  EXPECT_EQ(QueryParams::parse("").size(), 0u);
}

TEST(QueryParamsTest, RefusesDuplicatesMissingValuesAndBadEscapes) {
  EXPECT_EQ(error_of([] { QueryParams::parse("a=1&a=2"); }).second, "duplicate_parameter");
  // Duplicates are found after decoding.
  EXPECT_EQ(error_of([] { QueryParams::parse("a=1&%61=2"); }).second, "duplicate_parameter");
  EXPECT_EQ(error_of([] { QueryParams::parse("a"); }).second, "bad_parameter");
  EXPECT_EQ(error_of([] { QueryParams::parse("=1"); }).second, "bad_parameter");
  EXPECT_EQ(error_of([] { QueryParams::parse("a=%"); }).second, "bad_parameter");
}

TEST(QueryParamsTest, AllowOnlyNamesTheUnknownParameter) {
  const QueryParams q = QueryParams::parse("max_error=1&levle=3");
  try {
    q.allow_only({"max_error", "format"});
    FAIL();
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code(), "unknown_parameter");
    EXPECT_NE(std::string(e.what()).find("levle"), std::string::npos);
  }
  EXPECT_NO_THROW(q.allow_only({"levle", "max_error"}));
  EXPECT_EQ(error_of([&] { q.require("bbox"); }).second, "missing_parameter");
}

TEST(ParseFiniteTest, ReadsWholeDecimalNumbersOnly) {
  EXPECT_EQ(parse_finite("12", "x"), 12);
  EXPECT_EQ(parse_finite("-0.5", "x"), -0.5);
  EXPECT_EQ(parse_finite("1e3", "x"), 1000);
  for (const char* bad : {"", " 1", "1 ", "1x", "+1", "0x10", "nan", "NaN", "inf", "-inf",
                          "infinity", "1e999", "1,5", "--1"}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(error_of([&] { parse_finite(bad, "x"); }).second, "bad_parameter");
  }
}

TEST(ParseFiniteTest, MessageNamesTheParameterAndTruncatesEcho) {
  try {
    parse_finite(std::string(1000, 'z'), "max_error");
    FAIL();
  } catch (const ApiError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("max_error:", 0), 0u);
    EXPECT_LT(m.size(), 100u);
  }
}

TEST(ParseMaxErrorTest, RefusesNegatives) {
  EXPECT_EQ(parse_max_error("0", "max_error"), 0);
  EXPECT_EQ(parse_max_error("2.5", "max_error"), 2.5);
  EXPECT_EQ(error_of([] { parse_max_error("-1", "max_error"); }).second, "bad_parameter");
  EXPECT_EQ(error_of([] { parse_max_error("-0.0001", "have"); }).second, "bad_parameter");
}

TEST(ParseCoordinatesTest, RefusesOutOfRange) {
  EXPECT_EQ(parse_latitude("-90"), -90);
  EXPECT_EQ(parse_longitude("180"), 180);
  EXPECT_EQ(error_of([] { parse_latitude("90.0001"); }).second, "bad_parameter");
  EXPECT_EQ(error_of([] { parse_longitude("-180.5"); }).second, "bad_parameter");
}

TEST(ParseBboxTest, ReadsFourNumbersAndAllowsTheAntimeridian) {
  const LatLonBox b = parse_bbox("170,-10,-170,10");
  EXPECT_EQ(b.west, 170);
  EXPECT_EQ(b.south, -10);
  EXPECT_EQ(b.east, -170);
  EXPECT_EQ(b.north, 10);
  const LatLonBox pole = parse_bbox("-180,80,180,90");
  EXPECT_EQ(pole.north, 90);
}

TEST(ParseBboxTest, RefusesEveryMalformedBox) {
  for (const char* bad : {"", "1,2,3", "1,2,3,4,5", "1,,3,4", "1,2,3,4,", "a,2,3,4", "-181,0,0,1",
                          "0,-91,1,1", "0,0,1,91", "0,10,1,5", "nan,0,1,1", "0,0,inf,1"}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(error_of([&] { parse_bbox(bad); }).second, "bad_parameter");
  }
}

TEST(QueryTest, CountIsAWholeNumberWithinItsLimits) {
  EXPECT_EQ(parse_count("12", "samples", 2, 100), 12u);
  EXPECT_EQ(parse_count("2", "samples", 2, 100), 2u);
  EXPECT_EQ(parse_count("100", "samples", 2, 100), 100u);
  for (const char* bad :
       {"", "1", "101", "+3", "-3", "3.0", "3 ", " 3", "0x10", "1e2", "99999999999999999999999"}) {
    try {
      parse_count(bad, "samples", 2, 100);
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const ApiError& e) {
      EXPECT_EQ(e.status(), 400u);
      EXPECT_EQ(e.code(), "bad_parameter");
      EXPECT_NE(std::string(e.what()).find("samples"), std::string::npos) << e.what();
    }
  }
  try {
    parse_count("500", "samples", 2, 100);
    ADD_FAILURE() << "accepted 500";
  } catch (const ApiError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 100"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace spherelet::server
