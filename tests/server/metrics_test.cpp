#include "spherelet/server/metrics.h"

#include <gtest/gtest.h>

namespace spherelet::server {
namespace {

using std::chrono::microseconds;

bool has_line(const std::string& text, const std::string& line) {
  return text.find("\n" + line + "\n") != std::string::npos;
}

TEST(MetricsTest, CountsRequestsByEndpointAndStatus) {
  Metrics m;
  m.record(Endpoint::kPatch, 200, 100, microseconds(50));
  m.record(Endpoint::kPatch, 200, 100, microseconds(50));
  m.record(Endpoint::kPatch, 304, 10, microseconds(5));
  m.record(Endpoint::kRegion, 599, 0, microseconds(5));  // not a known status: "other"
  EXPECT_EQ(m.requests(Endpoint::kPatch, 200), 2u);
  EXPECT_EQ(m.requests(Endpoint::kPatch, 304), 1u);
  EXPECT_EQ(m.requests(Endpoint::kPatch, 404), 0u);
  const std::string text = m.render();
  EXPECT_TRUE(has_line(text, "spherelet_http_requests_total{endpoint=\"patch\",status=\"200\"} 2"));
  EXPECT_TRUE(
      has_line(text, "spherelet_http_requests_total{endpoint=\"region\",status=\"other\"} 1"));
  EXPECT_TRUE(has_line(text, "spherelet_http_response_bytes_total{endpoint=\"patch\"} 210"));
}

TEST(MetricsTest, HistogramBucketsAreCumulativeWithSumAndCount) {
  Metrics m;
  m.record(Endpoint::kInfo, 200, 0, microseconds(50));       // <= 0.0001 s
  m.record(Endpoint::kInfo, 200, 0, microseconds(3000));     // <= 0.005 s
  m.record(Endpoint::kInfo, 200, 0, microseconds(9000000));  // > 5 s: only +Inf
  const std::string text = m.render();
  const std::string b = "spherelet_http_request_duration_seconds_bucket{endpoint=\"info\",le=";
  EXPECT_TRUE(has_line(text, b + "\"0.0001\"} 1"));
  EXPECT_TRUE(has_line(text, b + "\"0.0025\"} 1"));
  EXPECT_TRUE(has_line(text, b + "\"0.005\"} 2"));
  EXPECT_TRUE(has_line(text, b + "\"5\"} 2"));
  EXPECT_TRUE(has_line(text, b + "\"+Inf\"} 3"));
  EXPECT_TRUE(
      has_line(text, "spherelet_http_request_duration_seconds_sum{endpoint=\"info\"} 9.003050"));
  EXPECT_TRUE(has_line(text, "spherelet_http_request_duration_seconds_count{endpoint=\"info\"} 3"));
}

TEST(MetricsTest, CacheAndConnectionCounters) {
  Metrics m;
  m.patch_cache_hit();
  m.patch_cache_hit();
  m.patch_cache_miss();
  m.connection_opened();
  m.connection_opened();
  m.connection_closed();
  m.connection_rejected();
  EXPECT_EQ(m.cache_hits(), 2u);
  EXPECT_EQ(m.open_connections(), 1);
  const std::string text = m.render();
  EXPECT_TRUE(has_line(text, "spherelet_patch_cache_hits_total 2"));
  EXPECT_TRUE(has_line(text, "spherelet_patch_cache_misses_total 1"));
  EXPECT_TRUE(has_line(text, "spherelet_http_connections 1"));
  EXPECT_TRUE(has_line(text, "spherelet_http_connections_rejected_total 1"));
}

TEST(MetricsTest, EveryFamilyHasHelpAndType) {
  const std::string text = Metrics().render();
  for (const char* family :
       {"spherelet_http_requests_total", "spherelet_http_request_duration_seconds",
        "spherelet_http_response_bytes_total", "spherelet_patch_cache_hits_total"}) {
    EXPECT_NE(text.find(std::string("# HELP ") + family + " "), std::string::npos) << family;
    EXPECT_NE(text.find(std::string("# TYPE ") + family + " "), std::string::npos) << family;
  }
  EXPECT_EQ(text.back(), '\n');
}

}  // namespace
}  // namespace spherelet::server
