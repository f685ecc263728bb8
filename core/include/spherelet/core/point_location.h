#pragma once

// Point location and geometry of individual triangle ids, in O(level) time and O(1) memory,
// without a forest: everything follows from the base shape and midpoint subdivision.

#include <array>
#include <functional>
#include <optional>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/triangle_id.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

// True when the id is valid and its root exists in `shape`.
bool belongs_to(const BaseShape& shape, TriangleId id);

// The three corners of the triangle, counter-clockwise from outside, in the slots of the
// conventions of base_shape.h; nullopt unless belongs_to(shape, id) (ids may come from a URL).
std::optional<std::array<Vec3, 3>> triangle_vertices(const BaseShape& shape, TriangleId id);

// The triangle on the other side of edge `edge` of `id`, at the same level, and the number of
// that edge in the neighbour; nullopt across the hemisphere's boundary, and for an id that does
// not belong to the shape or an edge outside 0..2.
struct IdEdge {
  TriangleId id;
  int edge = 0;
};
std::optional<IdEdge> edge_neighbour(const BaseShape& shape, TriangleId id, int edge);

// p scaled to unit length; nullopt when it has no direction (not finite, or zero). Every caller
// that takes points in R^3 normalises them so, before locating them.
std::optional<Vec3> unit_direction(const Vec3& p);

// The triangle at `level` that contains the unit vector p (a point on a shared edge or corner
// gets one of the triangles that touch it). nullopt when p is outside the shape (the southern
// hemisphere for kHemisphere) or p is not finite or zero. REQUIRES: 0 <= level <= 29.
std::optional<TriangleId> locate(const BaseShape& shape, const Vec3& p, int level);
std::optional<TriangleId> locate(const BaseShape& shape, LatLon p, int level);

// locate(shape, p, level) stopped on the way down at the first triangle t (an ancestor of
// locate's answer, coarse to fine) for which stop(t) is true; with `corners`, the answer's
// corners (triangle_vertices' bits) there too. A caller that draws coarse triangles finds them
// without descending to the finest level.
std::optional<TriangleId> locate_until(const BaseShape& shape, const Vec3& p, int level,
                                       const std::function<bool(TriangleId)>& stop,
                                       std::array<Vec3, 3>* corners = nullptr);

}  // namespace spherelet
