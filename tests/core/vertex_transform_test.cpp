#include "spherelet/core/vertex_transform.h"

#include <gtest/gtest.h>

#include <cmath>

#include "param_names.h"
#include "spherelet/core/cascade.h"
#include "spherelet/core/quadrature.h"

namespace spherelet {
namespace {

class VertexBasisOnShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, VertexBasisOnShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

double max_gamma(const VertexTransform& t, std::span<const double> c, int from_level = 0) {
  double m = 0;
  for (size_t k = t.forest().vertex_count(from_level); k < c.size(); ++k) {
    m = std::max(m, std::abs(c[k]));
  }
  return m;
}

// From level 1 on. At level 0 the icosahedron's symmetry makes some 4 x 4 systems inconsistent
// (their sites' squared coordinates coincide in pairs) and the minimum-norm least-squares weights
// cannot kill every square there.
TEST_P(VertexBasisOnShape, QuadraticKillsTheSquaresOfTheCoordinates) {
  const int level = 5;
  const GeodesicForest forest(GetParam(), level);
  for (Basis b : {Basis::kQuadratic, Basis::kLiftedQuadratic}) {
    const VertexTransform t(forest, b);
    for (int axis = 0; axis < 3; ++axis) {
      auto c = sample_vertices(forest, level, [axis](const Vec3& p) {
        const double v = axis == 0 ? p.x : axis == 1 ? p.y : p.z;
        return v * v;
      });
      t.analyse(c, level);
      EXPECT_LT(max_gamma(t, c, 1), 1e-13) << basis_name(b) << " axis " << axis;
    }
  }
}

TEST_P(VertexBasisOnShape, LinearAndButterflyDoNotKillSquares) {
  // The failure case of the test above: a basis without the quadratic moments leaves gammas.
  const int level = 4;
  const GeodesicForest forest(GetParam(), level);
  for (Basis b : {Basis::kLinear, Basis::kButterfly}) {
    const VertexTransform t(forest, b);
    auto c = sample_vertices(forest, level, [](const Vec3& p) { return p.x * p.x; });
    t.analyse(c, level);
    EXPECT_GT(max_gamma(t, c), 1e-4) << basis_name(b);
  }
}

TEST_P(VertexBasisOnShape, PredictionWeightsSumToOneAndSitesAreCoarse) {
  const GeodesicForest forest(GetParam(), 4);
  for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly}) {
    const VertexTransform t(forest, b);
    for (int j = 0; j < 4; ++j) {
      const PredictionStencil& p = t.prediction(j);
      for (size_t i = 0; i < p.count; ++i) {
        double sum = 0;
        for (int k = 0; k < p.sites; ++k) {
          sum += p.weight_of(k, i);
          EXPECT_LT(p.site[k][i], p.first_vertex) << basis_name(b);
        }
        EXPECT_NEAR(sum, 1.0, 1e-13) << basis_name(b) << " level " << j;
      }
    }
  }
}

// integral of psi over the sphere by the finest level's one-point rule, and of |psi|.
std::pair<double, double> integrate(std::span<const double> v, std::span<const double> w) {
  double s = 0, a = 0;
  for (size_t k = 0; k < v.size(); ++k) {
    s += w[k] * v[k];
    a += w[k] * std::abs(v[k]);
  }
  return {s, a};
}

// The kernels keep their own copy of the stencils (Butterfly's sites packed per vertex), so one
// analysis level must give exactly the gammas of the stencil that prediction() exposes, which
// the sparse and point syntheses rebuild from: lambda_m - sum_k s~_k lambda_{site k}.
TEST_P(VertexBasisOnShape, OneAnalysisLevelGivesTheExposedStencilsGammas) {
  const int level = 4;
  const GeodesicForest forest(GetParam(), level);
  for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly}) {
    const VertexTransform t(forest, b);
    FlatVector<double> c(forest.vertex_count(level));
    for (size_t k = 0; k < c.size(); ++k) c[k] = std::sin(7.0 * static_cast<double>(k) + 1.0);
    const FlatVector<double> lambda = c;
    t.analyse(c, level, level - 1);
    const PredictionStencil& p = t.prediction(level - 1);
    for (size_t i = 0; i < p.count; ++i) {
      double predicted = 0;
      for (int k = 0; k < p.sites; ++k) predicted += p.weight_of(k, i) * lambda[p.site[k][i]];
      const size_t m = p.first_vertex + i;
      ASSERT_NEAR(c[m], lambda[m] - predicted, 1e-14) << basis_name(b) << " vertex " << m;
    }
  }
}

TEST_P(VertexBasisOnShape, SharedAndPackedStencilLayoutsGiveTheSameCoefficientsToTheBit) {
  const int level = 5;
  const GeodesicForest forest(GetParam(), level);
  for (Basis b : {Basis::kButterfly, Basis::kLiftedButterfly, Basis::kQuadratic}) {
    const VertexTransform packed(forest, b, LiftingIntegrals::kLocal, StencilLayout::kPacked);
    const VertexTransform shared(forest, b, LiftingIntegrals::kLocal, StencilLayout::kShared);
    FlatVector<double> c(forest.vertex_count(level));
    for (size_t k = 0; k < c.size(); ++k) c[k] = std::sin(3.0 * static_cast<double>(k) + 0.5);
    FlatVector<double> d = c;
    packed.analyse(c, level);
    shared.analyse(d, level);
    for (size_t k = 0; k < c.size(); ++k) ASSERT_EQ(c[k], d[k]) << basis_name(b) << " vertex " << k;
    packed.synthesise(c, 0, level);
    shared.synthesise(d, 0, level);
    for (size_t k = 0; k < c.size(); ++k) ASSERT_EQ(c[k], d[k]) << basis_name(b) << " vertex " << k;
  }
}

TEST_P(VertexBasisOnShape, LiftedWaveletsHaveAVanishingIntegral) {
  // Cascade psi_{1,m} five levels down and integrate it there (section 3.5).
  const int level = 6;
  const GeodesicForest forest(GetParam(), level);
  const auto w = vertex_areas(forest, level);
  for (Basis b : {Basis::kLiftedLinear, Basis::kLiftedQuadratic, Basis::kLiftedButterfly}) {
    const VertexTransform t(forest, b);
    for (uint32_t m = forest.vertex_count(1); m < forest.vertex_count(2); m += 7) {
      const auto psi = cascade_wavelet(t, 1, m, level);
      const auto [integral, mass] = integrate(psi, w);
      EXPECT_LT(std::abs(integral), 1e-12 * mass) << basis_name(b) << " m " << m;
    }
  }
}

TEST_P(VertexBasisOnShape, UnliftedWaveletsDoNotHaveAVanishingIntegral) {
  const int level = 6;
  const GeodesicForest forest(GetParam(), level);
  const auto w = vertex_areas(forest, level);
  for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly}) {
    const VertexTransform t(forest, b);
    const auto psi = cascade_wavelet(t, 1, forest.vertex_count(1), level);
    const auto [integral, mass] = integrate(psi, w);
    EXPECT_GT(std::abs(integral), 1e-3 * mass) << basis_name(b);
  }
}

// The local rule (basis.h): a level's weights come from that level and the next alone, so a
// forest cut at any depth has the same weights there, to the bit; the paper's rule does not.
TEST_P(VertexBasisOnShape, LocalLiftingWeightsDoNotDependOnTheForestsDepth) {
  const GeodesicForest shallow(GetParam(), 3), deep(GetParam(), 5);
  for (Basis b : {Basis::kLiftedLinear, Basis::kLiftedQuadratic, Basis::kLiftedButterfly}) {
    const VertexTransform a(shallow, b, LiftingIntegrals::kLocal);
    const VertexTransform c(deep, b, LiftingIntegrals::kLocal);
    const VertexTransform a_finest(shallow, b), c_finest(deep, b);
    EXPECT_EQ(c.lifting_integrals(), LiftingIntegrals::kLocal);
    EXPECT_EQ(c_finest.lifting_integrals(), LiftingIntegrals::kFinest);
    int finest_differs = 0;
    for (int j = 0; j < 3; ++j) {
      ASSERT_EQ(a.lift_v1(j).size(), c.lift_v1(j).size());
      for (size_t i = 0; i < a.lift_v1(j).size(); ++i) {
        ASSERT_EQ(a.lift_v1(j)[i], c.lift_v1(j)[i]) << basis_name(b) << " level " << j;
        ASSERT_EQ(a.lift_v2(j)[i], c.lift_v2(j)[i]) << basis_name(b) << " level " << j;
        finest_differs += a_finest.lift_v1(j)[i] != c_finest.lift_v1(j)[i];
      }
    }
    EXPECT_GT(finest_differs, 0) << basis_name(b);
  }
}

TEST_P(VertexBasisOnShape, LocalLiftingReconstructsPerfectly) {
  const int level = 5;
  const GeodesicForest forest(GetParam(), level);
  const auto f =
      sample_vertices(forest, level, [](const Vec3& p) { return std::sin(4 * p.x) + p.y * p.z; });
  for (Basis b : {Basis::kLiftedLinear, Basis::kLiftedQuadratic, Basis::kLiftedButterfly}) {
    const VertexTransform t(forest, b, LiftingIntegrals::kLocal);
    auto c = f;
    t.analyse(c, level);
    t.synthesise(c, 0, level);
    for (size_t k = 0; k < c.size(); ++k) ASSERT_NEAR(c[k], f[k], 1e-12) << basis_name(b);
  }
}

// The local integrals are the one-point rule where the paper's are exact for phi_{j,k} (section
// 3.5): the wavelets' integrals no longer vanish to round-off. Measured on the four shapes, as
// |integral psi_{1,m}| / integral |psi_{1,m}|: lifted Linear at most 1.7 %, lifted Butterfly 3.1 %
// (unlifted: 100 % and 72-81 %), but lifted Quadratic 57-65 % at worst and 30-38 % on average
// (unlifted 93-96 %): the one-point rule is far from the Quadratic scaling functions' integrals.
TEST_P(VertexBasisOnShape, LocalLiftingLeavesSmallWaveletIntegrals) {
  const int level = 6;
  const GeodesicForest forest(GetParam(), level);
  const auto w = vertex_areas(forest, level);
  struct Case {
    Basis lifted, plain;
    double max_share;  // of the largest |integral| / mass
  };
  for (const Case& c : {Case{Basis::kLiftedLinear, Basis::kLinear, 0.02},
                        Case{Basis::kLiftedQuadratic, Basis::kQuadratic, 0.7},
                        Case{Basis::kLiftedButterfly, Basis::kButterfly, 0.04}}) {
    const VertexTransform lifted(forest, c.lifted, LiftingIntegrals::kLocal);
    const VertexTransform unlifted(forest, c.plain);
    double worst = 0, mean = 0, mean_unlifted = 0;
    int n = 0;
    for (uint32_t m = forest.vertex_count(1); m < forest.vertex_count(2); m += 5, ++n) {
      const auto [il, ml] = integrate(cascade_wavelet(lifted, 1, m, level), w);
      const auto [iu, mu] = integrate(cascade_wavelet(unlifted, 1, m, level), w);
      worst = std::max(worst, std::abs(il) / ml);
      mean += std::abs(il) / ml;
      mean_unlifted += std::abs(iu) / mu;
    }
    EXPECT_LT(worst, c.max_share) << basis_name(c.lifted);
    EXPECT_LT(mean, 0.5 * mean_unlifted) << basis_name(c.lifted);
  }
}

// The refined local rule (basis.h's kLocalRefined, lifting_integrals.h): the weights of each level
// are those of any forest holding it, to the bit, as with the local rule.
TEST_P(VertexBasisOnShape, RefinedLocalLiftingWeightsDoNotDependOnTheForestsDepth) {
  const GeodesicForest shallow(GetParam(), 4), deep(GetParam(), 6);
  for (Basis b : {Basis::kLiftedLinear, Basis::kLiftedQuadratic, Basis::kLiftedButterfly}) {
    const VertexTransform a(shallow, b, LiftingIntegrals::kLocalRefined);
    const VertexTransform c(deep, b, LiftingIntegrals::kLocalRefined);
    EXPECT_EQ(c.lifting_integrals(), LiftingIntegrals::kLocalRefined);
    for (int j = 0; j < 4; ++j) {
      ASSERT_EQ(a.lift_v1(j).size(), c.lift_v1(j).size());
      for (size_t i = 0; i < a.lift_v1(j).size(); ++i) {
        ASSERT_EQ(a.lift_v1(j)[i], c.lift_v1(j)[i]) << basis_name(b) << " level " << j;
        ASSERT_EQ(a.lift_v2(j)[i], c.lift_v2(j)[i]) << basis_name(b) << " level " << j;
      }
    }
  }
}

TEST_P(VertexBasisOnShape, RefinedLocalLiftingReconstructsPerfectly) {
  const int level = 5;
  const GeodesicForest forest(GetParam(), level);
  const auto f =
      sample_vertices(forest, level, [](const Vec3& p) { return std::sin(4 * p.x) + p.y * p.z; });
  for (Basis b : {Basis::kLiftedLinear, Basis::kLiftedQuadratic, Basis::kLiftedButterfly}) {
    const VertexTransform t(forest, b, LiftingIntegrals::kLocalRefined);
    auto c = f;
    t.analyse(c, level);
    t.synthesise(c, 0, level);
    for (size_t k = 0; k < c.size(); ++k) ASSERT_NEAR(c[k], f[k], 1e-12) << basis_name(b);
  }
}

// Issue 16: with the refined local rule every lifted wavelet's integral vanishes to 1 % of its
// mass, |integral psi_{j,m}| / integral |psi_{j,m}|, for every wavelet of levels 0..J, measured on
// finer levels than the weights rest on (cascade.h): integral psi by the one-point rule of level
// N (the scaling functions' integrals there, coarsened: the same as synthesising psi to level N
// and integrating it), N at least 3 levels below j + 1 and below any level the rule reads at j
// (Quadratic's integrals converge slowly, about 4x per level: 5 levels below), and integral |psi|,
// which only scales the share, over psi's support at level j + 3, flat triangles with spherical
// areas (within about 1 % of its value deeper). The local rule fails the same measure. Levels up
// to 6, every rule, |psi| at j + 4: bench/lifting_integrals_bench.cpp and docs/core.md.
TEST_P(VertexBasisOnShape, RefinedLocalLiftingWaveletIntegralsVanishToOnePercent) {
  const ShapeKind shape = GetParam();
  struct Case {
    Basis lifted, plain;
    int levels;     // J
    int numerator;  // N
    double local;   // the local rule's worst share on levels 0..2 exceeds this
  };
  // The icosahedron has 4-5 times the other shapes' wavelets per level: one level fewer.
  const int j = shape == ShapeKind::kIcosahedron ? 3 : 4;
  for (const Case& c : {Case{Basis::kLiftedLinear, Basis::kLinear, j, j + 4, 5e-4},
                        Case{Basis::kLiftedButterfly, Basis::kButterfly, j, j + 4, 3e-3},
                        Case{Basis::kLiftedQuadratic, Basis::kQuadratic, 3, 9, 0.4}}) {
    const GeodesicForest fine(shape, c.numerator), coarse(shape, c.levels + 1);
    const VertexTransform stencils(fine, c.plain, LiftingIntegrals::kFinest,
                                   StencilLayout::kShared);
    const auto phi = scaling_integrals(stencils, c.numerator);
    for (LiftingIntegrals rule : {LiftingIntegrals::kLocalRefined, LiftingIntegrals::kLocal}) {
      const bool refined = rule == LiftingIntegrals::kLocalRefined;
      const VertexTransform weights(coarse, c.lifted, rule);
      WaveletIntegrals mass(stencils, &weights);
      double worst = 0;
      for (int level = 0; level <= (refined ? c.levels : 2); ++level) {
        const PredictionStencil& p = stencils.prediction(level);
        for (size_t i = 0; i < p.count; ++i) {
          const size_t m = p.first_vertex + i;
          const double integral = phi[level + 1][m] -
                                  weights.lift_v1(level)[i] * phi[level][p.site[0][i]] -
                                  weights.lift_v2(level)[i] * phi[level][p.site[1][i]];
          const double share = std::abs(integral) / mass.of(level, m, level + 3).mass;
          worst = std::max(worst, share);
          if (refined) {
            ASSERT_LT(share, 0.01) << basis_name(c.lifted) << " level " << level << " vertex " << m;
          }
        }
      }
      if (!refined) {
        EXPECT_GT(worst, c.local) << basis_name(c.lifted);
      }
    }
  }
}

TEST(VertexTransform, HemisphereBoundaryStencilsUseOnlyExistingVertices) {
  const GeodesicForest forest(ShapeKind::kHemisphere, 4);
  for (Basis b : {Basis::kQuadratic, Basis::kButterfly}) {
    const VertexTransform t(forest, b);
    for (int j = 0; j < 4; ++j) {
      const PredictionStencil& p = t.prediction(j);
      for (size_t i = 0; i < p.count; ++i) {
        for (int k = 0; k < p.sites; ++k) EXPECT_LT(p.site[k][i], p.first_vertex);
      }
    }
  }
}

TEST(VertexTransform, ButterflyReflectsMissingFacesAtTheHemisphereBoundary) {
  // Section 4.2: a face missing across the boundary is the mirror image of the face inside. On a
  // boundary edge face B mirrors A: f2 -> f1, e3 -> e2, e4 -> e1. A far corner missing across a
  // boundary edge mirrors the face's own corner opposite that edge: e1 -> v1, e2 -> v2 (face A),
  // e3 -> v2, e4 -> v1 (face B).
  const GeodesicForest forest(ShapeKind::kHemisphere, 3);
  const VertexTransform t(forest, Basis::kButterfly);
  int boundary_edges = 0, missing_corners = 0;
  for (int j = 0; j < 3; ++j) {
    const PredictionStencil& p = t.prediction(j);
    const VertexStencils& raw = forest.stencils(j);
    auto resolved_e = [&](const FlatVector<uint32_t>& e, const FlatVector<uint32_t>& fallback,
                          size_t i) { return e[i] != VertexStencils::kNone ? e[i] : fallback[i]; };
    for (size_t i = 0; i < p.count; ++i) {
      EXPECT_EQ(p.site[4][i], resolved_e(raw.e1, raw.v1, i));
      EXPECT_EQ(p.site[5][i], resolved_e(raw.e2, raw.v2, i));
      missing_corners +=
          (raw.e1[i] == VertexStencils::kNone) + (raw.e2[i] == VertexStencils::kNone);
      if (raw.f2[i] == VertexStencils::kNone) {
        ++boundary_edges;
        EXPECT_EQ(p.site[3][i], raw.f1[i]);
        EXPECT_EQ(p.site[6][i], p.site[5][i]);
        EXPECT_EQ(p.site[7][i], p.site[4][i]);
      } else {
        EXPECT_EQ(p.site[3][i], raw.f2[i]);
        EXPECT_EQ(p.site[6][i], resolved_e(raw.e3, raw.v2, i));
        EXPECT_EQ(p.site[7][i], resolved_e(raw.e4, raw.v1, i));
        missing_corners +=
            (raw.e3[i] == VertexStencils::kNone) + (raw.e4[i] == VertexStencils::kNone);
      }
    }
  }
  EXPECT_EQ(boundary_edges, 4 + 8 + 16);  // 4 * 2^j boundary edges per level
  EXPECT_GT(missing_corners, 0);
}

TEST(VertexTransform, ButterflyOnTheHemisphereReproducesFunctionsEvenAcrossTheEquator) {
  // Reflection makes the scheme exact for data mirrored across the boundary: f = z^2 + x has
  // small gammas near the equator, no larger than in the interior.
  const GeodesicForest forest(ShapeKind::kHemisphere, 6);
  const VertexTransform t(forest, Basis::kButterfly);
  auto c = sample_vertices(forest, 6, [](const Vec3& p) { return p.z * p.z + p.x; });
  t.analyse(c, 6);
  double boundary = 0, interior = 0;
  const VertexStencils& raw = forest.stencils(5);
  for (size_t i = 0; i < raw.size(); ++i) {
    const double g = std::abs(c[raw.first_vertex + i]);
    if (raw.f2[i] == VertexStencils::kNone) {
      boundary = std::max(boundary, g);
    } else {
      interior = std::max(interior, g);
    }
  }
  EXPECT_LE(boundary, interior);
}

TEST(VertexTransform, LinearPredictionIsTheMidpointAverage) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 1);
  const VertexTransform t(forest, Basis::kLinear);
  FlatVector<double> c(forest.vertex_count(1), 0.0);
  c[0] = 2;  // the north pole; its six... four edges' midpoints predict 1
  t.synthesise(c, 0, 1);
  const VertexStencils& s = forest.stencils(0);
  for (size_t i = 0; i < s.size(); ++i) {
    const bool touches_pole = s.v1[i] == 0 || s.v2[i] == 0;
    EXPECT_EQ(c[s.first_vertex + i], touches_pole ? 1.0 : 0.0);
  }
}

}  // namespace
}  // namespace spherelet
