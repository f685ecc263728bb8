#include "spherelet/core/cascade.h"

#include <gtest/gtest.h>

#include <cmath>

namespace spherelet {
namespace {

TEST(Cascade, InterpolatingScalingFunctionsAreOneAtTheirVertexAndZeroAtTheOthers) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 5);
  for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly}) {
    const auto t = make_transform(forest, b);
    const auto phi = cascade_scaling_function(*t, 2, 17, 5);
    for (uint32_t k = 0; k < forest.vertex_count(2); ++k) {
      EXPECT_EQ(phi[k], k == 17 ? 1.0 : 0.0) << basis_name(b);
    }
  }
}

TEST(Cascade, ScalingFunctionsOfALevelSumToOne) {
  // Partition of unity, since every basis reproduces constants.
  const GeodesicForest forest(ShapeKind::kOctahedron, 5);
  for (Basis b : all_bases()) {
    if (b == Basis::kLazy) continue;
    const auto t = make_transform(forest, b);
    FlatVector<double> sum(t->coefficient_count(5), 0.0);
    for (size_t k = 0; k < t->coefficient_count(1); ++k) {
      const auto phi = cascade_scaling_function(*t, 1, k, 5);
      for (size_t i = 0; i < sum.size(); ++i) sum[i] += phi[i];
    }
    for (double s : sum) ASSERT_NEAR(s, 1.0, 1e-12) << basis_name(b);
  }
}

TEST(Cascade, UnliftedVertexWaveletIsTheFinerScalingFunction) {
  // psi_{j,m} = phi_{j+1,m} for the interpolating bases (section 3.3).
  const GeodesicForest forest(ShapeKind::kTetrahedron, 5);
  const auto t = make_transform(forest, Basis::kButterfly);
  const uint32_t m = forest.vertex_count(2) + 3;
  const auto psi = cascade_wavelet(*t, 2, m, 5);
  const auto phi = cascade_scaling_function(*t, 3, m, 5);
  for (size_t i = 0; i < psi.size(); ++i) EXPECT_DOUBLE_EQ(psi[i], phi[i]);
}

TEST(Cascade, LiftedVertexWaveletSubtractsCoarseScalingFunctions) {
  // Equation (6): psi = phi_{j+1,m} - s_{v1} phi_{j,v1} - s_{v2} phi_{j,v2}, so the lifted wavelet
  // is negative at the edge's ends and keeps 1 at its own vertex.
  const GeodesicForest forest(ShapeKind::kIcosahedron, 4);
  const auto t = make_transform(forest, Basis::kLiftedLinear);
  const VertexStencils& s = forest.stencils(1);
  const auto psi = cascade_wavelet(*t, 1, s.first_vertex, 4);
  EXPECT_LT(psi[s.v1[0]], 0);
  EXPECT_LT(psi[s.v2[0]], 0);
  // At x_m the coarse hats are 1/2 each: psi(x_m) = 1 - (s_v1 + s_v2) / 2.
  EXPECT_NEAR(psi[s.first_vertex], 1.0 + 0.5 * (psi[s.v1[0]] + psi[s.v2[0]]), 1e-15);
  EXPECT_LT(psi[s.first_vertex], 1.0);
}

}  // namespace
}  // namespace spherelet
