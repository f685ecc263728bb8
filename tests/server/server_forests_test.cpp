// Several forests on one server (server.h, docs/http.md "Forests"): /v1/forests, every route under
// /v1/forests/{name}/ and {name}@{version}/, their cache lives, and a forest file replaced under
// load. Each answer is checked against the forest files as the store reads them, and each streamed
// patch against the version its stream names, with a delimited-record decoder written here.
// (A third test file for server.h.)

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <thread>

#include "server_fixture.h"
#include "spherelet/v1/patch.pb.h"

namespace spherelet::server::testing {
namespace {

using nlohmann::json;

constexpr std::string_view kImmutable = "public, max-age=31536000, immutable";

// Two etopo60 forests that differ in every patch (their quanta), written to files.
struct TwoFiles {
  TempDir dir;
  std::filesystem::path a = dir.path() / "a.forest", b = dir.path() / "b.forest";
  TwoFiles() {
    BuildOptions o;
    o.level = 5;
    o.band = 2;
    o.quantum = 1;
    write_etopo60_forest(o, a);
    o.quantum = 4;
    write_etopo60_forest(o, b);
  }
};

const TwoFiles& files() {
  static const TwoFiles f;
  return f;
}

std::shared_ptr<const ForestService> open(const std::filesystem::path& path) {
  std::string error;
  std::shared_ptr<const ForestService> s = ForestService::open(path.string(), &error);
  if (!s) throw std::runtime_error(error);
  return s;
}

// A patch's coefficient bytes as the store holds them ("-" for none).
std::string stored(const ForestService& s, uint64_t raw) {
  const auto view = s.patch(TriangleId::from_raw(raw));
  if (!view) return "-";
  return std::string(view->coefficients.begin(), view->coefficients.end());
}

// A stream of (varint size, Patch) records, decoded here (protobuf's base-128 varint).
std::vector<spherelet::v1::Patch> decode_stream(const std::string& body) {
  std::vector<spherelet::v1::Patch> out;
  size_t at = 0;
  while (at < body.size()) {
    uint64_t size = 0;
    for (int shift = 0;; shift += 7) {
      if (at >= body.size() || shift > 28) throw std::runtime_error("bad varint");
      const auto byte = static_cast<uint8_t>(body[at++]);
      size |= uint64_t{byte & 0x7fu} << shift;
      if ((byte & 0x80u) == 0) break;
    }
    if (at + size > body.size()) throw std::runtime_error("truncated record");
    spherelet::v1::Patch p;
    if (!p.ParseFromArray(body.data() + at, static_cast<int>(size))) {
      throw std::runtime_error("bad record");
    }
    out.push_back(std::move(p));
    at += size;
  }
  return out;
}

ForestSource source(const std::string& name, const std::filesystem::path& path) {
  ForestSource s;
  s.name = name;
  s.path = path.string();
  return s;
}

std::unique_ptr<Server> two_forest_server() {
  auto server = std::make_unique<Server>(
      std::vector<ForestSource>{source("earth", files().a), source("coarse", files().b)},
      test_options());
  server->start();
  return server;
}

TEST(ServerForests, ListsEveryForestWithItsVersionAndVersionedBase) {
  const auto server = two_forest_server();
  Client c(server->port());
  const Reply r = c.get("/v1/forests");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.header("cache-control"), "no-cache");
  const json j = json::parse(r.body);
  EXPECT_EQ(j["default"], "earth");
  ASSERT_EQ(j["forests"].size(), 2u);
  const std::string names[] = {"earth", "coarse"};
  const std::filesystem::path paths[] = {files().a, files().b};
  for (int i = 0; i < 2; ++i) {
    const json& f = j["forests"][i];
    const auto held = open(paths[i]);
    EXPECT_EQ(f["name"], names[i]);
    EXPECT_EQ(f["version"], held->digest());
    EXPECT_EQ(f["default"], i == 0);
    EXPECT_EQ(f["base"], "/v1/forests/" + names[i] + "@" + held->digest());
    EXPECT_EQ(f["level"], held->header().level);
    // The info under the versioned base is that forest's.
    const Reply info = c.get(f["info"].get<std::string>());
    ASSERT_EQ(info.status, 200);
    const json ij = json::parse(info.body);
    EXPECT_EQ(ij["quantum"], held->header().quantum);
    EXPECT_EQ(ij["name"], names[i]);
    EXPECT_EQ(ij["base"], f["base"]);
    EXPECT_EQ(c.get("/v1/forests", {{"If-None-Match", r.header("etag")}}).status, 304);
  }
}

TEST(ServerForests, EachForestsRoutesAnswerFromItsOwnFile) {
  const auto server = two_forest_server();
  Client c(server->port());
  const auto a = open(files().a), b = open(files().b);
  for (const auto& [prefix, want] : std::vector<std::pair<std::string, const ForestService*>>{
           {"/v1", a.get()}, {"/v1/forests/earth", a.get()}, {"/v1/forests/coarse", b.get()}}) {
    const Reply r = c.get(prefix + "/region?bbox=-30,-20,40,50&max_error=3000");
    ASSERT_EQ(r.status, 200) << prefix << r.body;
    const auto patches = decode_stream(r.body);
    ASSERT_FALSE(patches.empty());
    for (const auto& p : patches) EXPECT_EQ(p.coefficients(), stored(*want, p.id())) << prefix;
    const Reply one = c.get(prefix + "/patch/00");
    ASSERT_EQ(one.status, 200);
    spherelet::v1::Patch p;
    ASSERT_TRUE(p.ParseFromString(one.body));
    EXPECT_EQ(p.coefficients(), stored(*want, p.id())) << prefix;
    // The two differ there, so the check can tell them apart.
    EXPECT_NE(stored(*a, p.id()), stored(*b, p.id()));
  }
}

// Versioned: immutable for a year, for every route from a forest but TileJSON (its tile URLs are
// made from the request's Host). Bare and named: revalidated. The same file under two names gives
// two info ETags (the body names the forest).
TEST(ServerForests, VersionedRoutesAreImmutableAndOthersRevalidate) {
  const auto server = two_forest_server();
  Client c(server->port());
  const std::string version = open(files().b)->digest();
  const std::vector<std::string> routes = {"/info",
                                           "/patch/00",
                                           "/region?bbox=0,0,10,10&max_error=3000",
                                           "/elevation?lat=10&lon=20",
                                           "/profile?path=0,0;10,10&samples=4",
                                           "/grid?bbox=0,0,10,10&width=4&height=4&format=json",
                                           "/tiles/terrarium.json",
                                           "/tiles/terrarium/0/0/0.png",
                                           "/quantized-mesh/layer.json",
                                           "/quantized-mesh/0/0/0.terrain"};
  for (const std::string& route : routes) {
    const Reply v = c.get("/v1/forests/coarse@" + version + route);
    ASSERT_EQ(v.status, 200) << route << ": " << v.body;
    const std::string_view life = route == "/tiles/terrarium.json" ? "no-cache" : kImmutable;
    EXPECT_EQ(v.header("cache-control"), life) << route;
    const Reply named = c.get("/v1/forests/coarse" + route);
    ASSERT_EQ(named.status, 200) << route;
    // layer.json's tiles are relative: versioned there, ?v= the version elsewhere.
    if (route != "/quantized-mesh/layer.json") {
      EXPECT_EQ(named.body, v.body) << route;
    }
    const std::string named_life = named.header("cache-control");
    EXPECT_TRUE(named_life == "no-cache" || named_life == "public, max-age=60, must-revalidate")
        << route << ": " << named_life;
    if (v.has("etag")) {
      const Reply again =
          c.get("/v1/forests/coarse@" + version + route, {{"If-None-Match", v.header("etag")}});
      EXPECT_EQ(again.status, 304) << route;
      EXPECT_EQ(again.header("cache-control"), life) << route;
    }
  }
  const Reply layer = c.get("/v1/forests/coarse/quantized-mesh/layer.json");
  const Reply versioned_layer =
      c.get("/v1/forests/coarse@" + version + "/quantized-mesh/layer.json");
  EXPECT_NE(layer.header("etag"), versioned_layer.header("etag"));  // their bodies differ
  Server twins({source("earth", files().a), source("twin", files().a)}, test_options());
  twins.start();
  Client t(twins.port());
  const Reply earth = t.get("/v1/info"), twin = t.get("/v1/forests/twin/info");
  EXPECT_EQ(json::parse(earth.body)["forest_version"], json::parse(twin.body)["forest_version"]);
  EXPECT_NE(earth.header("etag"), twin.header("etag"));
  EXPECT_EQ(t.get("/v1/forests/twin/info", {{"If-None-Match", earth.header("etag")}}).status, 200);
  twins.stop();
  twins.wait();
  // POST under a versioned base too.
  const Reply post = c.post("/v1/forests/coarse@" + version + "/elevation",
                            R"({"points": [[10, 20], [-5, 100]]})");
  EXPECT_EQ(post.status, 200) << post.body;
}

TEST(ServerForests, UnknownForestsAndVersionsAreRefusedByName) {
  const auto server = two_forest_server();
  Client c(server->port());
  expect_json_error(c.get("/v1/forests/venus/info"), 404, "unknown_forest");
  expect_json_error(c.get("/v1/forests/earth@0123456789abcdef/info"), 404, "unknown_version");
  expect_json_error(c.get("/v1/forests/earth@/patch/00"), 404, "unknown_version");
  expect_json_error(c.get("/v1/forests/%zz/info"), 400, "bad_forest");
  expect_json_error(c.get("/v1/forests/earth/openapi.json"), 404, "not_found");
  expect_json_error(c.get("/v1/forests/earth/healthz"), 404, "not_found");
  const Reply e = c.get("/v1/forests/venus/info");
  EXPECT_EQ(e.header("cache-control"), "no-store");
  EXPECT_EQ(c.get("/v1/forests/earth/info").status, 200);  // and the connection still serves
}

TEST(ServerForests, BadOrRepeatedNamesAndMissingFilesAreRefusedAtStart) {
  const auto make = [](std::vector<ForestSource> s) {
    Server server(std::move(s), test_options());
  };
  EXPECT_THROW(make({source("a/b", files().a)}), std::runtime_error);
  EXPECT_THROW(make({source("", files().a)}), std::runtime_error);
  EXPECT_THROW(make({source("a@1", files().a)}), std::runtime_error);
  EXPECT_THROW(make({source("..", files().a)}), std::runtime_error);  // a dot segment in a URL
  EXPECT_THROW(make({source(".hidden", files().a)}), std::runtime_error);
  EXPECT_THROW(make({source("x", files().a), source("x", files().b)}), std::runtime_error);
  EXPECT_THROW(make({source("x", files().dir.path() / "missing.forest")}), std::runtime_error);
}

// Other worlds (issue 18): a forest on Mars says so in /v1/forests and /v1/info, and measures its
// distances on Mars's sphere; the earth's beside it on the earth's.
TEST(ServerForests, AForestOnMarsIsMeasuredOnMarsBesideTheEarths) {
  const TempDir dir;
  BuildOptions o;
  o.level = 5;
  o.band = 2;
  o.body = "Mars";
  o.radius = 3396190;
  write_etopo60_forest(o, dir.path() / "mars.forest");
  Server server({source("earth", files().a), source("mars", dir.path() / "mars.forest")},
                test_options());
  server.start();
  Client c(server.port());
  const json list = json::parse(c.get("/v1/forests").body);
  EXPECT_EQ(list["forests"][0]["body"], "Earth");
  EXPECT_EQ(list["forests"][1]["body"], "Mars");
  EXPECT_EQ(list["forests"][1]["radius"], 3396190.0);
  const json info = json::parse(c.get("/v1/forests/mars/info").body);
  EXPECT_EQ(info["body"], "Mars");
  EXPECT_EQ(info["radius"], 3396190.0);
  EXPECT_EQ(json::parse(c.get("/v1/info").body)["radius"], 6371008.8);
  // A quarter of a meridian, pole to equator: pi / 2 radii.
  for (const auto& [prefix, radius] : std::vector<std::pair<std::string, double>>{
           {"/v1", 6371008.8}, {"/v1/forests/mars", 3396190}}) {
    const Reply r = c.get(prefix + "/profile?path=0,10;90,10&samples=3");
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_NEAR(json::parse(r.body)["length"].get<double>(), std::numbers::pi / 2 * radius, 1e-3)
        << prefix;
    // A quantized-mesh tile's centre (the header's first three doubles, body-fixed metres) lies
    // at the body's radius plus the tile's middle height (WGS 84's, about 6.37e6 m, on the
    // earth).
    const Reply t = c.get(prefix + "/quantized-mesh/0/1/0.terrain");
    ASSERT_EQ(t.status, 200) << t.body;
    ASSERT_GE(t.body.size(), 32u);
    double centre[3];
    float heights[2];
    std::memcpy(centre, t.body.data(), sizeof centre);
    std::memcpy(heights, t.body.data() + 24, sizeof heights);
    const double r_centre =
        std::sqrt(centre[0] * centre[0] + centre[1] * centre[1] + centre[2] * centre[2]) -
        (heights[0] + heights[1]) / 2.0;
    EXPECT_NEAR(r_centre, radius, radius == 3396190 ? 1e-3 : 2e4) << prefix;
  }
  server.stop();
  server.wait();
}

// A regional forest (issue 18, format 6): etopo60's samples over 60.5..109.5 E, 10.5..49.5 N,
// served beside the earth's. Its footprint is in /v1/forests and /v1/info; every answer keeps to
// it: a region outside is an empty stream that says so, the whole globe's stream is the
// footprint's own, points outside are null and inside within their bounds of the raster (GDAL's
// values), a grid across the edge has data exactly inside, tiles outside are 404, and TileJSON's
// bounds and layer.json's available tiles are those that meet the footprint (enumerated here).
TEST(ServerForests, ARegionalForestAnswersOnlyWithinItsFootprint) {
  const TempDir dir;
  BuildOptions o;
  o.level = 5;
  o.band = 2;
  o.tolerance = 50;
  o.max_level = 10;
  // With a NODATA hole of 6 x 4 samples over the Tibetan plateau.
  auto hole = [](double lat, double lon) { return lat > 30 && lat < 34 && lon > 84 && lon < 90; };
  write_etopo60_region_forest(o, {60, 10, 110, 50}, dir.path() / "asia.forest", hole);
  Server server({source("earth", files().a), source("asia", dir.path() / "asia.forest")},
                test_options());
  server.start();
  Client c(server.port());
  const json footprint = {{"west", 60.5}, {"south", 10.5}, {"east", 109.5}, {"north", 49.5}};
  const json list = json::parse(c.get("/v1/forests").body);
  EXPECT_TRUE(list["forests"][0]["footprint"].is_null());
  EXPECT_EQ(list["forests"][1]["footprint"], footprint);
  const json info = json::parse(c.get("/v1/forests/asia/info").body);
  EXPECT_EQ(info["footprint"], footprint);
  EXPECT_EQ(info["format_version"], 6);
  EXPECT_EQ(info["hole_samples"], "24");  // a uint64: a string in protobuf's JSON
  // The holes as runs along the rows of the raster written (north up from 49.5 N, 60.5 E by one
  // degree), found here from the hole's own predicate.
  const json& mask = info["holes"];
  EXPECT_EQ(mask["lon0"], 60.5);
  EXPECT_EQ(mask["lat0"], 49.5);
  EXPECT_EQ(mask["dlon"], 1.0);
  EXPECT_EQ(mask["dlat"], -1.0);
  EXPECT_EQ(mask["width"], 50);
  EXPECT_EQ(mask["height"], 40);
  json runs = json::array();
  for (int r = 0; r < 40; ++r) {
    for (int col = 0; col < 50;) {
      if (!hole(49.5 - r, 60.5 + col)) {
        ++col;
        continue;
      }
      const int begin = col;
      while (col < 50 && hole(49.5 - r, 60.5 + col)) ++col;
      for (const int x : {r, begin, col}) runs.push_back(x);
    }
  }
  EXPECT_EQ(runs.size(), 12u);  // 4 rows of one run of 6
  EXPECT_EQ(mask["runs"], runs);
  EXPECT_FALSE(json::parse(c.get("/v1/info").body).contains("footprint"));

  const std::string asia = "/v1/forests/asia";
  const Reply outside = c.get(asia + "/region?bbox=-50,-40,-10,0&max_error=0");
  ASSERT_EQ(outside.status, 200) << outside.body;
  EXPECT_EQ(outside.header("x-spherelet-coverage"), "none");
  EXPECT_EQ(outside.header("x-spherelet-footprint"), "60.5,10.5,109.5,49.5");
  EXPECT_TRUE(decode_stream(outside.body).empty());
  // Beside the footprint, under a root triangle that meets both: still nothing.
  const Reply beside = c.get(asia + "/region?bbox=50,20,60,30&max_error=0");
  EXPECT_EQ(beside.header("x-spherelet-coverage"), "none");
  EXPECT_TRUE(decode_stream(beside.body).empty());
  const Reply across = c.get(asia + "/region?bbox=40,20,70,30&max_error=0");
  EXPECT_EQ(across.header("x-spherelet-coverage"), "part");
  EXPECT_FALSE(decode_stream(across.body).empty());
  EXPECT_EQ(c.get(asia + "/region?bbox=70,20,80,30&max_error=0").header("x-spherelet-coverage"),
            "all");
  const Reply globe = c.get(asia + "/region?bbox=-180,-90,180,90&max_error=0&deep=1");
  const Reply own = c.get(asia + "/region?bbox=60.5,10.5,109.5,49.5&max_error=0&deep=1");
  ASSERT_EQ(globe.status, 200);
  EXPECT_FALSE(decode_stream(globe.body).empty());
  EXPECT_EQ(globe.body, own.body);  // nothing outside the footprint is sent
  EXPECT_EQ(json::parse(c.get("/v1/forests/earth/info").body)["footprint"], nullptr);
  EXPECT_EQ(c.get("/v1/forests/earth/region?bbox=-50,-40,-10,0&max_error=0")
                .header("x-spherelet-coverage"),
            "all");

  // Points: at etopo60's own samples inside, within their bounds; outside, null.
  const testing_gdal::Grid& g = etopo60_source();
  json points = json::array();
  std::vector<std::optional<double>> truth;
  for (int row = 0; row < g.height; row += 7) {
    for (int col = 0; col < g.width; col += 11) {
      const double lat = g.lat(row), lon = g.lon(col) > 180 ? g.lon(col) - 360 : g.lon(col);
      points.push_back({lat, lon});
      const bool in = lat >= 10.5 && lat <= 49.5 && lon >= 60.5 && lon <= 109.5 && !hole(lat, lon);
      truth.push_back(in ? std::optional<double>(g.at(row, col)) : std::nullopt);
    }
  }
  const Reply r = c.post(asia + "/elevation", json{{"points", points}, {"max_error", 0}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  const json results = json::parse(r.body)["results"];
  int inside = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const json& p = results[i];
    if (!truth[i]) {
      EXPECT_TRUE(p["value"].is_null()) << points[i];
      continue;
    }
    ++inside;
    EXPECT_LE(std::abs(p["value"].get<double>() - *truth[i]), p["bound"].get<double>())
        << points[i];
  }
  EXPECT_GT(inside, 10);
  // Every sample of the hole and of a ring round it: null exactly in the hole.
  json ring = json::array();
  for (double lat = 29.5; lat <= 34.5; lat += 1) {
    for (double lon = 83.5; lon <= 90.5; lon += 1) ring.push_back({lat, lon});
  }
  const json around = json::parse(
      c.post(asia + "/elevation", json{{"points", ring}, {"max_error", 0}}.dump()).body)["results"];
  int nulls = 0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const bool in_hole = hole(ring[i][0].get<double>(), ring[i][1].get<double>());
    EXPECT_EQ(around[i]["value"].is_null(), in_hole) << ring[i];
    nulls += in_hole;
  }
  EXPECT_EQ(nulls, 24);

  // A grid of 1-degree cells across the west edge: data from the cell centred on 60.5 E.
  const json grid =
      json::parse(c.get(asia + "/grid?bbox=50,20,70,30&width=20&height=10&format=json").body);
  for (int row = 0; row < 10; ++row) {
    for (int col = 0; col < 20; ++col) {
      EXPECT_EQ(grid["values"][row * 20 + col].is_null(), 50 + col + 0.5 < 60.5) << row << col;
    }
  }

  // Tiles: wholly outside, 404 naming the footprint; meeting it, 200.
  const Reply far = c.get(asia + "/tiles/terrarium/3/0/0.png");
  expect_json_error(far, 404, "outside_footprint");
  EXPECT_NE(far.body.find("60.5,10.5,109.5,49.5"), std::string::npos) << far.body;
  EXPECT_EQ(c.get(asia + "/tiles/terrarium/3/5/3.png").status, 200);
  EXPECT_EQ(json::parse(c.get(asia + "/tiles/terrarium.json").body)["bounds"],
            json({60.5, 10.5, 109.5, 49.5}));
  expect_json_error(c.get(asia + "/quantized-mesh/1/0/0.terrain"), 404, "outside_footprint");
  EXPECT_EQ(c.get(asia + "/quantized-mesh/1/2/1.terrain").status, 200);
  // Both roots are served (Cesium draws nothing under a root it may not load): flat outside.
  EXPECT_EQ(c.get(asia + "/quantized-mesh/0/0/0.terrain").status, 200);
  EXPECT_EQ(c.get(asia + "/quantized-mesh/0/1/0.terrain").status, 200);
  const json layer = json::parse(c.get(asia + "/quantized-mesh/layer.json").body);
  EXPECT_EQ(layer["bounds"], json({60.5, 10.5, 109.5, 49.5}));
  // Cesium's geographic scheme: 2^(z+1) x 2^z tiles of 180 / 2^z degrees, y from the south.
  for (int z = 0; z < static_cast<int>(layer["available"].size()) && z <= 4; ++z) {
    const double size = 180.0 / (1 << z);
    for (int x = 0; x < (2 << z); ++x) {
      for (int y = 0; y < (1 << z); ++y) {
        const double west = -180 + x * size, south = -90 + y * size;
        const bool meets =
            west < 109.5 && west + size > 60.5 && south < 49.5 && south + size > 10.5;
        const bool served = z == 0 || meets;  // the roots always
        bool listed = false;
        for (const json& range : layer["available"][z]) {
          listed = listed || (x >= range["startX"] && x <= range["endX"] && y >= range["startY"] &&
                              y <= range["endY"]);
        }
        EXPECT_EQ(listed, served) << z << "/" << x << "/" << y;
      }
    }
  }
  server.stop();
  server.wait();
}

// The served file, replaced by rename (as `spherelet build` writes) while clients stream: every
// request answered 200, every stream's patches all of the version its header names, and both
// versions seen. A damaged replacement leaves the version served as it was.
TEST(ServerForests, ReplacingTheFileUnderLoadLosesNoRequestAndNeverMixesVersions) {
  const TempDir dir;
  const std::filesystem::path live = dir.path() / "live.forest";
  std::filesystem::copy_file(files().a, live);
  ServerOptions options = test_options();
  options.watch_interval = std::chrono::milliseconds(20);
  Server server({source("earth", live)}, options);
  server.start();
  const auto a = open(files().a), b = open(files().b);
  const std::map<std::string, const ForestService*> by_version = {{a->digest(), a.get()},
                                                                  {b->digest(), b.get()}};

  std::atomic<bool> done{false};
  std::atomic<int> failures{0}, mixed{0}, streams{0};
  std::mutex seen_mutex;
  std::set<std::string> seen;
  const auto client = [&] {
    Client c(server.port());
    while (!done.load()) {
      const Reply r = c.get("/v1/region?bbox=-180,-90,180,90&max_error=2500");
      const std::string version = r.header("x-spherelet-forest-version");
      if (r.status != 200 || by_version.count(version) == 0) {
        ++failures;
        continue;
      }
      const ForestService& want = *by_version.at(version);
      for (const auto& p : decode_stream(r.body)) {
        if (stored(want, p.id()) != p.coefficients()) ++mixed;
      }
      ++streams;
      std::lock_guard lock(seen_mutex);
      seen.insert(version);
    }
  };
  std::vector<std::thread> clients;
  for (int i = 0; i < 3; ++i) clients.emplace_back(client);
  const auto replace_with = [&](const std::filesystem::path& from) {
    const std::filesystem::path next = dir.path() / "next.forest";
    std::filesystem::copy_file(from, next, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::rename(next, live);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  };
  for (int round = 0; round < 6; ++round) replace_with(round % 2 == 0 ? files().b : files().a);
  // A truncated file: refused, the last version kept.
  {
    std::ofstream(dir.path() / "next.forest", std::ios::binary | std::ios::trunc) << "SPHR";
    std::filesystem::rename(dir.path() / "next.forest", live);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  done = true;
  for (auto& t : clients) t.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(mixed.load(), 0);
  EXPECT_GT(streams.load(), 6);
  EXPECT_EQ(seen.size(), 2u);
  Client c(server.port());
  const json info = json::parse(c.get("/v1/info").body);
  EXPECT_EQ(info["forest_version"], open(files().a)->digest());  // the last good one
  server.stop();
  server.wait();
}

// Server::reload (what SIGHUP does), with the watch off: the new version once reloaded, and the
// old versioned routes refused by name.
TEST(ServerForests, ReloadPicksUpAReplacedFile) {
  const TempDir dir;
  const std::filesystem::path live = dir.path() / "live.forest";
  std::filesystem::copy_file(files().a, live);
  ServerOptions options = test_options();
  options.watch_interval = std::chrono::milliseconds(0);
  Server server({source("earth", live)}, options);
  server.start();
  Client c(server.port());
  const std::string a = open(files().a)->digest(), b = open(files().b)->digest();
  EXPECT_EQ(json::parse(c.get("/v1/info").body)["forest_version"], a);
  std::filesystem::copy_file(files().b, dir.path() / "next.forest");
  std::filesystem::rename(dir.path() / "next.forest", live);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(json::parse(c.get("/v1/info").body)["forest_version"], a);  // no watch: not yet
  server.reload();
  std::string now;
  for (int i = 0; i < 200 && now != b; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    now = json::parse(c.get("/v1/info").body)["forest_version"];
  }
  EXPECT_EQ(now, b);
  expect_json_error(c.get("/v1/forests/earth@" + a + "/info"), 404, "unknown_version");
  EXPECT_EQ(c.get("/v1/forests/earth@" + b + "/info").status, 200);
  server.stop();
  server.wait();
}

}  // namespace
}  // namespace spherelet::server::testing
