#pragma once

// Points along a path of great-circle arcs, for elevation profiles (docs/http.md, "Profiles").

#include <optional>
#include <string>
#include <vector>

#include "spherelet/core/sphere.h"

namespace spherelet {

struct PathSample {
  LatLon at;
  double distance = 0;  // along the path from its start, radians of arc
};

// Why the path cannot be sampled (fewer than two vertices, two consecutive vertices antipodal, so
// that no single great circle joins them), or nullopt.
std::optional<std::string> check_path(const std::vector<LatLon>& path);

// `samples` points evenly spaced by arc length along the great-circle arcs joining the path's
// vertices in turn, the first at its start and the last at its end.
// REQUIRES: check_path(path) is nullopt; samples >= 2.
std::vector<PathSample> great_circle_samples(const std::vector<LatLon>& path, int samples);

}  // namespace spherelet
