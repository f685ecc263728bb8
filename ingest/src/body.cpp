#include "spherelet/ingest/body.h"

#include <array>
#include <cassert>
#include <cctype>
#include <cmath>

namespace spherelet::ingest {
namespace {

struct Known {
  std::string_view key, name;
  double radius;  // IAU/IUGG mean radius, metres
};

// The earth's is IUGG's mean radius (that of WGS 84's ellipsoid); the others the IAU WG on
// Cartographic Coordinates' mean radii (Archinal et al. 2018). MOLA's Mars sphere (3,396,190 m,
// the equatorial radius) and LOLA's Moon sphere (1,737,400 m) are within 1 % of them.
constexpr std::array<Known, 5> kKnown = {{{"earth", "Earth", 6371008.8},
                                          {"moon", "Moon", 1737400.0},
                                          {"mars", "Mars", 3389500.0},
                                          {"venus", "Venus", 6051800.0},
                                          {"mercury", "Mercury", 2439400.0}}};

bool same_letters(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
  }
  return true;
}

}  // namespace

std::optional<Body> known_body(std::string_view name) {
  for (const Known& k : kKnown) {
    if (same_letters(name, k.key)) return Body{std::string(k.name), k.radius};
  }
  return std::nullopt;
}

Body body_of_ellipsoid(double a, double b, std::string_view ellipsoid) {
  assert(a > 0 && b > 0);
  const double mean = (2 * a + b) / 3;
  for (const Known& k : kKnown) {
    if (std::abs(mean - k.radius) <= 0.01 * k.radius) return Body{std::string(k.name), mean};
  }
  return Body{ellipsoid.empty() ? std::string("unnamed") : std::string(ellipsoid), mean};
}

std::string known_body_names() {
  std::string out;
  for (const Known& k : kKnown) out += (out.empty() ? "" : ", ") + std::string(k.key);
  return out;
}

}  // namespace spherelet::ingest
