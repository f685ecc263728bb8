#include "spherelet/core/quadrature.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include "param_names.h"

namespace spherelet {
namespace {

class QuadratureOnEveryShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, QuadratureOnEveryShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

TEST_P(QuadratureOnEveryShape, FaceAreasSumToTheShapeArea) {
  const GeodesicForest forest(GetParam(), 5);
  for (int j = 0; j <= 5; ++j) {
    const auto a = face_areas(forest, j);
    EXPECT_NEAR(std::accumulate(a.begin(), a.end(), 0.0), forest.shape().total_area(), 1e-12);
    for (double x : a) EXPECT_GT(x, 0);
  }
}

TEST_P(QuadratureOnEveryShape, VertexAreasSumToTheShapeArea) {
  const GeodesicForest forest(GetParam(), 4);
  const auto w = vertex_areas(forest, 4);
  ASSERT_EQ(w.size(), forest.vertex_count(4));
  EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), forest.shape().total_area(), 1e-12);
}

TEST_P(QuadratureOnEveryShape, RingVertexAreasAreTheVertexAreas) {
  const GeodesicForest forest(GetParam(), 4);
  for (int j = 0; j <= 4; ++j) {
    const auto ring = ring_vertex_areas(forest, j), w = vertex_areas(forest, j);
    ASSERT_EQ(ring.size(), w.size());
    for (size_t v = 0; v < w.size(); ++v) ASSERT_NEAR(ring[v], w[v], 1e-15 * w[v]) << j << " " << v;
  }
}

TEST(Quadrature, RingWeightHasTheSameBitsInAnyOrderAndRefusesHugeRings) {
  std::array<double, 6> a = {0.1, 1e-3, 0.3, 0.07, 2.5e-2, 0.2};
  const double first = ring_weight(a);
  EXPECT_NEAR(first, (0.1 + 1e-3 + 0.3 + 0.07 + 2.5e-2 + 0.2) / 3, 1e-16);
  std::sort(a.begin(), a.end());
  int orders = 0;
  do {
    ASSERT_EQ(ring_weight(a), first);
    ++orders;
  } while (std::next_permutation(a.begin(), a.end()));
  EXPECT_EQ(orders, 720);
  const std::vector<double> huge(kMaxRing + 1, 1.0);
  EXPECT_THROW(ring_weight(huge), std::invalid_argument);
}

TEST_P(QuadratureOnEveryShape, SquareMomentsSumToOneInEveryFace) {
  const GeodesicForest forest(GetParam(), 3);
  for (const auto& m : face_square_moments(forest, 3)) EXPECT_NEAR(m[0] + m[1] + m[2], 1.0, 1e-15);
}

TEST(Quadrature, IntegratesSmoothFunctionsConvergently) {
  // The integral of exp(a . p) over the sphere is 4 pi sinh|a| / |a|; both rules converge to it
  // at second order.
  const Vec3 a{0.7, -0.2, 0.5};
  const auto f = [a](const Vec3& p) { return std::exp(dot(a, p)); };
  const double exact = 4 * M_PI * std::sinh(norm(a)) / norm(a);
  double previous_vertex = 1, previous_face = 1;
  for (int level : {2, 4, 6}) {
    const GeodesicForest forest(ShapeKind::kIcosahedron, level);
    const auto w = vertex_areas(forest, level);
    const auto v = sample_vertices(forest, level, f);
    double sum = 0;
    for (size_t k = 0; k < w.size(); ++k) sum += w[k] * v[k];
    const auto area = face_areas(forest, level);
    const auto fa = sample_faces(forest, level, f);
    double face_sum = 0;
    for (size_t k = 0; k < area.size(); ++k) face_sum += area[k] * fa[k];
    const double vertex_error = std::abs(sum - exact), face_error = std::abs(face_sum - exact);
    EXPECT_LT(vertex_error, previous_vertex / 8) << "level " << level;
    EXPECT_LT(face_error, previous_face / 8) << "level " << level;
    previous_vertex = vertex_error;
    previous_face = face_error;
  }
  EXPECT_LT(previous_vertex, 1e-3);
}

TEST(Quadrature, SamplesAreTheFunctionAtVerticesAndAveragesOverFaces) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 2);
  const auto x = [](const Vec3& p) { return p.x; };
  const auto v = sample_vertices(forest, 2, x);
  for (size_t k = 0; k < v.size(); ++k) EXPECT_EQ(v[k], forest.positions()[k].x);
  const auto c = sample_faces(forest, 2, [](const Vec3&) { return 2.5; });
  for (double value : c) EXPECT_DOUBLE_EQ(value, 2.5);
}

}  // namespace
}  // namespace spherelet
