#include "spherelet/core/region.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace spherelet {
namespace {

// Longitude brought into [west, west + 360).
double unwrap_from(double lon, double west) {
  double d = std::fmod(lon - west, 360.0);
  if (d < 0) d += 360;
  return west + d;
}

// The box's longitudes as one interval [west, west + width]: west > east crosses the
// antimeridian; -180..180 is the whole circle.
double box_width(const LatLonBox& b) {
  const double width = b.east >= b.west ? b.east - b.west : b.east - b.west + 360;
  return std::min(width, 360.0);
}

}  // namespace

bool LatLonBox::contains(LatLon p) const {
  if (p.lat < south || p.lat > north) return false;
  const double width = box_width(*this);
  if (width >= 360) return true;
  return unwrap_from(p.lon, west) - west <= width;
}

bool LatLonBox::may_intersect(const Vec3& a, const Vec3& b, const Vec3& c) const {
  // The triangle lies in the cap around its centroid through its farthest corner (caps narrower
  // than a hemisphere are convex), and the cap in a latitude/longitude rectangle.
  const Vec3 centre = normalized(a + b + c);
  const double cos_r =
      std::min({dot(centre, a), dot(centre, b), dot(centre, c)}) * (1 - 1e-12) - 1e-12;
  const double r = std::acos(std::clamp(cos_r, -1.0, 1.0));
  const LatLon m = to_lat_lon(centre);
  const double lat_c = m.lat * kDegree;
  const double lo = (lat_c - r) / kDegree, hi = (lat_c + r) / kDegree;
  if (hi < south || lo > north) return false;
  // A cap that reaches a pole spans every longitude.
  if (lat_c + r >= std::numbers::pi / 2 || lat_c - r <= -std::numbers::pi / 2) return true;
  const double s = std::sin(r) / std::cos(lat_c);
  if (s >= 1) return true;
  const double half = std::asin(s) / kDegree;
  const double width = box_width(*this);
  if (width >= 360) return true;
  // Overlap of [m.lon - half, m.lon + half] with [west, west + width] on the circle.
  const double start = unwrap_from(m.lon - half, west) - west;  // in [0, 360)
  return start <= width || start + 2 * half >= 360;
}

bool LatLonBox::meets(const LatLonBox& o) const {
  if (o.north < south || o.south > north) return false;
  const double width = box_width(*this), other = box_width(o);
  if (width >= 360 || other >= 360) return true;
  // Overlap of [west, west + width] with [o.west, o.west + other] on the circle.
  const double start = unwrap_from(o.west, west) - west;  // in [0, 360)
  return start <= width || start + other >= 360;
}

bool LatLonBox::holds(const LatLonBox& inner) const {
  if (inner.south < south || inner.north > north) return false;
  const double width = box_width(*this);
  if (width >= 360) return true;
  // Both ends of the inner box as offsets east of this one's west edge (no sum to round): within
  // [0, width], the east one not before the west one (unless the inner box is all its own width).
  const double start = unwrap_from(inner.west, west) - west;
  double end = unwrap_from(inner.east, west) - west;
  if (end < start || (end == start && box_width(inner) > 0)) end += 360;
  return start <= width && end <= width;
}

std::optional<std::string> check_box(const LatLonBox& b) {
  for (double v : {b.west, b.south, b.east, b.north}) {
    if (!std::isfinite(v)) return "bbox values must be finite numbers";
  }
  if (b.west < -180 || b.west > 180 || b.east < -180 || b.east > 180) {
    return "bbox longitudes must lie in [-180, 180]";
  }
  if (b.south < -90 || b.south > 90 || b.north < -90 || b.north > 90) {
    return "bbox latitudes must lie in [-90, 90]";
  }
  if (b.south > b.north) return "bbox south must not exceed north";
  return std::nullopt;
}

}  // namespace spherelet
