#include "spherelet/service/web_mercator.h"

#include <cassert>
#include <cmath>
#include <numbers>

namespace spherelet {

std::optional<std::string> check_tile(const TileAddress& t, int max_zoom) {
  if (t.z < 0 || t.z > max_zoom) {
    return "zoom " + std::to_string(t.z) + " outside 0.." + std::to_string(max_zoom);
  }
  const uint64_t n = uint64_t{1} << t.z;
  if (t.x >= n || t.y >= n) {
    return "tile " + std::to_string(t.x) + "/" + std::to_string(t.y) + " outside 0.." +
           std::to_string(n - 1) + " at zoom " + std::to_string(t.z);
  }
  return std::nullopt;
}

LatLon tile_point(const TileAddress& t, double u, double v) {
  assert(!check_tile(t, 30));
  const double n = std::ldexp(1.0, t.z);
  const double lon = (t.x + u) / n * 360.0 - 180.0;
  // The inverse Mercator: y = ln(tan(pi/4 + lat/2)), with y = pi at the north edge of tile 0.
  const double y = std::numbers::pi * (1.0 - 2.0 * (t.y + v) / n);
  const double lat = std::atan(std::sinh(y)) * 180.0 / std::numbers::pi;
  return {lat, lon};
}

double pixel_ground_size(int z, int pixels, double lat, double radius) {
  const double circumference = 2 * std::numbers::pi * radius;
  return circumference * std::cos(lat * std::numbers::pi / 180) / (std::ldexp(1.0, z) * pixels);
}

int zoom_for_ground_size(double ground, int pixels, double radius) {
  constexpr int kMaxZoom = 24;
  int z = 0;
  while (z < kMaxZoom && pixel_ground_size(z, pixels, 0, radius) > ground) ++z;
  return z;
}

}  // namespace spherelet
