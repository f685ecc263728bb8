#include "spherelet/service/elevation_grid.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "spherelet/core/point_location.h"

namespace spherelet {
namespace {

ElevationGrid evaluate(const ForestService& service, int width, int height,
                       const std::vector<LatLon>& points, double max_error) {
  ElevationGrid g;
  g.width = width;
  g.height = height;
  g.values.assign(points.size(), std::numeric_limits<double>::quiet_NaN());
  const auto found = service.elevations(points, max_error);
  for (size_t i = 0; i < found.size(); ++i) {
    if (!found[i]) continue;
    g.values[i] = found[i]->value;
    g.bound = std::max(g.bound, found[i]->bound);
    g.level = std::max(g.level, found[i]->level);
  }
  return g;
}

}  // namespace

double tile_max_error(const TileAddress& t, int pixels) {
  return pixel_ground_size(t.z, pixels, tile_point(t, 0.5, 0.5).lat) / 2;
}

int tile_max_zoom(const ForestService& service, int pixels) {
  const ForestHeader& h = service.header();
  const auto c = *triangle_vertices(base_shape(h.shape), TriangleId::root(0));
  const double root_edge = std::atan2(norm(cross(c[0], c[1])), dot(c[0], c[1])) * kEarthRadius;
  const int finest = h.has_deep_levels() ? h.deep_level : h.level;
  return zoom_for_ground_size(std::ldexp(root_edge, -finest), pixels);
}

ElevationGrid tile_grid(const ForestService& service, const TileAddress& t, int pixels,
                        double max_error) {
  assert(pixels > 0 && max_error >= 0);
  std::vector<LatLon> points;
  points.reserve(static_cast<size_t>(pixels) * pixels);
  for (int r = 0; r < pixels; ++r) {
    for (int c = 0; c < pixels; ++c) {
      points.push_back(tile_point(t, (c + 0.5) / pixels, (r + 0.5) / pixels));
    }
  }
  return evaluate(service, pixels, pixels, points, max_error);
}

double box_width_degrees(const LatLonBox& box) {
  return box.west > box.east ? box.east + 360 - box.west : box.east - box.west;
}

ElevationGrid box_grid(const ForestService& service, const LatLonBox& box, int width, int height,
                       double max_error) {
  assert(!check_box(box) && width > 0 && height > 0 && max_error >= 0);
  const double dlon = box_width_degrees(box) / width;
  const double dlat = (box.north - box.south) / height;
  std::vector<LatLon> points;
  points.reserve(static_cast<size_t>(width) * height);
  for (int r = 0; r < height; ++r) {
    const double lat = box.north - (r + 0.5) * dlat;
    for (int c = 0; c < width; ++c) {
      double lon = box.west + (c + 0.5) * dlon;
      if (lon > 180) lon -= 360;
      points.push_back({lat, lon});
    }
  }
  return evaluate(service, width, height, points, max_error);
}

}  // namespace spherelet
