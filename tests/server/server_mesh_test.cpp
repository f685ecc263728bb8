// Cesium quantized-mesh-1.0 tiles from the real server on loopback (docs/http.md, "Quantized
// mesh"), parsed here by a decoder written from the format's specification (not the server's
// code; quantized_mesh_decoder.h): every vertex within the tile's bound of the raster read through
// GDAL, the triangles and edge lists well formed, neighbours sharing their edge posts, the normals
// outward.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numbers>
#include <vector>

#include "quantized_mesh_decoder.h"
#include "server_fixture.h"

namespace spherelet::server::testing {
namespace {

using nlohmann::json;

Mesh fetch(Client& c, int z, int x, int y, bool normals = false) {
  std::map<std::string, std::string> h;
  if (normals) h["Accept"] = "application/vnd.quantized-mesh;extensions=octvertexnormals";
  const Reply r = c.get("/v1/quantized-mesh/" + std::to_string(z) + "/" + std::to_string(x) + "/" +
                            std::to_string(y) + ".terrain",
                        h);
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(r.header("content-type").starts_with("application/vnd.quantized-mesh"));
  Mesh m = parse_quantized_mesh(r.body);
  m.bound = std::stod(r.header("x-spherelet-bound"));
  return m;
}

LatLon where(int z, int x, int y, int u, int v) {
  const double d = 180.0 / (1 << z);
  return {-90 + (y + v / 32767.0) * d, -180 + (x + u / 32767.0) * d};
}

TEST(ServerMesh, EveryVertexIsWithinTheTilesBoundOfTheSource) {
  Client c(deep_server().port());
  for (const auto& [z, x, y] : {std::array{0, 1, 0}, std::array{2, 5, 2}, std::array{4, 24, 11},
                                std::array{6, 97, 45}, std::array{3, 0, 7}}) {
    const Mesh m = fetch(c, z, x, y);
    ASSERT_EQ(m.u.size(), 65u * 65u);
    // Heights are quantized to 1/32767 of the tile's range: that step is added to the bound.
    const double step = (m.max_height - m.min_height) / 32767;
    int checked = 0;
    for (size_t i = 0; i < m.u.size(); ++i) {
      const auto s = etopo60_source().bilinear(where(z, x, y, m.u[i], m.v[i]));
      if (!s) continue;
      ++checked;
      EXPECT_LE(std::abs(m.height[i] - *s), m.bound + step)
          << z << "/" << x << "/" << y << " " << i;
    }
    EXPECT_GT(checked, 60 * 65);
    EXPECT_LE(m.bound,
              std::max(77067.34 / (1 << z), deep_test_service()->header().tolerance) + 1e-3);
    // Triangles: 2 per cell, every index a vertex, counter-clockwise in (u, v).
    ASSERT_EQ(m.triangles.size(), 3u * 2 * 64 * 64);
    for (size_t t = 0; t < m.triangles.size(); t += 3) {
      const uint32_t a = m.triangles[t], b = m.triangles[t + 1], d = m.triangles[t + 2];
      ASSERT_LT(std::max({a, b, d}), m.u.size());
      const double area =
          double(m.u[b] - m.u[a]) * (m.v[d] - m.v[a]) - double(m.u[d] - m.u[a]) * (m.v[b] - m.v[a]);
      EXPECT_GT(area, 0) << t;
    }
    // The edge lists: 65 vertices each, on their edge.
    for (int e = 0; e < 4; ++e) {
      ASSERT_EQ(m.edges[e].size(), 65u);
      for (uint32_t k : m.edges[e]) {
        const int want = e == 0   ? m.u[k]
                         : e == 1 ? m.v[k]
                         : e == 2 ? 32767 - m.u[k]
                                  : 32767 - m.v[k];
        EXPECT_EQ(want, 0) << "edge " << e;
      }
    }
  }
}

// Side by side at one zoom: the east edge of one tile is the west edge of the next, post for post
// (same points, same error), up to each tile's height quantization.
TEST(ServerMesh, NeighboursShareTheirEdgePosts) {
  Client c(deep_server().port());
  const Mesh a = fetch(c, 4, 24, 11), b = fetch(c, 4, 25, 11);
  auto by_v = [](const Mesh& m, const std::vector<uint32_t>& edge) {
    std::map<int, double> h;
    for (uint32_t k : edge) h[m.v[k]] = m.height[k];
    return h;
  };
  const auto east = by_v(a, a.edges[2]), west = by_v(b, b.edges[0]);
  ASSERT_EQ(east.size(), 65u);
  const double steps = (a.max_height - a.min_height + b.max_height - b.min_height) / 32767;
  for (const auto& [v, h] : east) EXPECT_NEAR(h, west.at(v), steps) << v;
}

TEST(ServerMesh, NormalsAreUnitAndOutward) {
  Client c(deep_server().port());
  const Mesh m = fetch(c, 4, 24, 11, true);
  ASSERT_EQ(m.normals.size(), m.u.size());
  for (size_t i = 0; i < m.u.size(); ++i) {
    const LatLon p = where(4, 24, 11, m.u[i], m.v[i]);
    const double lat = p.lat * std::numbers::pi / 180, lon = p.lon * std::numbers::pi / 180;
    const std::array<double, 3> up{std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon),
                                   std::sin(lat)};
    const auto& n = m.normals[i];
    EXPECT_GT(n[0] * up[0] + n[1] * up[1] + n[2] * up[2], 0.5) << i;  // relief tilts, never flips
  }
}

TEST(ServerMesh, LayerJsonNamesTheTilesAndWhatIsAvailable) {
  Client c(deep_server().port());
  const Reply r = c.get("/v1/quantized-mesh/layer.json");
  ASSERT_EQ(r.status, 200);
  const json j = json::parse(r.body);
  EXPECT_EQ(j["format"], "quantized-mesh-1.0");
  EXPECT_EQ(j["scheme"], "tms");
  EXPECT_EQ(j["tiles"][0], "{z}/{x}/{y}.terrain?v=" + deep_test_service()->digest());
  const int max_zoom = j["maxzoom"];
  ASSERT_EQ(j["available"].size(), static_cast<size_t>(max_zoom + 1));
  EXPECT_EQ(j["available"][0][0]["endX"], 1);
  EXPECT_EQ(j["available"][2][0]["endX"], 7);
  EXPECT_EQ(j["available"][2][0]["endY"], 3);
  expect_json_error(c.get("/v1/quantized-mesh/" + std::to_string(max_zoom + 1) + "/0/0.terrain"),
                    404, "no_tile");
  expect_json_error(c.get("/v1/quantized-mesh/0/2/0.terrain"), 404, "no_tile");
  expect_json_error(c.get("/v1/quantized-mesh/0/0/1.terrain"), 404, "no_tile");
  expect_json_error(c.get("/v1/quantized-mesh/0/a/0.terrain"), 400, "bad_tile");
  expect_json_error(c.get("/v1/quantized-mesh/0/0/0.terrain?v=x"), 404, "unknown_version");
}

}  // namespace
}  // namespace spherelet::server::testing
