#include "spherelet/core/cascade.h"

#include <gtest/gtest.h>

#include <cmath>

#include "spherelet/core/quadrature.h"
#include "spherelet/core/vertex_transform.h"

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

// The integrals of the scaling functions by coarsening are those of the cascaded functions.
TEST(ScalingIntegrals, AreTheIntegralsOfTheCascadedScalingFunctions) {
  const GeodesicForest forest(ShapeKind::kHemisphere, 5);
  const VertexTransform t(forest, Basis::kButterfly);
  const auto integral = scaling_integrals(t, 5);
  const FlatVector<double> w = vertex_areas(forest, 5);
  for (int j : {0, 2, 5}) {
    ASSERT_EQ(integral[j].size(), forest.vertex_count(j));
    for (size_t k = 0; k < forest.vertex_count(j); k += 7) {
      const auto phi = cascade_scaling_function(t, j, k, 5);
      double want = 0;
      for (size_t v = 0; v < phi.size(); ++v) want += w[v] * phi[v];
      EXPECT_NEAR(integral[j][k], want, 1e-14 * want) << "level " << j << " vertex " << k;
    }
  }
}

// The local cascade of WaveletIntegrals is the transform's own synthesis of the wavelet, and its
// integrals are the flat-triangle ones: psi's equal to the one-point rule's and to the scaling
// integrals' combination, |psi|'s no more than the one-point rule's and no less than |psi|'s.
TEST(WaveletIntegrals, AreThoseOfTheTransformsOwnWavelet) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 6);
  const FlatVector<double> w = vertex_areas(forest, 6);
  for (Basis b : {Basis::kLiftedLinear, Basis::kLiftedQuadratic, Basis::kLiftedButterfly}) {
    const VertexTransform t(forest, b, LiftingIntegrals::kLocal);
    const auto phi = scaling_integrals(t, 6);
    WaveletIntegrals integrals(t);
    int strictly_less = 0;
    for (int j : {0, 1, 3}) {
      const PredictionStencil& p = t.prediction(j);
      for (size_t i = 0; i < p.count; i += 5) {
        const size_t m = p.first_vertex + i;
        const auto r = integrals.of(j, m, 6);
        const auto psi = cascade_wavelet(t, j, m, 6);
        double one_point = 0, abs_one_point = 0;
        for (size_t v = 0; v < psi.size(); ++v) {
          ASSERT_NEAR(integrals.values()[v], psi[v], 1e-14) << basis_name(b) << " " << m;
          one_point += w[v] * psi[v];
          abs_one_point += w[v] * std::abs(psi[v]);
        }
        EXPECT_NEAR(r.integral, one_point, 1e-12 * abs_one_point);
        const double combined = phi[j + 1][m] - t.lift_v1(j)[i] * phi[j][p.site[0][i]] -
                                t.lift_v2(j)[i] * phi[j][p.site[1][i]];
        EXPECT_NEAR(r.integral, combined, 1e-12 * abs_one_point);
        EXPECT_LE(r.mass, abs_one_point * (1 + 1e-12));
        EXPECT_GE(r.mass, std::abs(r.integral));
        strictly_less += r.mass < abs_one_point * (1 - 1e-6);
      }
    }
    EXPECT_GT(strictly_less, 0) << basis_name(b);  // psi changes sign inside faces
  }
}

}  // namespace
}  // namespace spherelet
