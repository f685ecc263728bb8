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
  // Barycentric weights of the point's central projection onto the triangle's plane.
  double w0 = triple(q, b, c), w1 = triple(q, c, a), w2 = triple(q, a, b);
  const double sum = w0 + w1 + w2;
  w0 /= sum;
  w1 /= sum;
  w2 /= sum;
  return w0 * lambda[t[0]] + w1 * lambda[t[1]] + w2 * lambda[t[2]];
}

}  // namespace spherelet
