#pragma once

// Geometry on the unit sphere: latitude/longitude, spherical triangles.

#include <numbers>

#include "spherelet/core/vec3.h"

namespace spherelet {

struct LatLon {
  double lat = 0;  // degrees, [-90, 90]
  double lon = 0;  // degrees, any value; wraps
};

// Radians per degree.
inline constexpr double kDegree = std::numbers::pi / 180;

// (cos lat cos lon, cos lat sin lon, sin lat), lat and lon in radians by kDegree.
Vec3 to_unit_vector(LatLon p);
// REQUIRES: v != 0. Longitude in (-180, 180].
LatLon to_lat_lon(const Vec3& v);

// Area of the spherical triangle a, b, c on the unit sphere (Van Oosterom & Strackee, 1983):
// tan(A / 2) = |a . (b x c)| / (1 + a.b + b.c + c.a). Exact up to round-off for any size.
double spherical_triangle_area(const Vec3& a, const Vec3& b, const Vec3& c);

// True when p lies in the closed spherical triangle a, b, c (counter-clockwise from outside),
// i.e. on the inner side of its three great-circle edges, with `slack` >= 0 of tolerance.
bool in_spherical_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                           double slack = 0.0);

}  // namespace spherelet
