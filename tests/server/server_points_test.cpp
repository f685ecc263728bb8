// Points in bulk (POST /v1/elevation) and along paths (/v1/profile) from the real server on
// loopback (docs/http.md, "Points"), checked against the raster's samples read through GDAL.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "server_fixture.h"

namespace spherelet::server::testing {
namespace {

using nlohmann::json;

ServerOptions small_limits() {
  ServerOptions o = test_options();
  o.max_points = 50;
  o.max_samples = 100;
  return o;
}

RunningServer& limited_server() {
  static RunningServer s(small_limits(), deep_test_service());
  return s;
}

// Points at the raster's own samples, answered in order, each within its bound of the sample
// (GDAL's value), and each what GET /v1/elevation answers for it alone.
TEST(ServerPoints, BatchValuesAreWithinTheirBoundsOfTheSamplesInOrder) {
  Client c(limited_server().port());
  const testing_gdal::Grid& g = etopo60_source();
  json points = json::array();
  std::vector<double> truth;
  for (int k = 0; k < 50; ++k) {
    const int row = 3 + (k * 37) % (g.height - 6), col = (k * 101) % (g.width - 1);
    points.push_back({g.lat(row), g.lon(col) > 180 ? g.lon(col) - 360 : g.lon(col)});
    truth.push_back(g.at(row, col));
  }
  for (double e : {0.0, 100.0, 2000.0}) {
    const Reply r = c.post("/v1/elevation", json{{"points", points}, {"max_error", e}}.dump());
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.header("content-type"), "application/json");
    const json j = json::parse(r.body);
    ASSERT_EQ(j["results"].size(), points.size());
    double largest = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      const json& p = j["results"][i];
      EXPECT_EQ(p["lat"], points[i][0]);
      EXPECT_LE(std::abs(p["value"].get<double>() - truth[i]), p["bound"].get<double>()) << i;
      EXPECT_LE(p["bound"].get<double>(), std::max(e, deep_test_service()->header().tolerance));
      largest = std::max(largest, p["bound"].get<double>());
      if (i % 10 == 0) {
        const json one = json::parse(c.get("/v1/elevation?lat=" + points[i][0].dump() + "&lon=" +
                                           points[i][1].dump() + "&max_error=" + std::to_string(e))
                                         .body);
        EXPECT_EQ(one["value"], p["value"]) << i;
        EXPECT_EQ(one["bound"], p["bound"]) << i;
      }
    }
    EXPECT_EQ(j["bound"].get<double>(), largest);
  }
}

// N samples along the path, evenly spaced, ends included; each the point's own elevation.
TEST(ServerPoints, ProfileSamplesTheGreatCircleEvenly) {
  Client c(limited_server().port());
  const Reply r = c.get("/v1/profile?path=27.9,86.9;28.5,84.0;30,80&samples=25&max_error=50");
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = json::parse(r.body);
  ASSERT_EQ(j["results"].size(), 25u);
  EXPECT_EQ(j["results"][0]["lat"], 27.9);
  EXPECT_EQ(j["results"][24]["lon"], 80.0);
  const double length = j["length"];
  // The two legs by the haversine formula, written here.
  auto arc = [](double a1, double o1, double a2, double o2) {
    const double d = std::numbers::pi / 180;
    const double h = std::pow(std::sin((a2 - a1) * d / 2), 2) +
                     std::cos(a1 * d) * std::cos(a2 * d) * std::pow(std::sin((o2 - o1) * d / 2), 2);
    return 2 * std::asin(std::sqrt(h)) * 6371008.8;
  };
  EXPECT_NEAR(length, arc(27.9, 86.9, 28.5, 84.0) + arc(28.5, 84.0, 30, 80), 1e-3);
  for (int k = 0; k < 25; ++k) {
    const json& p = j["results"][k];
    EXPECT_NEAR(p["distance"].get<double>(), length * k / 24, 1e-6);
    const auto s = etopo60_source().bilinear({p["lat"].get<double>(), p["lon"].get<double>()});
    ASSERT_TRUE(s);
    EXPECT_LE(std::abs(p["value"].get<double>() - *s), p["bound"].get<double>()) << k;
  }
}

TEST(ServerPoints, BadBodiesAndPathsNameTheProblem) {
  Client c(limited_server().port());
  expect_json_error(c.post("/v1/elevation", "{\"points\": [[1, 2]"), 400, "bad_json");
  expect_json_error(c.post("/v1/elevation", "[[1, 2]]"), 400, "bad_body");
  expect_json_error(c.post("/v1/elevation", "{\"points\": [[1]]}"), 400, "bad_body");
  expect_json_error(c.post("/v1/elevation", "{\"points\": [[91, 0]]}"), 400, "bad_body");
  expect_json_error(c.post("/v1/elevation", "{\"points\": [[0, \"1\"]]}"), 400, "bad_body");
  expect_json_error(c.post("/v1/elevation", "{\"points\": [], \"max_error\": -1}"), 400,
                    "bad_body");
  expect_json_error(c.post("/v1/elevation", "{\"points\": [], \"nearest\": 1}"), 400, "bad_body");
  expect_json_error(c.post("/v1/elevation?x=1", "{\"points\": []}"), 400, "unknown_parameter");
  json many = json::array();
  for (int k = 0; k < 51; ++k) many.push_back({0, k});
  const Reply over = c.post("/v1/elevation", json{{"points", many}}.dump());
  expect_json_error(over, 413, "too_many_points");
  EXPECT_NE(over.body.find("at most 50"), std::string::npos) << over.body;
  expect_json_error(c.get("/v1/profile?path=0,0;1,1&samples=1"), 400, "bad_parameter");
  expect_json_error(c.get("/v1/profile?path=0,0;1,1&samples=101"), 400, "bad_parameter");
  expect_json_error(c.get("/v1/profile?path=0,0;1,1&samples=1.5"), 400, "bad_parameter");
  expect_json_error(c.get("/v1/profile?path=0,0&samples=10"), 400, "bad_parameter");
  expect_json_error(c.get("/v1/profile?path=0,0;0,180&samples=10"), 400, "bad_parameter");
  expect_json_error(c.get("/v1/profile?path=0,0;1&samples=10"), 400, "bad_parameter");
  expect_json_error(c.get("/v1/profile?path=0,0;1,1"), 400, "missing_parameter");
  // Nothing disturbed: an empty batch is answered, on the same connection.
  const Reply empty = c.post("/v1/elevation", "{\"points\": []}");
  EXPECT_EQ(empty.status, 200);
  EXPECT_EQ(json::parse(empty.body)["results"].size(), 0u);
}

// A preflighted cross-origin POST is allowed (the JSON body needs one).
TEST(ServerPoints, PreflightAllowsPost) {
  Client c(limited_server().port());
  const Reply pre = c.request(http::verb::options, "/v1/elevation",
                              {{"Origin", "http://example.org"},
                               {"Access-Control-Request-Method", "POST"},
                               {"Access-Control-Request-Headers", "Content-Type"}});
  EXPECT_EQ(pre.status, 204);
  EXPECT_NE(pre.header("access-control-allow-methods").find("POST"), std::string::npos);
}

}  // namespace
}  // namespace spherelet::server::testing
