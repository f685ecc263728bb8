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

namespace {

// Interpolates in `face` if the point's central projection falls inside it (all weights >= 0).
std::optional<double> try_face(const GeodesicForest& forest, std::span<const double> lambda,
                               const Vec3& q, uint32_t face) {
  const int level = forest.level();
  const Triangle& t = forest.faces(level)[face];
  const auto pos = forest.positions();
  const Vec3 &a = pos[t[0]], &b = pos[t[1]], &c = pos[t[2]];
  if (dot(q, a + b + c) <= 0) return std::nullopt;  // the antipodal face's cone
  const double w0 = triple(q, b, c), w1 = triple(q, c, a), w2 = triple(q, a, b);
  // Inside when the three weights share a sign (which sign follows the faces' orientation).
  const bool inside = (w0 >= 0 && w1 >= 0 && w2 >= 0) || (w0 <= 0 && w1 <= 0 && w2 <= 0);
  if (!inside) return std::nullopt;
  const double sum = w0 + w1 + w2;
  return (w0 * lambda[t[0]] + w1 * lambda[t[1]] + w2 * lambda[t[2]]) / sum;
}

}  // namespace

std::optional<double> evaluate_near(const GeodesicForest& forest, std::span<const double> lambda,
                                    LatLon p, uint32_t& hint) {
  const int level = forest.level();
  assert(hint < forest.face_count(level));
  const Vec3 q = to_unit_vector(p);
  if (auto v = try_face(forest, lambda, q, hint)) return v;
  for (int e = 0; e < 3; ++e) {
    const FaceEdge n = forest.across(level, hint, e);
    if (!n.valid()) continue;
    if (auto v = try_face(forest, lambda, q, static_cast<uint32_t>(n.face))) {
      hint = static_cast<uint32_t>(n.face);
      return v;
    }
  }
  const auto id = locate(forest.shape(), p, level);
  if (!id) return std::nullopt;
  hint = static_cast<uint32_t>(id->index());
  return evaluate(forest, Basis::kLinear, lambda, p);
}

}  // namespace spherelet
