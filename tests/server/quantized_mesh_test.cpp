#include "spherelet/server/quantized_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "quantized_mesh_decoder.h"

namespace spherelet::server {
namespace {

using testing::Mesh;
using testing::parse_quantized_mesh;

// A 3 x 4 grid (columns x rows, rows from the north) of a sloping plane with one hole.
ElevationGrid plane() {
  ElevationGrid g;
  g.width = 3;
  g.height = 4;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 3; ++c) g.values.push_back(100.0 * c - 250.0 * r);
  }
  g.values[4] = std::numeric_limits<double>::quiet_NaN();
  return g;
}
const LatLonBox kBox{10, 40, 13, 44};

TEST(QuantizedMesh, PostsDecodeToTheirPlacesAndHeights) {
  const Mesh m = parse_quantized_mesh(encode_quantized_mesh(plane(), kBox, false));
  ASSERT_EQ(m.u.size(), 12u);
  EXPECT_DOUBLE_EQ(m.min_height, -750);
  EXPECT_DOUBLE_EQ(m.max_height, 200);
  const double step = 950.0 / 32767;
  int seen = 0;
  for (size_t i = 0; i < m.u.size(); ++i) {
    // u, v in 0..32767 map to columns and rows (v from the south).
    const double c = m.u[i] / 32767.0 * 2, r = 3 - m.v[i] / 32767.0 * 3;
    ASSERT_NEAR(c, std::round(c), 1e-4);
    ASSERT_NEAR(r, std::round(r), 1e-4);
    const double want = std::lround(r) == 1 && std::lround(c) == 1 ? 0.0 : 100.0 * c - 250.0 * r;
    EXPECT_NEAR(m.height[i], want, step) << r << "," << c;  // the hole reads 0 m
    ++seen;
  }
  EXPECT_EQ(seen, 12);
  EXPECT_TRUE(m.normals.empty());
}

TEST(QuantizedMesh, TrianglesCoverTheGridCounterClockwiseAndEdgesListTheirPosts) {
  const Mesh m = parse_quantized_mesh(encode_quantized_mesh(plane(), kBox, false));
  ASSERT_EQ(m.triangles.size(), 3u * 2 * 2 * 3);  // two a cell, 2 x 3 cells
  double area = 0;
  for (size_t t = 0; t < m.triangles.size(); t += 3) {
    const uint32_t a = m.triangles[t], b = m.triangles[t + 1], c = m.triangles[t + 2];
    const double twice =
        double(m.u[b] - m.u[a]) * (m.v[c] - m.v[a]) - double(m.u[c] - m.u[a]) * (m.v[b] - m.v[a]);
    EXPECT_GT(twice, 0);
    area += twice / 2;
  }
  EXPECT_NEAR(area, 32767.0 * 32767.0, 1);  // the whole tile, once
  EXPECT_EQ(m.edges[0].size(), 4u);         // west: a post per row
  EXPECT_EQ(m.edges[1].size(), 3u);         // south: a post per column
  for (uint32_t k : m.edges[0]) EXPECT_EQ(m.u[k], 0);
  for (uint32_t k : m.edges[1]) EXPECT_EQ(m.v[k], 0);
  for (uint32_t k : m.edges[2]) EXPECT_EQ(m.u[k], 32767);
  for (uint32_t k : m.edges[3]) EXPECT_EQ(m.v[k], 32767);
}

// A plane tilted eastwards (heights rising to the east): its normals lean west of up.
TEST(QuantizedMesh, NormalsAreUnitAndLeanAgainstTheSlope) {
  ElevationGrid g;
  g.width = g.height = 3;
  for (int k = 0; k < 9; ++k) g.values.push_back(20000.0 * (k % 3));
  const Mesh m = parse_quantized_mesh(encode_quantized_mesh(g, kBox, true));
  ASSERT_EQ(m.normals.size(), 9u);
  const double lon = 11.5 * std::numbers::pi / 180;
  const std::array<double, 3> east{-std::sin(lon), std::cos(lon), 0};
  for (const auto& n : m.normals) {
    EXPECT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1, 1e-3);
    EXPECT_LT(n[0] * east[0] + n[1] * east[1] + n[2] * east[2], -0.05);
  }
}

// On Mars the header is on the forest's sphere, not on WGS 84: the centre at the radius plus the
// middle height, every post (placed here on the sphere from its u, v and height) inside the
// bounding sphere, the horizon point along the centre beyond every post. The earth's stays WGS 84.
TEST(QuantizedMesh, AnotherBodysTileIsOnItsSphere) {
  constexpr double kMars = 3396190;
  const MeshEllipsoid e = mesh_ellipsoid("Mars", kMars);
  EXPECT_EQ(e.a, kMars);
  EXPECT_EQ(e.b, kMars);
  EXPECT_EQ(mesh_ellipsoid("Earth", 6371008.8).a, 6378137.0);
  EXPECT_NEAR(mesh_ellipsoid("Earth", 6371008.8).b, 6356752.314, 1e-3);
  ElevationGrid g;
  g.width = g.height = 5;
  for (int k = 0; k < 25; ++k) g.values.push_back(-4000.0 + 1500.0 * (k % 5) + 700.0 * (k / 5));
  const Mesh m = parse_quantized_mesh(encode_quantized_mesh(g, kBox, false, e));
  auto length = [](const std::array<double, 3>& v) {
    return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  };
  EXPECT_NEAR(length(m.centre), kMars + (m.min_height + m.max_height) / 2, 1e-6);
  double farthest = 0;
  for (size_t i = 0; i < m.u.size(); ++i) {
    const double lon =
        (kBox.west + m.u[i] / 32767.0 * (kBox.east - kBox.west)) * std::numbers::pi / 180;
    const double lat =
        (kBox.south + m.v[i] / 32767.0 * (kBox.north - kBox.south)) * std::numbers::pi / 180;
    const double r = kMars + m.height[i];
    const std::array<double, 3> q{r * std::cos(lat) * std::cos(lon),
                                  r * std::cos(lat) * std::sin(lon), r * std::sin(lat)};
    const std::array<double, 3> d{q[0] - m.sphere_centre[0], q[1] - m.sphere_centre[1],
                                  q[2] - m.sphere_centre[2]};
    EXPECT_LE(length(d), m.sphere_radius * (1 + 1e-9) + 1);  // u, v, h quantized: a metre
    farthest = std::max(farthest, length(q));
  }
  const double c = length(m.centre), h = length(m.horizon);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.horizon[k] / h, m.centre[k] / c, 1e-9);
  EXPECT_GE(h, farthest);
  // The same posts on the earth: the centre where WGS 84 (a = 6,378,137 m, e^2 = 0.00669437999014)
  // puts the box's middle at the middle height, computed here.
  const Mesh earth = parse_quantized_mesh(encode_quantized_mesh(g, kBox, false));
  const double lat = 42 * std::numbers::pi / 180, lon = 11.5 * std::numbers::pi / 180;
  const double e2 = 0.00669437999014, mid = (earth.min_height + earth.max_height) / 2;
  const double n = 6378137 / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
  const std::array<double, 3> wgs84{(n + mid) * std::cos(lat) * std::cos(lon),
                                    (n + mid) * std::cos(lat) * std::sin(lon),
                                    (n * (1 - e2) + mid) * std::sin(lat)};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(earth.centre[k], wgs84[k], 1e-6) << k;
}

}  // namespace
}  // namespace spherelet::server
