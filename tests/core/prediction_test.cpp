#include "spherelet/core/prediction.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {
namespace {

// The Butterfly sum is the weights' dot product (to rounding) and reproduces constants and
// linear functions on a regular stencil (the weights sum to 1, and symmetric pairs cancel).
TEST(Prediction, ButterflyIsItsWeightsDotTheSitesAndReproducesConstants) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-100, 100);
  for (int trial = 0; trial < 100; ++trial) {
    std::array<double, 8> v;
    for (double& x : v) x = u(rng);
    double dot = 0;
    for (int k = 0; k < 8; ++k) dot += kButterflyWeights[k] * v[k];
    EXPECT_NEAR(butterfly_prediction(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]), dot, 1e-12);
  }
  double sum = 0;
  for (double w : kButterflyWeights) sum += w;
  EXPECT_EQ(sum, 1.0);
  EXPECT_EQ(butterfly_prediction(7, 7, 7, 7, 7, 7, 7, 7), 7.0);
  EXPECT_EQ(linear_prediction(2, 5), 3.5);
}

// Quadratic's weights at every vertex new at level 3 of the icosahedron reproduce constants
// exactly and kill x^2, y^2 and z^2 (from level 1 on every system is solvable, docs/core.md),
// checked with the raw squares, not the difference form the weights were solved in.
TEST(Prediction, QuadraticWeightsReproduceConstantsAndKillTheSquares) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 3);
  const auto pos = forest.positions();
  const VertexStencils& s = forest.stencils(2);
  for (size_t i = 0; i < s.size(); ++i) {
    const Vec3& m = pos[s.first_vertex + i];
    const std::array<Vec3, 4> site = {pos[s.v1[i]], pos[s.v2[i]], pos[s.f1[i]], pos[s.f2[i]]};
    const auto w = quadratic_weights(m, site);
    EXPECT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0, 1e-12);
    const auto square = [&](auto coordinate) {
      double predicted = 0;
      for (int k = 0; k < 4; ++k) predicted += w[k] * coordinate(site[k]) * coordinate(site[k]);
      return predicted - coordinate(m) * coordinate(m);
    };
    EXPECT_NEAR(square([](const Vec3& p) { return p.x; }), 0, 1e-12) << i;
    EXPECT_NEAR(square([](const Vec3& p) { return p.y; }), 0, 1e-12) << i;
    EXPECT_NEAR(square([](const Vec3& p) { return p.z; }), 0, 1e-12) << i;
  }
}

TEST(Prediction, PredictedValueFollowsTheKindAndItsSites) {
  const std::array<double, 8> v = {1, 2, 3, 4, 5, 6, 7, 8};
  SitePrediction p;
  EXPECT_EQ(predicted_value(p, v), 0.0);  // Lazy
  p.kind = Predictor::kLinear;
  EXPECT_EQ(predicted_value(p, v), 1.5);
  p.kind = Predictor::kButterfly;
  EXPECT_EQ(predicted_value(p, v), 0.5 * 3 + 0.125 * 7 - 0.0625 * 26);
  p.kind = Predictor::kQuadratic;
  p.weight = {0.25, 0.25, 0.5, 0, 0, 0, 0, 0};
  EXPECT_EQ(predicted_value(p, v), 0.25 + 0.5 + 1.5);
  EXPECT_EQ(prediction_sites(Predictor::kLazy), 0);
  EXPECT_EQ(prediction_sites(Predictor::kLinear), 2);
  EXPECT_EQ(prediction_sites(Predictor::kQuadratic), 4);
  EXPECT_EQ(prediction_sites(Predictor::kButterfly), 8);
}

}  // namespace
}  // namespace spherelet
