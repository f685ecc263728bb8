#include "spherelet/service/great_circle.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "spherelet/core/vec3.h"

namespace spherelet {
namespace {

// Closer to antipodal than this (radians from pi), the arc's great circle is not well defined.
constexpr double kAntipodalMargin = 1e-9;

double arc(const Vec3& a, const Vec3& b) {
  return std::atan2(norm(cross(a, b)), dot(a, b));
}

// The point a fraction f along the arc from a to b (spherical linear interpolation).
Vec3 slerp(const Vec3& a, const Vec3& b, double angle, double f) {
  if (angle == 0) return a;
  const double s = std::sin(angle);
  return normalized(a * (std::sin((1 - f) * angle) / s) + b * (std::sin(f * angle) / s));
}

}  // namespace

std::optional<std::string> check_path(const std::vector<LatLon>& path) {
  if (path.size() < 2) return "a path needs at least two points";
  for (size_t i = 1; i < path.size(); ++i) {
    const double a = arc(to_unit_vector(path[i - 1]), to_unit_vector(path[i]));
    if (a > std::numbers::pi - kAntipodalMargin) {
      return "points " + std::to_string(i - 1) + " and " + std::to_string(i) +
             " are antipodal: no single great circle joins them";
    }
  }
  return std::nullopt;
}

std::vector<PathSample> great_circle_samples(const std::vector<LatLon>& path, int samples) {
  assert(!check_path(path) && samples >= 2);
  std::vector<Vec3> v;
  std::vector<double> start{0};  // the distance at each vertex
  for (const LatLon& p : path) v.push_back(to_unit_vector(p));
  for (size_t i = 1; i < v.size(); ++i) start.push_back(start.back() + arc(v[i - 1], v[i]));
  const double total = start.back();
  std::vector<PathSample> out;
  out.reserve(static_cast<size_t>(samples));
  size_t leg = 0;
  for (int k = 0; k < samples; ++k) {
    const double d = k + 1 == samples ? total : total * k / (samples - 1);
    while (leg + 2 < v.size() && d > start[leg + 1]) ++leg;
    const double length = start[leg + 1] - start[leg];
    const double f = length > 0 ? std::clamp((d - start[leg]) / length, 0.0, 1.0) : 0.0;
    const LatLon at = k == 0             ? path.front()
                      : k + 1 == samples ? path.back()
                                         : to_lat_lon(slerp(v[leg], v[leg + 1], length, f));
    out.push_back({at, d});
  }
  return out;
}

}  // namespace spherelet
