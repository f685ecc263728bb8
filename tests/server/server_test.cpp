#include "spherelet/server/server.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "server_fixture.h"
#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/point_synthesis.h"
#include "spherelet/core/wavelet_transform.h"
#include "spherelet/server/gzip.h"
#include "spherelet/server/wire.h"
#include "spherelet/store/forest_builder.h"
#include "spherelet/v1/info.pb.h"
#include "spherelet/v1/patch.pb.h"

namespace spherelet::server::testing {
namespace {

using nlohmann::json;

// One server for the tests that need nothing special.
RunningServer& shared_server() {
  static RunningServer server;
  return server;
}

Client client() {
  return Client(shared_server().port());
}

// The name of a triangle of `level` below root `root` (always the central child): a patch when
// `level` is a patch level of the test forest.
std::string name_at(int level, uint32_t root = 7) {
  TriangleId t = TriangleId::root(root);
  for (int k = 0; k < level; ++k) t = t.child(0);
  return t.to_string();
}
// The test forest's second-finest patch level (patch levels depend on its level and band).
int patch_level() {
  const auto& levels = test_service()->patch_levels();
  return levels[levels.size() - 2];
}
int non_patch_level() {
  const auto& levels = test_service()->patch_levels();
  for (int l = 0;; ++l) {
    if (std::find(levels.begin(), levels.end(), l) == levels.end()) return l;
  }
}

TEST(ServerTest, PortZeroPicksAnEphemeralPortAndUrlNamesIt) {
  RunningServer s;
  EXPECT_NE(s.port(), 0);
  EXPECT_EQ(s.server().url(), "http://127.0.0.1:" + std::to_string(s.port()));
}

TEST(ServerTest, BindingAnAddressInUseThrowsOneSentence) {
  ServerOptions o = test_options();
  o.port = shared_server().port();
  o.address = "127.0.0.1";
  // SO_REUSEADDR lets two sockets bind only if neither listens; ours listens.
  EXPECT_THROW(Server(test_service(), o), std::runtime_error);
  o.address = "not-an-address";
  EXPECT_THROW(Server(test_service(), o), std::runtime_error);
}

TEST(ServerTest, HealthzAnswersOkAsPlainText) {
  const Reply r = client().get("/healthz");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "ok\n");
  EXPECT_EQ(r.header("content-type"), "text/plain; charset=utf-8");
  EXPECT_EQ(r.header("access-control-allow-origin"), "*");
}

TEST(ServerTest, InfoDescribesTheForestAsJsonInTheSchemaMapping) {
  const Reply r = client().get("/v1/info");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.header("content-type"), "application/json");
  const json info = json::parse(r.body);
  const ForestHeader& h = test_service()->header();
  EXPECT_EQ(info["api_version"], "spherelet.v1");
  EXPECT_EQ(info["forest_version"], test_service()->digest());
  EXPECT_EQ(info["shape"], "icosahedron");
  EXPECT_EQ(info["basis"], "lifted-butterfly");
  EXPECT_EQ(info["lifting_integrals"], "local-refined");  // what build_forest writes by default
  EXPECT_EQ(info["level"], kLevel);
  EXPECT_EQ(info["units"], "m");
  EXPECT_EQ(info["patch_levels"], json(test_service()->patch_levels()));
  EXPECT_EQ(info["root_lambda"].size(), h.root_lambda.size());
  EXPECT_DOUBLE_EQ(info["root_lambda"][0].get<double>(), h.root_lambda[0]);
  EXPECT_DOUBLE_EQ(info["quantum"].get<double>(), h.quantum);
  // Bounds against the source raster (format version 3): no bound below the tolerance.
  EXPECT_EQ(info["bound_kind"], "source");
  EXPECT_GT(h.tolerance, 0);
  EXPECT_DOUBLE_EQ(info["tolerance"].get<double>(), h.tolerance);
  EXPECT_DOUBLE_EQ(info["min_max_error"].get<double>(), h.tolerance);
  EXPECT_EQ(info["max_level"], kLevel);
  EXPECT_EQ(info["source_samples"], std::to_string(h.source_samples));  // 64-bit: a string
  std::string error;
  const auto raster = ingest::load_raster(kEtopo60, &error);
  ASSERT_TRUE(raster) << error;
  EXPECT_EQ(h.source_samples, static_cast<uint64_t>(raster->width) * raster->height);
  EXPECT_TRUE(info["representation_error"].contains("rms"));
  EXPECT_TRUE(info["dataset"].get<std::string>().find("etopo60") != std::string::npos);
  // The body names the forest: its name is in the tag beside the file's digest.
  EXPECT_EQ(r.header("etag"), "\"" + test_service()->digest() + "-earth/info\"");
}

TEST(ServerTest, InfoAsProtobufParsesAsInfo) {
  const Reply r = client().get("/v1/info?format=protobuf");
  ASSERT_EQ(r.status, 200);
  spherelet::v1::Info info;
  ASSERT_TRUE(info.ParseFromString(r.body));
  EXPECT_EQ(info.level(), kLevel);
  EXPECT_EQ(info.root_lambda_size(), 12);
}

TEST(ServerTest, PatchIsTheStoredPatchVerbatimAsProtobuf) {
  const std::string name = name_at(patch_level());
  const Reply r = client().get("/v1/patch/" + name + "?max_error=10");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.header("content-type"), "application/x-protobuf; messageType=\"spherelet.v1.Patch\"");
  // Bare: the forest may be reloaded under it (server_forests_test.cpp has the versioned routes).
  EXPECT_EQ(r.header("cache-control"), "public, max-age=60, must-revalidate");
  spherelet::v1::Patch p;
  ASSERT_TRUE(p.ParseFromString(r.body));
  const auto id = *TriangleId::parse(name);
  const auto view = test_service()->patch(id);
  ASSERT_TRUE(view);
  EXPECT_EQ(p.id(), id.raw());
  EXPECT_EQ(p.first_level(), view->first_level);
  EXPECT_EQ(p.last_level(), view->last_level);
  EXPECT_EQ(p.coefficient_count(), view->coefficient_count);
  EXPECT_EQ(p.quantum(), test_service()->header().quantum);
  ASSERT_LE(p.bound_code(), 255u);
  const auto code = static_cast<uint8_t>(p.bound_code());
  EXPECT_GE(decode_bound(code), view->bound);
  if (code > 1 && code < 255) {
    EXPECT_LT(decode_bound(static_cast<uint8_t>(code - 1)), view->bound);
  }
  EXPECT_EQ(p.coefficients(), std::string(view->coefficients.begin(), view->coefficients.end()));
  EXPECT_EQ(p.children(), std::string(view->child_bounds.begin(), view->child_bounds.end()));
  std::vector<int64_t> q;
  std::string error;
  EXPECT_TRUE(decode_coefficients(
      {reinterpret_cast<const uint8_t*>(p.coefficients().data()), p.coefficients().size()},
      p.coefficient_count(), q, &error))
      << error;
}

TEST(ServerTest, PatchAsJsonIsTheCanonicalMappingOfTheSameMessage) {
  Client c = client();
  const Reply pb = c.get("/v1/patch/00");
  const Reply js = c.get("/v1/patch/00?format=json");
  ASSERT_EQ(js.status, 200);
  EXPECT_EQ(js.header("content-type"), "application/json");
  spherelet::v1::Patch p;
  ASSERT_TRUE(p.ParseFromString(pb.body));
  const json j = json::parse(js.body);
  EXPECT_FALSE(j.contains("name"));  // the id names it (patch.proto: no name since 2026-12-21)
  EXPECT_EQ(j["id"], std::to_string(p.id()));  // 64-bit integers are strings in the mapping
  EXPECT_EQ(j["coefficient_count"], p.coefficient_count());
  EXPECT_NE(js.header("etag"), pb.header("etag"));
}

TEST(ServerTest, PatchEtagGivesNotModified) {
  Client c = client();
  const Reply first = c.get("/v1/patch/05");
  ASSERT_EQ(first.status, 200);
  const std::string etag = first.header("etag");
  ASSERT_FALSE(etag.empty());
  EXPECT_NE(etag.find(test_service()->digest()), std::string::npos);
  const Reply again = c.get("/v1/patch/05", {{"If-None-Match", etag}});
  EXPECT_EQ(again.status, 304);
  EXPECT_TRUE(again.body.empty());
  EXPECT_EQ(again.header("etag"), etag);
  EXPECT_EQ(c.get("/v1/patch/05", {{"If-None-Match", "W/" + etag}}).status, 304);
  EXPECT_EQ(c.get("/v1/patch/05", {{"If-None-Match", "\"x\", " + etag}}).status, 304);
  EXPECT_EQ(c.get("/v1/patch/05", {{"If-None-Match", "\"other\""}}).status, 200);
  // Another patch's tag does not match.
  EXPECT_EQ(c.get("/v1/patch/06", {{"If-None-Match", etag}}).status, 200);
  const Reply info = c.get("/v1/info");
  EXPECT_EQ(c.get("/v1/info", {{"If-None-Match", info.header("etag")}}).status, 304);
}

TEST(ServerTest, GzipIsUsedWhenAcceptedAndInflatesToTheSameBody) {
  Client c = client();
  const Reply plain = c.get("/metrics");
  const Reply gz = c.get("/metrics", {{"Accept-Encoding", "deflate, gzip;q=0.8"}});
  ASSERT_EQ(gz.status, 200);
  EXPECT_EQ(gz.header("content-encoding"), "gzip");
  EXPECT_EQ(gz.header("vary"), "Accept-Encoding");
  std::string inflated;
  ASSERT_TRUE(gzip_decompress(gz.body, inflated));
  EXPECT_NE(inflated.find("spherelet_http_requests_total"), std::string::npos);
  EXPECT_FALSE(plain.has("content-encoding"));
  const Reply refused = c.get("/metrics", {{"Accept-Encoding", "gzip;q=0"}});
  EXPECT_FALSE(refused.has("content-encoding"));
  // A patch is gzip-encoded only if that makes it smaller; either way it is the same patch.
  const Reply p = c.get("/v1/patch/" + name_at(patch_level()), {{"Accept-Encoding", "gzip"}});
  const Reply q = c.get("/v1/patch/" + name_at(patch_level()));
  std::string body = p.body;
  if (p.header("content-encoding") == "gzip") {
    ASSERT_TRUE(gzip_decompress(p.body, body));
  }
  EXPECT_EQ(body, q.body);
}

TEST(ServerTest, HeadSendsTheHeadersOfGetWithoutTheBody) {
  Client c = client();
  const Reply get = c.get("/v1/patch/01");
  const Reply head = c.request(http::verb::head, "/v1/patch/01");
  EXPECT_EQ(head.status, 200);
  EXPECT_TRUE(head.body.empty());
  EXPECT_EQ(head.header("content-length"), std::to_string(get.body.size()));
  EXPECT_EQ(head.header("etag"), get.header("etag"));
  EXPECT_EQ(head.header("content-type"), get.header("content-type"));
  const Reply region = c.request(http::verb::head, "/v1/region?bbox=0,0,10,10&max_error=100");
  EXPECT_EQ(region.status, 200);
  EXPECT_TRUE(region.body.empty());
  // The connection is still in step after both.
  EXPECT_EQ(c.get("/healthz").body, "ok\n");
}

TEST(ServerTest, CorsIsAllowedAndPreflightAnswered) {
  Client c = client();
  EXPECT_EQ(c.get("/v1/info").header("access-control-allow-origin"), "*");
  const Reply pre =
      c.request(http::verb::options, "/v1/patch/00",
                {{"Origin", "http://example.org"}, {"Access-Control-Request-Method", "GET"}});
  EXPECT_EQ(pre.status, 204);
  EXPECT_EQ(pre.header("access-control-allow-origin"), "*");
  EXPECT_NE(pre.header("access-control-allow-methods").find("GET"), std::string::npos);
}

TEST(ServerTest, OtherMethodsAre405WithAllow) {
  Client c = client();
  for (http::verb v : {http::verb::post, http::verb::put, http::verb::delete_, http::verb::patch}) {
    const Reply r = c.request(v, "/v1/info");
    expect_json_error(r, 405, "method_not_allowed");
    EXPECT_EQ(r.header("allow"), "GET, HEAD, OPTIONS");
  }
  // /v1/elevation also takes POST (a batch of points).
  const Reply put = c.request(http::verb::put, "/v1/elevation");
  expect_json_error(put, 405, "method_not_allowed");
  EXPECT_EQ(put.header("allow"), "GET, HEAD, POST, OPTIONS");
}

TEST(ServerTest, UnknownPathsAre404) {
  Client c = client();
  expect_json_error(c.get("/v1/nothing"), 404, "not_found");
  expect_json_error(c.get("/v2/info"), 404, "not_found");
  expect_json_error(c.get("/favicon.ico"), 404, "not_found");
  expect_json_error(c.get("/v1/patch/" + name_at(non_patch_level())), 404, "not_found");
  expect_json_error(c.get("/v1/patch/00-00-00"), 400, "bad_name");
}

TEST(ServerTest, RootWithoutWebFolderIsAHomePage) {
  const Reply r = client().get("/");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.header("content-type"), "text/html; charset=utf-8");
  EXPECT_NE(r.body.find("/v1/info"), std::string::npos);
}

TEST(ServerTest, MalformedParametersAre400WithTheJsonBody) {
  Client c = client();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"/v1/patch/7", "bad_name"},
      {"/v1/patch/07-4", "bad_name"},
      {"/v1/patch/20", "bad_name"},
      {"/v1/patch/00-", "bad_name"},
      {"/v1/patch/" + name_at(kLevel + 1), "bad_name"},             // finer than the forest
      {"/v1/patch/00-000000000000000000000000000000", "bad_name"},  // level 30
      {"/v1/patch/%30%30%", "bad_name"},
      {"/v1/patch/00?max_error=-1", "bad_parameter"},
      {"/v1/patch/00?max_error=abc", "bad_parameter"},
      {"/v1/patch/00?max_error=nan", "bad_parameter"},
      {"/v1/patch/00?max_error=inf", "bad_parameter"},
      {"/v1/patch/00?max_error=1e999", "bad_parameter"},
      {"/v1/patch/00?max_error=", "bad_parameter"},
      {"/v1/patch/00?max_error", "bad_parameter"},
      {"/v1/patch/00?format=xml", "bad_parameter"},
      {"/v1/patch/00?foo=1", "unknown_parameter"},
      {"/v1/patch/00?max_error=1&max_error=2", "duplicate_parameter"},
      {"/v1/region?max_error=10", "missing_parameter"},
      {"/v1/region?bbox=0,0,10,10", "missing_parameter"},
      {"/v1/region?bbox=0,0,10&max_error=10", "bad_parameter"},
      {"/v1/region?bbox=0,0,10,10,5&max_error=10", "bad_parameter"},
      {"/v1/region?bbox=0,-91,10,10&max_error=10", "bad_parameter"},
      {"/v1/region?bbox=0,20,10,10&max_error=10", "bad_parameter"},
      {"/v1/region?bbox=-181,0,10,10&max_error=10", "bad_parameter"},
      {"/v1/region?bbox=nan,0,10,10&max_error=10", "bad_parameter"},
      {"/v1/region?bbox=0,0,10,10&max_error=-0.5", "bad_parameter"},
      {"/v1/region?bbox=0,0,10,10&max_error=10&have=-1", "bad_parameter"},
      {"/v1/region?bbox=0,0,10,10&max_error=10&level=3", "unknown_parameter"},
      {"/v1/region?bbox=0,0,10,10&bbox=0,0,1,1&max_error=10", "duplicate_parameter"},
      {"/v1/elevation?lat=91&lon=0", "bad_parameter"},
      {"/v1/elevation?lat=0&lon=180.5", "bad_parameter"},
      {"/v1/elevation?lat=abc&lon=0", "bad_parameter"},
      {"/v1/elevation?lat=0x10&lon=0", "bad_parameter"},
      {"/v1/elevation?lat=%2B1&lon=0", "bad_parameter"},
      {"/v1/elevation?lat=0", "missing_parameter"},
      {"/v1/elevation?lat=0&lon=0&max_error=-5", "bad_parameter"},
      {"/v1/info?format=yaml", "bad_parameter"},
      {"/healthz?verbose=1", "unknown_parameter"},
      {"/metrics?x=%zz", "bad_parameter"},
  };
  for (const auto& [target, code] : cases) {
    SCOPED_TRACE(target);
    expect_json_error(c.get(target), 400, code);
  }
  // The connection survived every one of them.
  EXPECT_EQ(c.get("/healthz").status, 200);
}

TEST(ServerTest, ElevationIsThePointEvaluationOfTheService) {
  const Reply r = client().get("/v1/elevation?lat=27.988&lon=86.925&max_error=10");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.header("content-type"), "application/json");
  const json j = json::parse(r.body);
  const auto e = test_service()->elevation(LatLon{27.988, 86.925}, 10);
  ASSERT_TRUE(e);
  EXPECT_DOUBLE_EQ(j["value"].get<double>(), e->value);
  EXPECT_DOUBLE_EQ(j["bound"].get<double>(), e->bound);
  EXPECT_EQ(j["level"], e->level);
  // Against the source: no bound below the tolerance, the Himalaya's steep one-degree cells.
  EXPECT_LE(e->bound, std::max(10.0, test_service()->header().tolerance));
  EXPECT_GT(e->value, 1000);  // the Himalaya, even at one degree
  const json sea = json::parse(client().get("/v1/elevation?lat=0&lon=-140").body);
  EXPECT_LT(sea["value"].get<double>(), -1000);  // the Pacific
}

// The test forest is lifted Butterfly with the local rule (spherelet build's default), served
// from the store alone (store_synthesis.h), with bounds against the source (format version 3):
// every /v1/elevation is what a client holding the region there draws, the flat triangle of the
// level it names between its corners' values, computed here from the dense synthesis of the file's
// coefficients cut at that level; at random points, the poles and the antimeridian. The bound is
// within max(E, tolerance), and holds against the raster at its own samples.
TEST(ServerTest, ElevationOfALiftedForestIsTheDrawnDenseSynthesisOfItsFile) {
  const ForestService& service = *test_service();
  const ForestHeader& h = service.header();
  ASSERT_EQ(h.basis, Basis::kLiftedButterfly);
  ASSERT_EQ(h.lifting, LiftingIntegrals::kLocalRefined);
  ASSERT_TRUE(service.sparse_elevation());
  ASSERT_TRUE(h.bounds_against_source());
  const GeodesicForest forest(h.shape, h.level);
  const auto transform = make_transform(forest, h.basis, h.lifting);
  FlatVector<double> c;
  std::string error;
  ASSERT_TRUE(load_coefficients(service.store(), forest, c, &error)) << error;
  // The dense synthesis cut at each level: gammas new above it zero.
  std::vector<FlatVector<double>> cut(h.level + 1);
  for (int level = 0; level <= h.level; ++level) {
    cut[level] = c;
    for (size_t m = forest.vertex_count(level); m < cut[level].size(); ++m) cut[level][m] = 0;
    transform->synthesise(cut[level], 0, h.level);
  }
  const auto drawn = [&](LatLon p, int level) {
    const auto t = *locate(forest.shape(), p, level);
    const Triangle& f = forest.faces(level)[t.index()];
    const auto pos = forest.positions();
    const auto& v = cut[level];
    return interpolate_gnomonic(to_unit_vector(p), pos[f[0]], pos[f[1]], pos[f[2]], v[f[0]],
                                v[f[1]], v[f[2]]);
  };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> lat(-90, 90), lon(-180, 180);
  std::vector<LatLon> points = {{90, 0},    {-90, 0},     {12.5, 180},     {12.5, -180},
                                {-40, 180}, {0, 179.999}, {27.988, 86.925}};
  for (int i = 0; i < 40; ++i) points.push_back({lat(rng), lon(rng)});
  Client http = client();
  const auto elevation = [&](LatLon p, double e) {
    char target[128];
    std::snprintf(target, sizeof target, "/v1/elevation?lat=%.17g&lon=%.17g&max_error=%g", p.lat,
                  p.lon, e);
    const Reply r = http.get(target);
    EXPECT_EQ(r.status, 200) << target << " " << r.body;
    return json::parse(r.body);
  };
  for (double e : {0.0, 10.0, 100.0, 1000.0, 10000.0, 20000.0}) {
    for (const LatLon& p : points) {
      const json j = elevation(p, e);
      const int level = j["level"].get<int>();
      const double expected = drawn(p, level);
      EXPECT_NEAR(j["value"].get<double>(), expected, 1e-9 * (1 + std::abs(expected)))
          << p.lat << "," << p.lon << " E " << e;
      EXPECT_LE(j["bound"].get<double>(), std::max(e, h.tolerance)) << p.lat << "," << p.lon;
    }
  }
  // At the raster's samples (read again here), the drawn value is within its bound of them.
  const auto raster = ingest::load_raster(kEtopo60, &error);
  ASSERT_TRUE(raster) << error;
  for (double e : {0.0, 50.0, 500.0, 5000.0}) {
    for (int row = 1; row < raster->height - 1; row += 13) {
      for (int col = 0; col < raster->width; col += 29) {
        // Longitudes to [-180, 180], as the API takes them.
        const LatLon p{raster->lat_of_row(row), std::remainder(raster->lon_of_col(col), 360.0)};
        const json j = elevation(p, e);
        EXPECT_LE(std::abs(j["value"].get<double>() - raster->at(row, col)),
                  j["bound"].get<double>())
            << p.lat << "," << p.lon << " E " << e;
      }
    }
  }
}

TEST(ServerTest, MetricsCountRequestsByEndpointAndStatusAndCacheHits) {
  RunningServer s;
  Client c(s.port());
  for (int i = 0; i < 3; ++i) c.get("/v1/patch/02");
  c.get("/v1/patch/7");
  const Reply m = c.get("/metrics");
  EXPECT_EQ(m.header("content-type"), "text/plain; version=0.0.4; charset=utf-8");
  EXPECT_NE(m.body.find("spherelet_http_requests_total{endpoint=\"patch\",status=\"200\"} 3"),
            std::string::npos)
      << m.body;
  EXPECT_NE(m.body.find("spherelet_http_requests_total{endpoint=\"patch\",status=\"400\"} 1"),
            std::string::npos);
  EXPECT_NE(m.body.find("spherelet_patch_cache_hits_total 2"), std::string::npos);
  EXPECT_NE(m.body.find("spherelet_http_request_duration_seconds_count{endpoint=\"patch\"} 4"),
            std::string::npos);
  EXPECT_NE(m.body.find("spherelet_http_response_bytes_total{endpoint=\"patch\"}"),
            std::string::npos);
}

TEST(ServerTest, KeepAliveServesManyRequestsOnOneConnection) {
  Client c = client();
  for (int i = 0; i < 50; ++i) {
    const Reply r = c.get("/v1/patch/0" + std::to_string(i % 10));
    ASSERT_EQ(r.status, 200);
    EXPECT_TRUE(r.keep_alive);
  }
}

TEST(ServerTest, PipelinedRequestsAreAnsweredInOrder) {
  Client c = client();
  std::string batch;
  const std::vector<std::string> targets = {"/v1/patch/00", "/healthz", "/v1/patch/7",
                                            "/v1/patch/01", "/v1/info"};
  for (const auto& t : targets) batch += "GET " + t + " HTTP/1.1\r\nHost: x\r\n\r\n";
  c.send_raw(batch);
  const Reply patch0 = c.read(), health = c.read(), bad = c.read(), patch1 = c.read(),
              info = c.read();
  EXPECT_EQ(patch0.status, 200);
  EXPECT_NE(patch0.header("etag").find("-00\""), std::string::npos);
  EXPECT_EQ(health.body, "ok\n");
  EXPECT_EQ(bad.status, 400);
  EXPECT_NE(patch1.header("etag").find("-01\""), std::string::npos);
  EXPECT_EQ(info.header("content-type"), "application/json");
}

TEST(ServerTest, ConcurrentClientsAllGetTheirAnswers) {
  RunningServer s;
  const std::string name = "/v1/patch/" + name_at(patch_level());
  const std::string expected = Client(s.port()).get(name).body;
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      Client c(s.port());
      for (int i = 0; i < 25; ++i) {
        const Reply r = c.get(i % 5 == 0 ? "/v1/region?bbox=-10,-10,10,10&max_error=50" : name);
        if (r.status == 200 && (i % 5 == 0 || r.body == expected)) ++ok;
      }
      (void)t;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), 8 * 25);
}

// Connections waiting to be accepted are all taken at once, not one per pass through the I/O
// threads' queue (which under load holds a handler of every open connection, so a burst of new
// connections waited seconds: scripts/reliability/load.sh). With one I/O thread and the server
// not yet running, 300 connections wait in the backlog behind one asking for /metrics; by the
// time that request is handled, every one of them must have been accepted.
TEST(ServerTest, ConnectionsWaitingInTheBacklogAreAllAcceptedAtOnce) {
  ServerOptions o = test_options();
  o.io_threads = 1;
  Server server(test_service(), o);
  constexpr int kWaiting = 300;
  net::io_context ioc;
  const tcp::endpoint at(net::ip::make_address("127.0.0.1"), server.port());
  const auto send = [&](tcp::socket& s, const std::string& target) {
    s.connect(at);
    net::write(s, net::buffer("GET " + target + " HTTP/1.1\r\nHost: x\r\n\r\n"));
  };
  tcp::socket first(ioc);
  send(first, "/metrics");
  std::vector<tcp::socket> waiting;
  for (int i = 0; i < kWaiting; ++i) send(waiting.emplace_back(ioc), "/healthz");
  server.start();
  // Every answer read at once, with a deadline, so that a broken server fails instead of hanging.
  std::vector<beast::flat_buffer> buffers(kWaiting + 1);
  std::vector<http::response<http::string_body>> answers(kWaiting + 1);
  int ok = 0;
  for (int i = 0; i <= kWaiting; ++i) {
    http::async_read(i == 0 ? first : waiting[i - 1], buffers[i], answers[i],
                     [&ok, &answers, i](beast::error_code ec, size_t) {
                       if (!ec && answers[i].result_int() == 200) ++ok;
                     });
  }
  ioc.run_for(std::chrono::seconds(30));
  EXPECT_EQ(ok, kWaiting + 1);
  const std::string gauge = "\nspherelet_http_connections " + std::to_string(kWaiting + 1) + "\n";
  EXPECT_NE(answers[0].body().find(gauge), std::string::npos) << answers[0].body();
  server.stop();
  server.wait();
}

TEST(ServerTest, ClientThatDisconnectsMidStreamDoesNotHurtOthers) {
  RunningServer s;
  {
    Client c(s.port());
    c.send(http::verb::get, "/v1/region?bbox=-180,-90,180,90&max_error=0");
    char some[512];
    c.stream().read_some(net::buffer(some));
    // Destroyed here: the socket closes with most of the stream unread.
  }
  Client other(s.port());
  EXPECT_EQ(other.get("/healthz").status, 200);
  const Reply full = other.get("/v1/region?bbox=-180,-90,180,90&max_error=0");
  EXPECT_EQ(full.status, 200);
  EXPECT_GT(full.body.size(), 10000u);
}

TEST(ServerTest, OversizedHeaderIs431AndClosed) {
  Client c = client();
  c.send(http::verb::get, "/v1/info", {{"X-Padding", std::string(20000, 'a')}});
  const Reply r = c.read();
  expect_json_error(r, 431, "header_too_large");
  EXPECT_FALSE(r.keep_alive);
  EXPECT_TRUE(c.closed_by_server());
}

// Beast checks its header limit only while a header is incomplete: 24 KB of headers arriving
// whole used to be answered 200 (found by scripts/reliability/malformed.py).
TEST(ServerTest, OversizedHeaderArrivingInOneWriteIs431AndClosed) {
  Client c = client();
  std::string headers;
  for (int i = 0; i < 3000; ++i) headers += "X-A: b\r\n";
  c.send_raw("GET /v1/info HTTP/1.1\r\nHost: x\r\n" + headers + "\r\n");
  const Reply r = c.read();
  expect_json_error(r, 431, "header_too_large");
  EXPECT_FALSE(r.keep_alive);
  EXPECT_TRUE(c.closed_by_server());
}

// A Transfer-Encoding that does not end in chunked leaves the body's length unknown (RFC 9112
// 6.1); it used to be read as no body, so the body was parsed as a second request (smuggling).
TEST(ServerTest, TransferEncodingOtherThanChunkedIs400AndClosedWithoutReadingTheBody) {
  Client c = client();
  c.send_raw(
      "GET /v1/info HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip\r\n\r\n"
      "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n");
  const Reply r = c.read();
  expect_json_error(r, 400, "bad_request");
  EXPECT_FALSE(r.keep_alive);
  EXPECT_TRUE(c.closed_by_server());
}

TEST(ServerTest, OversizedBodyIs413AndClosed) {
  Client c = client();
  const std::string body(ServerOptions{}.body_limit + 1000, 'x');
  c.send_raw("GET /v1/info HTTP/1.1\r\nHost: x\r\nContent-Length: " + std::to_string(body.size()) +
             "\r\n\r\n" + body);
  const Reply r = c.read();
  expect_json_error(r, 413, "body_too_large");
  EXPECT_TRUE(c.closed_by_server());
}

TEST(ServerTest, GarbageIs400AndClosed) {
  Client c = client();
  c.send_raw("NOT HTTP AT ALL\r\n\r\n");
  expect_json_error(c.read(), 400, "bad_request");
  EXPECT_TRUE(c.closed_by_server());
}

TEST(ServerTest, IdleAndHalfSentRequestsTimeOut) {
  ServerOptions o = test_options();
  o.idle_timeout = std::chrono::milliseconds(100);
  o.header_timeout = std::chrono::milliseconds(100);
  RunningServer s(o);
  Client idle(s.port());
  EXPECT_TRUE(idle.closed_by_server());
  Client half(s.port());
  half.send_raw("GET /v1/info HTTP/1.1\r\nHost: x\r\n");  // never finished
  EXPECT_TRUE(half.closed_by_server());
}

TEST(ServerTest, ConnectionsBeyondTheLimitGet503) {
  ServerOptions o = test_options();
  o.max_connections = 2;
  RunningServer s(o);
  Client a(s.port()), b(s.port());
  ASSERT_EQ(a.get("/healthz").status, 200);
  ASSERT_EQ(b.get("/healthz").status, 200);
  Client c(s.port());
  c.send(http::verb::get, "/healthz");
  expect_json_error(c.read(), 503, "overloaded");
  EXPECT_EQ(a.get("/healthz").status, 200);
}

TEST(ServerTest, StopFinishesInFlightRequestsThenRefusesConnections) {
  auto s = std::make_unique<RunningServer>();
  const uint16_t port = s->port();
  Client busy(port);
  busy.send(http::verb::get, "/v1/region?bbox=-180,-90,180,90&max_error=0");
  Client idle(port);
  ASSERT_EQ(idle.get("/healthz").status, 200);
  // Let the server read the region request before stopping.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  s->server().stop();
  const Reply r = busy.read();
  EXPECT_EQ(r.status, 200);
  EXPECT_GT(r.body.size(), 10000u);
  EXPECT_TRUE(busy.closed_by_server());  // after its answer, not before
  EXPECT_TRUE(idle.closed_by_server());
  s->server().wait();
  EXPECT_THROW(Client{port}, boost::system::system_error);
}

// SIGTERM begins the graceful stop: wait() returns (within a deadline, so that a server that
// ignores the signal fails the test rather than hanging it), the open idle connection is closed
// by the server, and nothing listens on the port any more. Without the server's handler the
// signal would end the test process.
TEST(ServerTest, SigtermStopsAServerThatHandlesSignals) {
  ServerOptions o = test_options();
  o.handle_signals = true;
  Server server(test_service(), o);
  server.start();
  const uint16_t port = server.port();
  Client idle(port);
  ASSERT_EQ(idle.get("/healthz").status, 200);
  std::promise<void> stopped;
  std::future<void> done = stopped.get_future();
  std::thread waiter([&] {
    server.wait();
    stopped.set_value();
  });
  std::raise(SIGTERM);
  const bool returned = done.wait_for(std::chrono::seconds(10)) == std::future_status::ready;
  if (!returned) server.stop();  // the signal did nothing: stop it so that the test can end
  waiter.join();
  EXPECT_TRUE(returned) << "wait() had not returned 10 s after SIGTERM";
  EXPECT_TRUE(idle.closed_by_server());
  EXPECT_THROW(Client{port}, boost::system::system_error);
}

TEST(ServerTest, WebFolderIsServedWithNoWayOut) {
  TempDir dir;
  const auto web = dir.path() / "web";
  std::filesystem::create_directories(web / "sub");
  std::ofstream(web / "index.html") << "<html>globe</html>";
  std::ofstream(web / "app.js") << "console.log(1);";
  std::ofstream(web / "sub" / "index.html") << "sub";
  std::ofstream(dir.path() / "secret.txt") << "secret";
  std::filesystem::create_symlink(dir.path() / "secret.txt", web / "link.txt");
  std::filesystem::create_directory_symlink(dir.path(), web / "up");
  ServerOptions o = test_options();
  o.web_root = web.string();
  RunningServer s(o);
  Client c(s.port());
  const Reply index = c.get("/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.body, "<html>globe</html>");
  EXPECT_EQ(index.header("content-type"), "text/html; charset=utf-8");
  const Reply js = c.get("/app.js?v=3");
  EXPECT_EQ(js.body, "console.log(1);");
  EXPECT_EQ(js.header("content-type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(c.get("/app.js", {{"If-None-Match", js.header("etag")}}).status, 304);
  EXPECT_EQ(c.get("/sub").body, "sub");
  for (const std::string bad :
       {"/../secret.txt", "/%2e%2e/secret.txt", "/sub/..%2f..%2fsecret.txt",
        "/sub/%2E%2E/%2E%2E/secret.txt", "/.%2e/secret.txt", "/sub\\..\\..\\secret.txt", "/%00"}) {
    SCOPED_TRACE(bad);
    const Reply r = c.get(bad);
    EXPECT_EQ(r.status, 400);
    EXPECT_EQ(r.body.find("secret\""), std::string::npos);
    EXPECT_NE(r.body, "secret");
  }
  for (const std::string out : {"/link.txt", "/up/secret.txt", "/missing.js"}) {
    SCOPED_TRACE(out);
    const Reply r = c.get(out);
    EXPECT_EQ(r.status, 404);
    EXPECT_NE(r.body, "secret");
  }
  EXPECT_EQ(c.get("/v1/info").status, 200);  // the API still wins over the folder
}

}  // namespace
}  // namespace spherelet::server::testing
