#include "spherelet/core/sphere.h"

#include <cassert>
#include <cmath>
#include <numbers>

namespace spherelet {

Vec3 to_unit_vector(LatLon p) {
  const double la = p.lat * kDegree, lo = p.lon * kDegree;
  return {std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)};
}

LatLon to_lat_lon(const Vec3& v) {
  assert(dot(v, v) > 0);
  const double lat = std::atan2(v.z, std::hypot(v.x, v.y)) / kDegree;
  double lon = std::atan2(v.y, v.x) / kDegree;
  if (lon <= -180) lon += 360;
  return {lat, lon};
}

double spherical_triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double num = std::abs(triple(a, b, c));
  const double den = 1 + dot(a, b) + dot(b, c) + dot(c, a);
  return 2 * std::atan2(num, den);
}

bool in_spherical_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                           double slack) {
  // p is inside when it is on the left of each directed great-circle edge. (u x (v - u)).(p - u)
  // equals u.(v x p) but works with differences, which keeps its precision on the tiny
  // triangles of deep levels where the plain triple product cancels to noise.
  const auto left = [&](const Vec3& u, const Vec3& v) {
    return dot(cross(u, v - u), p - u) >= -slack;
  };
  return left(a, b) && left(b, c) && left(c, a);
}

}  // namespace spherelet
