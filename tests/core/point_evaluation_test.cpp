#include "spherelet/core/point_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "spherelet/core/quadrature.h"

namespace spherelet {
namespace {

TEST(Evaluate, VertexBasesReturnTheCoefficientAtAVertex) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 4);
  const auto values = sample_vertices(forest, 4, [](const Vec3& p) { return p.x + 2 * p.z; });
  for (uint32_t k = 0; k < forest.vertex_count(4); k += 101) {
    const LatLon at = to_lat_lon(forest.positions()[k]);
    EXPECT_NEAR(*evaluate(forest, Basis::kLinear, values, at), values[k], 1e-9) << k;
  }
}

TEST(Evaluate, VertexBasesInterpolateSmoothFunctionsToSecondOrder) {
  const auto f = [](const Vec3& p) { return std::sin(2 * p.x) + p.y * p.z; };
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> lat(-90, 90), lon(-180, 180);
  double previous = 1;
  for (int level : {4, 6}) {
    const GeodesicForest forest(ShapeKind::kOctahedron, level);
    const auto values = sample_vertices(forest, level, f);
    double worst = 0;
    for (int i = 0; i < 500; ++i) {
      const LatLon p{lat(rng), lon(rng)};
      worst = std::max(
          worst, std::abs(*evaluate(forest, Basis::kButterfly, values, p) - f(to_unit_vector(p))));
    }
    EXPECT_LT(worst, previous / 10) << level;  // two levels: about 16x
    previous = worst;
  }
}

TEST(Evaluate, FaceBasesAreConstantOnEachTriangle) {
  const GeodesicForest forest(ShapeKind::kTetrahedron, 3);
  FlatVector<double> values(forest.face_count(3));
  for (size_t f = 0; f < values.size(); ++f) values[f] = static_cast<double>(f);
  const auto p = forest.positions();
  for (uint32_t f = 0; f < forest.face_count(3); f += 7) {
    const Triangle& t = forest.faces(3)[f];
    const Vec3 centre = normalized(p[t[0]] + p[t[1]] + p[t[2]]);
    EXPECT_EQ(*evaluate(forest, Basis::kBioHaar, values, to_lat_lon(centre)), f);
  }
}

TEST(Evaluate, PointsOutsideTheShapeHaveNoValue) {
  const GeodesicForest forest(ShapeKind::kHemisphere, 2);
  const auto values = sample_vertices(forest, 2, [](const Vec3&) { return 1.0; });
  EXPECT_FALSE(evaluate(forest, Basis::kLinear, values, {-45, 10}));
  EXPECT_FALSE(evaluate(forest, Basis::kLinear, values, {NAN, 10}));
  EXPECT_NEAR(*evaluate(forest, Basis::kLinear, values, {45, 10}), 1.0, 1e-12);
}

}  // namespace
}  // namespace spherelet

namespace spherelet {
namespace {

// Walking along a row with a hint gives exactly what locating from the root gives.
TEST(EvaluateNear, AgreesWithEvaluateAlongARow) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 5);
  FlatVector<double> lambda(forest.vertex_count(5));
  for (size_t i = 0; i < lambda.size(); ++i) lambda[i] = std::sin(0.37 * static_cast<double>(i));
  uint32_t hint = 0;
  for (double lat : {-90.0, -45.5, 0.0, 12.25, 89.9, 90.0}) {
    for (double lon = -180; lon <= 180; lon += 0.7) {
      const auto slow = evaluate(forest, Basis::kLinear, lambda, {lat, lon});
      const auto fast = evaluate_near(forest, lambda, {lat, lon}, hint);
      ASSERT_TRUE(slow && fast);
      EXPECT_NEAR(*fast, *slow, 1e-12) << lat << " " << lon;
    }
  }
}

}  // namespace
}  // namespace spherelet
