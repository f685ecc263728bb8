// Map tiles from the real server on loopback (docs/http.md, "Tiles"): PNGs decoded here by libpng
// and the encodings' own formulas, each pixel checked against the raster read through GDAL.

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <vector>

#include "server_fixture.h"

namespace spherelet::server::testing {
namespace {

using nlohmann::json;

struct Tile {
  int z = 0, x = 0, y = 0;
  std::vector<double> metres;  // 256 x 256, row by row from the north
  double bound = 0;
};

// The pixel's centre by the Mercator inverse, written here: lat = atan(sinh(pi (1 - 2 y / n))).
LatLon pixel_centre(const Tile& t, int col, int row) {
  const double n = std::ldexp(1.0, t.z);
  const double lon = (t.x + (col + 0.5) / 256) / n * 360 - 180;
  const double y = std::numbers::pi * (1 - 2 * (t.y + (row + 0.5) / 256) / n);
  return {std::atan(std::sinh(y)) * 180 / std::numbers::pi, lon};
}

Tile fetch_tile(Client& c, const std::string& encoding, int z, int x, int y) {
  Tile t{z, x, y, {}, 0};
  const Reply r = c.get("/v1/tiles/" + encoding + "/" + std::to_string(z) + "/" +
                        std::to_string(x) + "/" + std::to_string(y) + ".png");
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.header("content-type"), "image/png");
  t.bound = std::stod(r.header("x-spherelet-bound"));
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  EXPECT_TRUE(png_image_begin_read_from_memory(&image, r.body.data(), r.body.size()));
  image.format = PNG_FORMAT_RGB;
  EXPECT_EQ(image.width, 256u);
  EXPECT_EQ(image.height, 256u);
  std::vector<uint8_t> rgb(PNG_IMAGE_SIZE(image));
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr));
  for (size_t i = 0; i + 2 < rgb.size(); i += 3) {
    const uint8_t* p = &rgb[i];
    t.metres.push_back(encoding == "terrarium"
                           ? p[0] * 256.0 + p[1] + p[2] / 256.0 - 32768.0
                           : -10000.0 + (p[0] * 65536.0 + p[1] * 256.0 + p[2]) * 0.1);
  }
  return t;
}

// Every pixel within the tile's stated bound of the raster's bilinear surface.
void expect_within_bound(const Tile& t) {
  int checked = 0;
  for (int row = 0; row < 256; ++row) {
    for (int col = 0; col < 256; ++col) {
      const auto s = etopo60_source().bilinear(pixel_centre(t, col, row));
      if (!s) continue;
      ++checked;
      ASSERT_LE(std::abs(t.metres[row * 256 + col] - *s), t.bound)
          << t.z << "/" << t.x << "/" << t.y << " pixel " << col << "," << row;
    }
  }
  EXPECT_GT(checked, 256 * 200);
}

TEST(ServerTiles, EveryPixelIsWithinTheTilesBoundOfTheSource) {
  Client c(deep_server().port());
  for (const auto& [z, x, y] : {std::array{0, 0, 0}, std::array{2, 2, 1}, std::array{4, 11, 6},
                                std::array{6, 47, 27}, std::array{7, 114, 53}}) {
    for (const std::string encoding : {"terrarium", "mapbox"}) {
      const Tile t = fetch_tile(c, encoding, z, x, y);
      expect_within_bound(t);
      // Half a pixel at the tile's centre, or the forest's measured tolerance T.
      const double half_pixel = 2 * std::numbers::pi * 6371008.8 *
                                std::cos(pixel_centre(t, 128, 128).lat * std::numbers::pi / 180) /
                                (std::ldexp(1.0, z) * 256) / 2;
      EXPECT_LE(t.bound, std::max(half_pixel, deep_test_service()->header().tolerance) + 0.06) << z;
    }
  }
}

// Side by side, the two tiles' outermost columns: each within its bound of the source, so they
// differ by no more than both bounds and the source's own step between them.
TEST(ServerTiles, NeighboursAgreeAcrossTheirSharedEdge) {
  Client c(deep_server().port());
  const Tile a = fetch_tile(c, "terrarium", 5, 23, 12), b = fetch_tile(c, "terrarium", 5, 24, 12);
  const Tile below = fetch_tile(c, "terrarium", 5, 23, 13);
  for (int k = 0; k < 256; ++k) {
    const double across = *etopo60_source().bilinear(pixel_centre(a, 255, k)) -
                          *etopo60_source().bilinear(pixel_centre(b, 0, k));
    EXPECT_LE(std::abs(a.metres[k * 256 + 255] - b.metres[k * 256] - across), a.bound + b.bound);
    const double down = *etopo60_source().bilinear(pixel_centre(a, k, 255)) -
                        *etopo60_source().bilinear(pixel_centre(below, k, 0));
    EXPECT_LE(std::abs(a.metres[255 * 256 + k] - below.metres[k] - down), a.bound + below.bound);
  }
}

// A tile asked again is the server's tile cache's (X-Spherelet-Cache), with the same bytes and
// headers as when it was made; the other encoding of the same z/x/y is another tile.
TEST(ServerTiles, ARepeatedTileComesFromTheCacheUnchanged) {
  Client c(deep_server().port());
  const std::string path = "/v1/tiles/terrarium/5/30/9.png";  // asked by no other test
  const Reply first = c.get(path), again = c.get(path);
  ASSERT_EQ(first.status, 200);
  ASSERT_EQ(again.status, 200);
  EXPECT_EQ(first.header("x-spherelet-cache"), "miss");
  EXPECT_EQ(again.header("x-spherelet-cache"), "hit");
  EXPECT_EQ(again.body, first.body);
  for (const char* h : {"x-spherelet-bound", "x-spherelet-level", "etag", "content-type"}) {
    EXPECT_EQ(again.header(h), first.header(h)) << h;
  }
  EXPECT_EQ(c.get("/v1/tiles/mapbox/5/30/9.png").header("x-spherelet-cache"), "miss");
  expect_within_bound(fetch_tile(c, "terrarium", 5, 30, 9));
}

TEST(ServerTiles, TileJsonDescribesTheTilesAndNamesTheVersion) {
  Client c(deep_server().port());
  const Reply r = c.get("/v1/tiles/terrarium.json");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.header("content-type"), "application/json");
  const json j = json::parse(r.body);
  const std::string digest = deep_test_service()->digest();
  EXPECT_EQ(j["tilejson"], "3.0.0");
  EXPECT_EQ(j["version"], digest);
  EXPECT_EQ(j["encoding"], "terrarium");
  EXPECT_EQ(j["minzoom"], 0);
  EXPECT_NE(j["attribution"].get<std::string>().find("ETOPO60"), std::string::npos);
  // Level-12 edges of the icosahedron: 1.72 km; zoom 7's equatorial pixels (1.22 km) the first
  // no wider.
  EXPECT_EQ(j["maxzoom"], 7);
  const std::string url = j["tiles"][0];
  const std::string base = "/v1/forests/earth@" + digest;
  EXPECT_EQ(url, "http://127.0.0.1" + base + "/tiles/terrarium/{z}/{x}/{y}.png");
  // The versioned URLs (the path, or ?v= as older TileJSON had it) are immutable; the bare one
  // revalidates; an ETag gives 304.
  const Reply v = c.get(base + "/tiles/terrarium/3/5/3.png");
  EXPECT_EQ(v.status, 200);
  EXPECT_EQ(v.header("cache-control"), "public, max-age=31536000, immutable");
  const Reply q = c.get("/v1/tiles/terrarium/3/5/3.png?v=" + digest);
  EXPECT_EQ(q.header("cache-control"), "public, max-age=31536000, immutable");
  EXPECT_EQ(q.body, v.body);
  const Reply bare = c.get("/v1/tiles/terrarium/3/5/3.png");
  EXPECT_EQ(bare.header("cache-control"), "no-cache");
  EXPECT_EQ(bare.body, v.body);
  EXPECT_EQ(c.get("/v1/tiles/terrarium/3/5/3.png", {{"If-None-Match", bare.header("etag")}}).status,
            304);
  expect_json_error(c.get("/v1/tiles/terrarium/3/5/3.png?v=0000"), 404, "unknown_version");
}

TEST(ServerTiles, BadTileRequestsNameTheProblem) {
  Client c(deep_server().port());
  expect_json_error(c.get("/v1/tiles/terrarium/8/0/0.png"), 404, "no_tile");  // beyond maxzoom
  expect_json_error(c.get("/v1/tiles/terrarium/2/4/0.png"), 404, "no_tile");
  expect_json_error(c.get("/v1/tiles/terrarium/2/0/4.png"), 404, "no_tile");
  expect_json_error(c.get("/v1/tiles/terrarium/99999999999/0/0.png"), 400, "bad_tile");
  expect_json_error(c.get("/v1/tiles/terrarium/1/-1/0.png"), 400, "bad_tile");
  // Paths of another shape are no route (routes.h): 404, naming the description.
  expect_json_error(c.get("/v1/tiles/terrarium/1/0/0.jpg"), 404, "not_found");
  expect_json_error(c.get("/v1/tiles/terrarium/1/0.png"), 404, "not_found");
  expect_json_error(c.get("/v1/tiles/terrarium/1/0/0/0.png"), 404, "not_found");
  expect_json_error(c.get("/v1/tiles/terrarium/1/0/.png"), 404, "not_found");
  expect_json_error(c.get("/v1/tiles/webp/1/0/0.png"), 404, "unknown_encoding");
  expect_json_error(c.get("/v1/tiles/lerc.json"), 404, "unknown_encoding");
  expect_json_error(c.get("/v1/tiles/terrarium/1/0/0.png?x=1"), 400, "unknown_parameter");
  expect_json_error(c.get("/v1/tiles/terrarium.json?v=1"), 400, "unknown_parameter");
  // Nothing disturbed: the next tile is served.
  EXPECT_EQ(c.get("/v1/tiles/mapbox/1/1/0.png").status, 200);
}

}  // namespace
}  // namespace spherelet::server::testing
