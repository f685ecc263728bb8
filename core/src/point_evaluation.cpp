#include "spherelet/core/point_evaluation.h"

#include <cassert>

#include "spherelet/core/point_location.h"

namespace spherelet {

std::optional<double> evaluate(const GeodesicForest& forest, Basis basis,
                               std::span<const double> lambda, LatLon p) {
  const int level = forest.level();
  const auto id = locate(forest.shape(), p, level);
  if (!id) return std::nullopt;
  // Triangle ids and the forest's faces share the quadtree numbering.
  const auto face = static_cast<uint32_t>(id->index());
  if (is_face_basis(basis)) {
    assert(lambda.size() >= forest.face_count(level));
    return lambda[face];
  }
  assert(lambda.size() >= forest.vertex_count(level));
  const Triangle& t = forest.faces(level)[face];
  const auto pos = forest.positions();
  const Vec3 q = to_unit_vector(p);
  const Vec3 &a = pos[t[0]], &b = pos[t[1]], &c = pos[t[2]];
  return interpolate_gnomonic(q, a, b, c, lambda[t[0]], lambda[t[1]], lambda[t[2]]);
}

namespace {

// Walks from `face` towards q across the edge whose barycentric weight is most negative (edge e is
// opposite corner e), as in a mesh walk; at most `steps` moves. Returns the face that holds q, or
// nullopt if the walk leaves the shape or runs out of steps.
std::optional<uint32_t> walk(const GeodesicForest& forest, const Vec3& q, uint32_t face,
                             int steps) {
  const int level = forest.level();
  const auto pos = forest.positions();
  for (int i = 0; i < steps; ++i) {
    const Triangle& t = forest.faces(level)[face];
    const Vec3 &a = pos[t[0]], &b = pos[t[1]], &c = pos[t[2]];
    if (dot(q, a + b + c) <= 0) return std::nullopt;  // the far side: start again from the root
    // Oriented so that inside means all weights >= 0 (the faces are counter-clockwise).
    const double sign = triple(a, b, c) >= 0 ? 1 : -1;
    const double w[3] = {sign * triple(q, b, c), sign * triple(q, c, a), sign * triple(q, a, b)};
    const int e = w[0] <= w[1] && w[0] <= w[2] ? 0 : (w[1] <= w[2] ? 1 : 2);
    if (w[e] >= 0) return face;
    const FaceEdge n = forest.across(level, face, e);
    if (!n.valid()) return std::nullopt;
    face = static_cast<uint32_t>(n.face);
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> evaluate_near(const GeodesicForest& forest, std::span<const double> lambda,
                                    LatLon p, uint32_t& hint) {
  const int level = forest.level();
  assert(hint < forest.face_count(level));
  const Vec3 q = to_unit_vector(p);
  if (const auto face = walk(forest, q, hint, 16)) {
    hint = *face;
    const Triangle& t = forest.faces(level)[*face];
    const auto pos = forest.positions();
    const Vec3 &a = pos[t[0]], &b = pos[t[1]], &c = pos[t[2]];
    return interpolate_gnomonic(q, a, b, c, lambda[t[0]], lambda[t[1]], lambda[t[2]]);
  }
  const auto id = locate(forest.shape(), p, level);
  if (!id) return std::nullopt;
  hint = static_cast<uint32_t>(id->index());
  return evaluate(forest, Basis::kLinear, lambda, p);
}

}  // namespace spherelet
