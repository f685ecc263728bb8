#pragma once

// A latitude/longitude box on the sphere (docs/design.md, "HTTP API"): west > east means the
// box crosses the antimeridian; south = -90 or north = 90 holds a pole.

#include <optional>
#include <string>

#include "spherelet/core/sphere.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

struct LatLonBox {
  double west = -180, south = -90, east = 180, north = 90;  // degrees

  // Whether the box holds the point (longitudes taken modulo 360).
  bool contains(LatLon p) const;
  // Whether the spherical triangle (a, b, c) may meet the box: conservative (never false when
  // they do meet; sometimes true when they do not, near the box's corners).
  bool may_intersect(const Vec3& a, const Vec3& b, const Vec3& c) const;
  // Whether the two boxes share a point; whether `inner` lies wholly within this box. Either may
  // cross the antimeridian.
  bool meets(const LatLonBox& other) const;
  bool holds(const LatLonBox& inner) const;
};

// Nullopt for a valid box, else one sentence: non-finite numbers, longitudes outside
// [-180, 180], latitudes outside [-90, 90], south > north.
std::optional<std::string> check_box(const LatLonBox& box);

}  // namespace spherelet
