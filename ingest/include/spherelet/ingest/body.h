#pragma once

// The celestial body a raster lies on (issue 18, "Other worlds"), from its CRS: the sphere every
// distance, ground size and globe of its forest is measured on. A raster is never warped from one
// body to another (PROJ refuses it, and it would be meaningless); one in a projected CRS is warped
// to its own body's longitude/latitude (raster.h).

#include <optional>
#include <string>
#include <string_view>

namespace spherelet::ingest {

struct Body {
  std::string name = "Earth";
  // Metres: the mean radius (2a + b) / 3 of the CRS's ellipsoid (IUGG's mean radius of the earth
  // for WGS 84), or the sphere's.
  double radius = 6371008.8;
};

// The bodies known by name (case-insensitive): earth, moon, mars, venus, mercury, with their IAU
// mean radii. nullopt for any other name.
std::optional<Body> known_body(std::string_view name);

// The body of an ellipsoid with semi-axes a >= b (metres) called `ellipsoid`: a known body whose
// mean radius is within 1 % of (2a + b) / 3 keeps that body's name, else the ellipsoid's name is
// taken ("unnamed" when empty), with that mean radius. REQUIRES: a > 0, b > 0.
Body body_of_ellipsoid(double a, double b, std::string_view ellipsoid);

// The names known_body takes, for messages: "earth, moon, mars, venus, mercury".
std::string known_body_names();

}  // namespace spherelet::ingest
