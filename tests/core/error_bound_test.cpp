#include "spherelet/core/error_bound.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "param_names.h"

namespace spherelet {
namespace {

class ErrorBoundBases : public ::testing::TestWithParam<Basis> {};

// The bound holds for every subset of the dropped gammas, not only for dropping them all.
TEST_P(ErrorBoundBases, TruncationMagnitudeBoundsEveryPartialTruncation) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 5);
  const auto t = make_transform(forest, GetParam());
  const auto& vt = dynamic_cast<const VertexTransform&>(*t);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  const size_t n = forest.vertex_count(5);
  FlatVector<double> c(n);
  for (auto& x : c) x = g(rng);
  FlatVector<double> full = c;
  t->synthesise(full, 0, 5);
  for (int cut : {0, 2, 4}) {
    const FlatVector<double> u = truncation_magnitude(vt, c, cut);
    for (int trial = 0; trial < 3; ++trial) {
      FlatVector<double> part = c;
      for (size_t m = forest.vertex_count(cut); m < n; ++m) {
        if (rng() % 2) part[m] = 0;
      }
      t->synthesise(part, 0, 5);
      for (size_t v = 0; v < n; ++v) {
        ASSERT_LE(std::abs(part[v] - full[v]), u[v] * (1 + 1e-12) + 1e-12) << cut << " " << v;
      }
    }
  }
}

// Only the gammas new above the cut count: a wavelet of level 3 is dropped by a cut at 1, kept by
// a cut at 3.
TEST_P(ErrorBoundBases, TruncationMagnitudeCountsOnlyGammasAboveTheCut) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 4);
  const auto t = make_transform(forest, GetParam());
  const auto& vt = dynamic_cast<const VertexTransform&>(*t);
  FlatVector<double> c(forest.vertex_count(4), 0.0);
  const uint32_t m = forest.vertex_count(2) + 5;  // new at level 3
  c[m] = 3;
  c[0] = 100;  // a scaling coefficient: never part of a truncation
  FlatVector<double> s = c;
  s[0] = 0;
  t->synthesise(s, 0, 4);
  const FlatVector<double> u = truncation_magnitude(vt, c, 1);
  EXPECT_GE(u[m], std::abs(s[m]) - 1e-12);
  EXPECT_GE(u[m], 3 - 1e-12);
  const FlatVector<double> none = truncation_magnitude(vt, c, 3);
  EXPECT_EQ(*std::max_element(none.begin(), none.end()), 0.0);
}

// One pass for several cuts gives what one pass per cut gives, to the bit.
TEST_P(ErrorBoundBases, StopBoundsOfSeveralCutsEqualOneCutAtATime) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 5);
  const auto t = make_transform(forest, GetParam());
  const auto& vt = dynamic_cast<const VertexTransform&>(*t);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1);
  FlatVector<double> c(forest.vertex_count(5));
  for (auto& x : c) x = g(rng);
  const std::vector<int> cuts = {0, 1, 3, 5};
  const auto bounds = stop_bounds(vt, c, cuts);
  ASSERT_EQ(bounds.size(), cuts.size());
  for (size_t k = 0; k < cuts.size(); ++k) {
    const FlatVector<double> u = truncation_magnitude(vt, c, cuts[k]);
    EXPECT_EQ(bounds[k], face_maxima(forest, u, cuts[k])) << cuts[k];
  }
  EXPECT_TRUE(stop_bounds(vt, c, {}).empty());
}

INSTANTIATE_TEST_SUITE_P(VertexBases, ErrorBoundBases,
                         ::testing::Values(Basis::kLinear, Basis::kLiftedLinear, Basis::kQuadratic,
                                           Basis::kLiftedQuadratic, Basis::kButterfly,
                                           Basis::kLiftedButterfly),
                         testing_names::basis_param_name);

TEST(FaceMaxima, TakesTheLargestVertexOfEachFaceAtEveryLevel) {
  const GeodesicForest forest(ShapeKind::kTetrahedron, 3);
  FlatVector<double> f(forest.vertex_count(3), 0.0);
  f[7] = 2.5;
  for (int j = 0; j <= 3; ++j) {
    const std::vector<float> m = face_maxima(forest, f, j);
    ASSERT_EQ(m.size(), forest.face_count(j));
    const auto faces = forest.faces(3);
    for (uint64_t k = 0; k < faces.size(); ++k) {
      const bool has = faces[k][0] == 7 || faces[k][1] == 7 || faces[k][2] == 7;
      if (has) {
        EXPECT_EQ(m[k >> (2 * (3 - j))], 2.5f);
      }
    }
    EXPECT_EQ(*std::max_element(m.begin(), m.end()), 2.5f);
  }
}

}  // namespace
}  // namespace spherelet
