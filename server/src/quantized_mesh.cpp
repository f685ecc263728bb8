#include "spherelet/server/quantized_mesh.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <vector>

#include "spherelet/core/vec3.h"

namespace spherelet::server {
namespace {

constexpr int kQuantized = 32767;

// Geodetic (lat, lon, h) to body-fixed Cartesian metres on e.
Vec3 ecef(const MeshEllipsoid& e, double lat_deg, double lon_deg, double h) {
  const double e2 = e.e2;
  const double lat = lat_deg * std::numbers::pi / 180, lon = lon_deg * std::numbers::pi / 180;
  const double n = e.a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
  return {(n + h) * std::cos(lat) * std::cos(lon), (n + h) * std::cos(lat) * std::sin(lon),
          (n * (1 - e2) + h) * std::sin(lat)};
}

// The ellipsoid's outward normal at (lat, lon), for the normals' local frame.
Vec3 up(double lat_deg, double lon_deg) {
  const double lat = lat_deg * std::numbers::pi / 180, lon = lon_deg * std::numbers::pi / 180;
  return {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
}

struct Writer {
  std::string out;
  template <typename T>
  void put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // little-endian, as the format is
    out.append(b, sizeof(T));
  }
  void pad(size_t to) {
    while (out.size() % to != 0) out += '\0';
  }
};

uint16_t zigzag(int v) {
  return static_cast<uint16_t>((v << 1) ^ (v >> 31));
}

// Cesium's horizon-culling point (EllipsoidalOccluder.computeHorizonCullingPoint): along the
// direction of the centre, in the ellipsoid's scaled space, far enough that every point is below
// its horizon.
Vec3 horizon_point(const MeshEllipsoid& e, const Vec3& centre, const std::vector<Vec3>& points) {
  const Vec3 radii{e.a, e.a, e.b};
  auto scaled = [&](const Vec3& p) { return Vec3{p.x / radii.x, p.y / radii.y, p.z / radii.z}; };
  const Vec3 d = normalized(scaled(centre));
  double magnitude = 0;
  for (const Vec3& p : points) {
    const Vec3 s = scaled(p);
    const double m2 = dot(s, s), m = std::sqrt(m2);
    const Vec3 u = s * (1 / m);
    const double cos_alpha = dot(u, d), sin_alpha = norm(cross(u, d));
    const double cos_beta = 1 / m, sin_beta = std::sqrt(std::max(0.0, m2 - 1)) * cos_beta;
    const double denom = cos_alpha * cos_beta - sin_alpha * sin_beta;
    magnitude = std::max(magnitude, denom > 0 ? 1 / denom : 1e9);
  }
  const Vec3 s = d * magnitude;
  return {s.x * radii.x, s.y * radii.y, s.z * radii.z};
}

// Oct encoding (Cesium's AttributeCompression.octEncode, range 255) of a unit vector.
std::array<uint8_t, 2> oct_encode(const Vec3& n) {
  const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  double x = n.x / l1, y = n.y / l1;
  if (n.z < 0) {
    const double ox = x, oy = y;
    x = (1 - std::abs(oy)) * (ox >= 0 ? 1 : -1);
    y = (1 - std::abs(ox)) * (oy >= 0 ? 1 : -1);
  }
  auto q = [](double v) {
    return static_cast<uint8_t>(std::lround((std::clamp(v, -1.0, 1.0) * 0.5 + 0.5) * 255));
  };
  return {q(x), q(y)};
}

}  // namespace

MeshEllipsoid mesh_ellipsoid(std::string_view body, double radius) {
  if (body == "Earth") return {};
  return {radius, radius, 0};
}

std::string encode_quantized_mesh(const ElevationGrid& g, const LatLonBox& box, bool normals,
                                  const MeshEllipsoid& e) {
  assert(g.width >= 2 && g.height >= 2);
  const int cols = g.width, rows = g.height;
  const size_t n = static_cast<size_t>(cols) * rows;
  const double width = box_width_degrees(box);
  std::vector<double> h(n), lat(n), lon(n);
  for (size_t i = 0; i < n; ++i) {
    h[i] = std::isnan(g.values[i]) ? 0.0 : g.values[i];
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    lat[i] = box.north - r * (box.north - box.south) / (rows - 1);
    lon[i] = box.west + c * width / (cols - 1);
  }
  const double lo = *std::min_element(h.begin(), h.end()),
               hi = *std::max_element(h.begin(), h.end());
  std::vector<Vec3> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = ecef(e, lat[i], lon[i], h[i]);
  const double mid_lat = (box.north + box.south) / 2, mid_lon = box.west + width / 2;
  const Vec3 centre = ecef(e, mid_lat, mid_lon, (lo + hi) / 2);
  double radius = 0;
  for (const Vec3& q : p) radius = std::max(radius, norm(q - centre));
  Writer w;
  for (double v : {centre.x, centre.y, centre.z}) w.put(v);
  w.put(static_cast<float>(lo));
  w.put(static_cast<float>(hi));
  for (double v : {centre.x, centre.y, centre.z, radius}) w.put(v);
  const Vec3 horizon = horizon_point(e, centre, p);
  for (double v : {horizon.x, horizon.y, horizon.z}) w.put(v);
  // Two counter-clockwise triangles (seen from outside: u east, v north) per grid cell.
  const auto id = [cols](int r, int c) { return static_cast<uint32_t>(r * cols + c); };
  std::vector<uint32_t> tri;
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const uint32_t nw = id(r, c), ne = id(r, c + 1), sw = id(r + 1, c), se = id(r + 1, c + 1);
      tri.insert(tri.end(), {sw, se, ne, sw, ne, nw});
    }
  }
  // The high-water-mark index code needs each vertex to first appear as the next number: the
  // vertices are written in the order the triangles first use them.
  std::vector<uint32_t> renumber(n, UINT32_MAX), order;
  order.reserve(n);
  for (uint32_t& k : tri) {
    if (renumber[k] == UINT32_MAX) {
      renumber[k] = static_cast<uint32_t>(order.size());
      order.push_back(k);
    }
    k = renumber[k];
  }
  w.put(static_cast<uint32_t>(n));
  // u grows east, v north: row r of the grid (from the north) is v = (rows - 1 - r) / (rows - 1).
  std::vector<int> u, v, q;
  for (uint32_t i : order) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    u.push_back(static_cast<int>(std::lround(static_cast<double>(c) * kQuantized / (cols - 1))));
    v.push_back(
        static_cast<int>(std::lround(static_cast<double>(rows - 1 - r) * kQuantized / (rows - 1))));
    q.push_back(hi > lo ? static_cast<int>(std::lround((h[i] - lo) / (hi - lo) * kQuantized)) : 0);
  }
  for (const std::vector<int>* a : {&u, &v, &q}) {
    int last = 0;
    for (int x : *a) {
      w.put(zigzag(x - last));
      last = x;
    }
  }
  const bool wide = n > 65536;
  w.pad(wide ? 4 : 2);
  auto index = [&](uint32_t k) {
    if (wide) {
      w.put(k);
    } else {
      w.put(static_cast<uint16_t>(k));
    }
  };
  w.put(static_cast<uint32_t>(tri.size() / 3));
  uint32_t highest = 0;
  for (uint32_t k : tri) {
    index(highest - k);  // 0 names the next new vertex
    if (k == highest) ++highest;
  }
  // The edges (west, south, east, north), in the new numbering.
  auto edge = [&](int r0, int c0, int dr, int dc, int count) {
    w.put(static_cast<uint32_t>(count));
    for (int k = 0; k < count; ++k) index(renumber[id(r0 + k * dr, c0 + k * dc)]);
  };
  edge(0, 0, 1, 0, rows);
  edge(rows - 1, 0, 0, 1, cols);
  edge(0, cols - 1, 1, 0, rows);
  edge(0, 0, 0, 1, cols);
  if (normals) {
    w.put(static_cast<uint8_t>(1));  // octvertexnormals
    w.put(static_cast<uint32_t>(2 * n));
    for (uint32_t i : order) {
      const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
      // Central differences across the grid in ECEF; the normal of their cross product, outward.
      const Vec3 east = p[id(r, std::min(c + 1, cols - 1))] - p[id(r, std::max(c - 1, 0))];
      const Vec3 north = p[id(std::max(r - 1, 0), c)] - p[id(std::min(r + 1, rows - 1), c)];
      Vec3 nrm = cross(east, north);
      const Vec3 outward = up(lat[i], lon[i]);
      if (norm(nrm) < 1e-9) nrm = outward;  // a pole's row: no east direction
      nrm = normalized(nrm);
      if (dot(nrm, outward) < 0) nrm = -nrm;
      for (uint8_t b : oct_encode(nrm)) w.put(b);
    }
  }
  return std::move(w.out);
}

}  // namespace spherelet::server
