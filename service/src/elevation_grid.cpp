#include "spherelet/service/elevation_grid.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include "spherelet/core/point_location.h"

namespace spherelet {
namespace {

ElevationGrid collect(const std::vector<std::optional<Elevation>>& found, size_t rows,
                      size_t columns) {
  ElevationGrid g;
  g.width = static_cast<int>(columns);
  g.height = static_cast<int>(rows);
  g.values.assign(found.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < found.size(); ++i) {
    if (!found[i]) continue;
    g.values[i] = found[i]->value;
    g.bound = std::max(g.bound, found[i]->bound);
    g.level = std::max(g.level, found[i]->level);
  }
  return g;
}

// A grid's points are the products of its rows' latitudes and its columns' longitudes: their
// unit vectors (to_unit_vector's, bit for bit) take two sines and cosines per row and column, not
// four per point, which would cost as much as the synthesis of a tile.
ElevationGrid evaluate(const ForestService& service, const std::vector<double>& lats,
                       const std::vector<double>& lons, double max_error) {
  if (!service.header().bounds_against_source()) {
    // Before version 3 a point's value comes from its latitude and longitude (representation_at):
    // the grid asks exactly what a single GET /v1/elevation would.
    std::vector<LatLon> at;
    at.reserve(lats.size() * lons.size());
    for (double lat : lats) {
      for (double lon : lons) at.push_back({lat, lon});
    }
    return collect(service.elevations(at, max_error), lats.size(), lons.size());
  }
  std::vector<std::array<double, 2>> column(lons.size());
  for (size_t c = 0; c < lons.size(); ++c) {
    const double lo = lons[c] * kDegree;
    column[c] = {std::cos(lo), std::sin(lo)};
  }
  std::vector<Vec3> points;
  points.reserve(lats.size() * lons.size());
  for (double lat : lats) {
    const double la = lat * kDegree, cos_la = std::cos(la), sin_la = std::sin(la);
    for (const auto& [cos_lo, sin_lo] : column)
      points.push_back({cos_la * cos_lo, cos_la * sin_lo, sin_la});
  }
  return collect(service.elevations(points, max_error), lats.size(), lons.size());
}

}  // namespace

double tile_max_error(const TileAddress& t, int pixels, double radius) {
  return pixel_ground_size(t.z, pixels, tile_point(t, 0.5, 0.5).lat, radius) / 2;
}

namespace {

// The ground length of an edge of the forest's finest triangles (the roots' halved per level), on
// the forest's body.
double finest_edge(const ForestService& service) {
  const ForestHeader& h = service.header();
  const auto c = *triangle_vertices(base_shape(h.shape), TriangleId::root(0));
  const double root_edge = std::atan2(norm(cross(c[0], c[1])), dot(c[0], c[1])) * h.radius;
  return std::ldexp(root_edge, -(h.has_deep_levels() ? h.deep_level : h.level));
}

constexpr int kMaxGeographicZoom = 24;

}  // namespace

int tile_max_zoom(const ForestService& service, int pixels) {
  return zoom_for_ground_size(finest_edge(service), pixels, service.header().radius);
}

std::optional<std::string> check_geographic_tile(const TileAddress& t, int max_zoom) {
  if (t.z < 0 || t.z > max_zoom) {
    return "zoom " + std::to_string(t.z) + " outside 0.." + std::to_string(max_zoom);
  }
  const uint64_t rows = uint64_t{1} << t.z;
  if (t.x >= 2 * rows || t.y >= rows) {
    return "tile " + std::to_string(t.x) + "/" + std::to_string(t.y) + " outside 0.." +
           std::to_string(2 * rows - 1) + "/0.." + std::to_string(rows - 1) + " at zoom " +
           std::to_string(t.z);
  }
  return std::nullopt;
}

LatLonBox geographic_tile_box(const TileAddress& t) {
  assert(!check_geographic_tile(t, 30));
  const double d = std::ldexp(180.0, -t.z);  // exact: a power of two of 180
  const double west = -180 + t.x * d, south = -90 + t.y * d;
  return {west, south, west + d, south + d};
}

int geographic_max_zoom(const ForestService& service, int posts) {
  const double edge = finest_edge(service);
  const double degree = service.header().radius * std::numbers::pi / 180;
  int z = 0;
  while (z < kMaxGeographicZoom && std::ldexp(180.0, -z) / (posts - 1) * degree > edge) ++z;
  return z;
}

double geographic_tile_error(int z, int posts, double equatorial_radius) {
  return std::ldexp(equatorial_radius * 2 * std::numbers::pi * 0.25 / (posts * 2), -z);
}

ElevationGrid tile_grid(const ForestService& service, const TileAddress& t, int pixels,
                        double max_error) {
  assert(pixels > 0 && max_error >= 0);
  std::vector<double> lats(static_cast<size_t>(pixels)), lons(static_cast<size_t>(pixels));
  for (int k = 0; k < pixels; ++k) {
    lats[k] = tile_point(t, 0.5, (k + 0.5) / pixels).lat;
    lons[k] = tile_point(t, (k + 0.5) / pixels, 0.5).lon;
  }
  return evaluate(service, lats, lons, max_error);
}

double box_width_degrees(const LatLonBox& box) {
  return box.west > box.east ? box.east + 360 - box.west : box.east - box.west;
}

ElevationGrid box_grid(const ForestService& service, const LatLonBox& box, int width, int height,
                       double max_error) {
  assert(!check_box(box) && width > 0 && height > 0 && max_error >= 0);
  const double dlon = box_width_degrees(box) / width;
  const double dlat = (box.north - box.south) / height;
  std::vector<double> lats(static_cast<size_t>(height)), lons(static_cast<size_t>(width));
  for (int r = 0; r < height; ++r) lats[r] = box.north - (r + 0.5) * dlat;
  for (int c = 0; c < width; ++c) {
    lons[c] = box.west + (c + 0.5) * dlon;
    if (lons[c] > 180) lons[c] -= 360;
  }
  return evaluate(service, lats, lons, max_error);
}

ElevationGrid vertex_grid(const ForestService& service, const LatLonBox& box, int columns, int rows,
                          double max_error) {
  assert(!check_box(box) && columns >= 2 && rows >= 2 && max_error >= 0);
  const double width = box_width_degrees(box);
  std::vector<double> lats(static_cast<size_t>(rows)), lons(static_cast<size_t>(columns));
  // The edges exactly: the last row and column are the box's own south and east.
  for (int r = 0; r < rows; ++r) {
    lats[r] = r + 1 == rows ? box.south : box.north - r * (box.north - box.south) / (rows - 1);
  }
  for (int c = 0; c < columns; ++c) {
    lons[c] = c + 1 == columns ? box.west + width : box.west + c * width / (columns - 1);
    if (lons[c] > 180) lons[c] -= 360;
  }
  return evaluate(service, lats, lons, max_error);
}

}  // namespace spherelet
