#pragma once

// The 1 -> 4 subdivision of a spherical triangle (section 2: edge midpoints projected onto the
// sphere), on corner triples. The dense forest, point location, sparse forests and the
// deep-refinement oracle all subdivide with these, so a vertex has the same bits wherever it is
// computed (sparse forests find vertices by their bits).

#include <array>
#include <cstdint>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

using Corners = std::array<Vec3, 3>;

// The midpoint of the edge a-b projected onto the sphere; symmetric in a and b to the last bit.
inline Vec3 edge_midpoint(const Vec3& a, const Vec3& b) {
  return normalized(a + b);
}

// m[e] is the midpoint of edge e, the one opposite corner e.
inline Corners midpoints(const Corners& t) {
  return {edge_midpoint(t[1], t[2]), edge_midpoint(t[2], t[0]), edge_midpoint(t[0], t[1])};
}

// Child c >= 1 keeps corner c - 1 in its slot; child 0 is the central one (base_shape.h). The
// same selection serves positions (T = Vec3) and the values or numbers at them.
template <typename T>
std::array<T, 3> child_of(const std::array<T, 3>& t, const std::array<T, 3>& m, int c) {
  switch (c) {
    case 0:
      return m;
    case 1:
      return {t[0], m[2], m[1]};
    case 2:
      return {m[2], t[1], m[0]};
    default:
      return {m[1], m[0], t[2]};
  }
}

// REQUIRES: root < shape.root_count().
inline Corners root_corners(const BaseShape& shape, uint32_t root) {
  const Triangle& f = shape.faces[root];
  return {shape.vertices[f[0]], shape.vertices[f[1]], shape.vertices[f[2]]};
}

}  // namespace spherelet
