#include "spherelet/experiments/compression_curve.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "spherelet/core/quadrature.h"

namespace spherelet::experiments {
namespace {

double smooth(const Vec3& p) {
  return std::exp(p.x) * std::cos(3 * p.y) + p.z * p.z;
}

TEST(CompressionCurve, MoreCoefficientsGiveSmallerErrors) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 6);
  for (Basis b : {Basis::kLiftedButterfly, Basis::kLiftedBioHaar}) {
    const auto curve = compression_curve(forest, b, smooth, 12);
    ASSERT_EQ(curve.size(), 13u);
    for (size_t i = 1; i < curve.size(); ++i) {
      EXPECT_GE(curve[i].coefficients, curve[i - 1].coefficients) << basis_name(b);
      EXPECT_LE(curve[i].error.relative_l1, curve[i - 1].error.relative_l1 * (1 + 1e-12));
    }
    EXPECT_LT(curve.back().error.relative_l1, curve.front().error.relative_l1 / 20);
  }
}

TEST(CompressionCurve, ErrorIsMeasuredOneLevelBelowTheExpansion) {
  // With every coefficient of the expansion kept, what remains is the finest level the
  // expansion leaves out: nonzero, and for a smooth function shrinking at second order (about
  // four-fold) per level of the Linear basis.
  double previous = 0;
  for (int level : {5, 6}) {
    const GeodesicForest forest(ShapeKind::kOctahedron, level);
    const auto curve = compression_curve(forest, Basis::kLinear, smooth, 40);
    const CurvePoint& all = curve.back();
    EXPECT_EQ(all.coefficients, forest.vertex_count(level - 1));
    EXPECT_GT(all.error.relative_l1, 0);
    if (previous > 0) {
      EXPECT_LT(all.error.relative_l1, previous / 3);
    }
    previous = all.error.relative_l1;
  }
}

TEST(CompressionCurve, CoefficientsForErrorInterpolatesInLogLog) {
  std::vector<CurvePoint> curve(2);
  curve[0].coefficients = 100;
  curve[0].error.relative_l1 = 1e-2;
  curve[1].coefficients = 10000;
  curve[1].error.relative_l1 = 1e-4;
  EXPECT_NEAR(coefficients_for_error(curve, 1e-3), 1000, 1e-6);
  EXPECT_EQ(coefficients_for_error(curve, 1e-5), 0);  // never reached
}

TEST(CompressionCurve, CsvHasAHeaderAndOneRowPerPoint) {
  const GeodesicForest forest(ShapeKind::kTetrahedron, 3);
  const auto curve = compression_curve(forest, Basis::kBioHaar, smooth, 3);
  const std::string csv = curves_csv(curve);
  EXPECT_EQ(csv.rfind("basis,threshold_exponent,coefficients,relative_l1", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_NE(csv.find("\nbio-haar,3,"), std::string::npos);
}

// f at a vertex, computed here (not by sample_vertices), for the independent checks below.
std::vector<double> f_at_vertices(const GeodesicForest& forest, int level) {
  std::vector<double> v;
  const auto pos = forest.positions();
  for (uint32_t i = 0; i < forest.vertex_count(level); ++i) v.push_back(smooth(pos[i]));
  return v;
}

double max_abs_difference(std::span<const double> a, std::span<const double> b) {
  double d = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

CurveOptions with(Sampling s, LiftingIntegrals l = LiftingIntegrals::kFinest) {
  CurveOptions o;
  o.sampling = s;
  o.lifting = l;
  return o;
}

// Unlifted interpolating bases: lambda_E is f at the level-E vertices whether f is sampled at E
// or at E + 1 and analysed one level (the gammas of level E dropped), so the two samplings give
// the same expansion to the bit, and the same curve.
TEST(PreparedExpansion, ForInterpolatingBasesBothSamplingsAreFAtTheExpansionsVertices) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 5);
  const std::vector<double> f4 = f_at_vertices(forest, 4);
  for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly}) {
    const PreparedExpansion below(forest, b, smooth, with(Sampling::kErrorLevel));
    const PreparedExpansion paper(forest, b, smooth, with(Sampling::kExpansionLevel));
    ASSERT_EQ(below.level(), 4);
    ASSERT_EQ(below.finest_lambdas().size(), f4.size());
    ASSERT_EQ(paper.finest_lambdas().size(), f4.size());
    for (size_t k = 0; k < f4.size(); ++k) {
      EXPECT_EQ(below.finest_lambdas()[k], f4[k]) << basis_name(b) << " vertex " << k;
      EXPECT_EQ(paper.finest_lambdas()[k], f4[k]) << basis_name(b) << " vertex " << k;
    }
    EXPECT_TRUE(std::equal(below.analysed().begin(), below.analysed().end(),
                           paper.analysed().begin(), paper.analysed().end()))
        << basis_name(b);
    EXPECT_EQ(below.range(), paper.range());
    const auto a = compression_curve(forest, b, smooth, 14, with(Sampling::kErrorLevel));
    const auto c = compression_curve(forest, b, smooth, 14, with(Sampling::kExpansionLevel));
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].coefficients, c[i].coefficients) << basis_name(b) << " 2^-" << i;
      EXPECT_EQ(a[i].error.relative_l1, c[i].error.relative_l1) << basis_name(b) << " 2^-" << i;
    }
  }
}

// Lifted Linear: sampled at E + 1, the update step of level E moves lambda_{E,k} by
// sum_m s_{E,k,m} gamma_{E,m} over the new vertices m whose edge ends at k, with
// gamma_m = f(m) - (f(v1) + f(v2)) / 2 and s_{E,k,m} = I_{E+1,m} / (2 I_{E,k}) (section 3.5).
// Computed here from the forest's stencils and one-point areas: with the paper's rule on the
// forest of level E + 1, I_{E+1} is the one-point rule there and I_{E,k} = I_{E+1,k} + sum_m
// I_{E+1,m} / 2 (the refinement relation, Linear's weights 1/2); with the local rule I_{E,k} is
// the one-point rule at level E. Sampled at E, lambda_E is f itself.
TEST(PreparedExpansion, LiftedLinearSampledBelowIsLiftedByTheDroppedGammas) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 5);
  const int e = 4;
  const std::vector<double> f5 = f_at_vertices(forest, 5);
  const FlatVector<double> fine_area = vertex_areas(forest, 5),
                           coarse_area = vertex_areas(forest, e);
  const VertexStencils& st = forest.stencils(e);
  const size_t n = forest.vertex_count(e);
  for (LiftingIntegrals rule : {LiftingIntegrals::kFinest, LiftingIntegrals::kLocal}) {
    std::vector<double> integral(n);
    for (size_t k = 0; k < n; ++k) {
      integral[k] = rule == LiftingIntegrals::kLocal ? coarse_area[k] : fine_area[k];
    }
    if (rule == LiftingIntegrals::kFinest) {
      for (size_t i = 0; i < st.size(); ++i) {
        const double im = fine_area[st.first_vertex + i];
        integral[st.v1[i]] += 0.5 * im;
        integral[st.v2[i]] += 0.5 * im;
      }
    }
    std::vector<double> expected(f5.begin(), f5.begin() + static_cast<ptrdiff_t>(n));
    for (size_t i = 0; i < st.size(); ++i) {
      const uint32_t m = st.first_vertex + static_cast<uint32_t>(i), a = st.v1[i], b = st.v2[i];
      const double gamma = f5[m] - 0.5 * (f5[a] + f5[b]);
      expected[a] += fine_area[m] / (2 * integral[a]) * gamma;
      expected[b] += fine_area[m] / (2 * integral[b]) * gamma;
    }
    const PreparedExpansion below(forest, Basis::kLiftedLinear, smooth,
                                  with(Sampling::kErrorLevel, rule));
    const PreparedExpansion paper(forest, Basis::kLiftedLinear, smooth,
                                  with(Sampling::kExpansionLevel, rule));
    const std::span<const double> f4(f5.data(), n);
    const double moved = max_abs_difference(expected, f4);
    EXPECT_GT(moved, 1e-4 * below.range()) << lifting_integrals_name(rule);
    EXPECT_LT(max_abs_difference(below.finest_lambdas(), expected), 1e-12 * below.range())
        << lifting_integrals_name(rule);
    EXPECT_EQ(max_abs_difference(paper.finest_lambdas(), f4), 0.0) << lifting_integrals_name(rule);
    EXPECT_GT(max_abs_difference(below.analysed(), paper.analysed()), 1e-4 * below.range())
        << lifting_integrals_name(rule);
  }
}

// Face bases: sampled at E + 1 and analysed, lambda_{E,f} is the area-weighted mean of the four
// children's face-rule samples (Bio-Haar, and lifted Bio-Haar, whose dual lifting changes only
// gammas); sampled at E, it is the face rule on f's level-E face itself.
TEST(PreparedExpansion, FaceBasesSampledBelowAverageTheChildren) {
  const GeodesicForest forest(ShapeKind::kTetrahedron, 5);
  const int e = 4;
  const FlatVector<double> child = sample_faces(forest, 5, smooth);
  const FlatVector<double> area = face_areas(forest, 5);
  const GeodesicForest coarse(ShapeKind::kTetrahedron, e);
  const FlatVector<double> own = sample_faces(coarse, e, smooth);
  std::vector<double> mean(forest.face_count(e));
  for (size_t f = 0; f < mean.size(); ++f) {
    double sum = 0, a = 0;
    for (size_t c = 4 * f; c < 4 * f + 4; ++c) sum += area[c] * child[c], a += area[c];
    mean[f] = sum / a;
  }
  for (Basis b : {Basis::kBioHaar, Basis::kLiftedBioHaar}) {
    const PreparedExpansion below(forest, b, smooth, with(Sampling::kErrorLevel));
    const PreparedExpansion paper(forest, b, smooth, with(Sampling::kExpansionLevel));
    EXPECT_LT(max_abs_difference(below.finest_lambdas(), mean), 1e-12 * below.range());
    EXPECT_EQ(max_abs_difference(paper.finest_lambdas(), own), 0.0);
    EXPECT_GT(max_abs_difference(mean, own), 1e-5 * below.range()) << basis_name(b);
  }
}

// Sampled at E, the expansion is synthesised one more level with zero gammas for the error:
// with every coefficient kept, Linear gives back f at the level-E vertices and the mean of the
// edge's ends at the new ones.
TEST(PreparedExpansion, SampledAtTheExpansionLevelItIsMeasuredOneLevelBelow) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 4);
  const PreparedExpansion p(forest, Basis::kLinear, smooth, with(Sampling::kExpansionLevel));
  FlatVector<double> c, g;
  p.threshold(0, c);
  p.reconstruct(c, g);
  const std::vector<double> f3 = f_at_vertices(forest, 3);
  ASSERT_EQ(g.size(), forest.vertex_count(4));
  for (size_t k = 0; k < f3.size(); ++k) EXPECT_NEAR(g[k], f3[k], 1e-13) << k;
  const VertexStencils& st = forest.stencils(3);
  for (size_t i = 0; i < st.size(); ++i) {
    EXPECT_NEAR(g[st.first_vertex + i], 0.5 * (f3[st.v1[i]] + f3[st.v2[i]]), 1e-13) << i;
  }
  EXPECT_EQ(p.samples().size(), g.size());
  EXPECT_EQ(p.error(g).relative_l1,
            compression_curve(forest, Basis::kLinear, smooth, 40, with(Sampling::kExpansionLevel))
                .back()
                .error.relative_l1);
}

// The lifting rule reaches the transform of the lifted vertex bases only: lifted Quadratic's
// curve moves, Quadratic's and lifted Bio-Haar's do not (their filters rest on no I_{j,k}).
TEST(CompressionCurve, TheLiftingRuleChangesTheLiftedVertexBasesOnly) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 5);
  for (Basis b : {Basis::kQuadratic, Basis::kLiftedQuadratic, Basis::kLiftedBioHaar}) {
    const auto finest = compression_curve(forest, b, smooth, 14, with(Sampling::kErrorLevel));
    const auto local = compression_curve(forest, b, smooth, 14,
                                         with(Sampling::kErrorLevel, LiftingIntegrals::kLocal));
    size_t counts_differ = 0;
    for (size_t i = 0; i < finest.size(); ++i) {
      counts_differ += finest[i].coefficients != local[i].coefficients;
      if (b != Basis::kLiftedQuadratic) {
        EXPECT_EQ(finest[i].coefficients, local[i].coefficients) << basis_name(b) << i;
        EXPECT_EQ(finest[i].error.relative_l1, local[i].error.relative_l1) << basis_name(b) << i;
      }
    }
    if (b == Basis::kLiftedQuadratic) {
      EXPECT_GT(counts_differ, 0u);
    }
  }
}

// threshold_scale multiplies every eps: scale 2 at 2^-(i+1) is the point of 2^-i, to the bit.
TEST(CompressionCurve, ThresholdScaleMovesThePointsAlongTheCurve) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 4);
  CurveOptions twice;
  twice.threshold_scale = 2;
  const auto a = compression_curve(forest, Basis::kLiftedButterfly, smooth, 10);
  const auto b = compression_curve(forest, Basis::kLiftedButterfly, smooth, 11, twice);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b[i + 1].coefficients, a[i].coefficients) << i;
    EXPECT_EQ(b[i + 1].error.relative_l1, a[i].error.relative_l1) << i;
  }
}

TEST(CompressionCurve, SamplingNamesRoundTrip) {
  for (Sampling s : {Sampling::kErrorLevel, Sampling::kExpansionLevel}) {
    EXPECT_EQ(parse_sampling(sampling_name(s)), s);
  }
  EXPECT_EQ(sampling_name(Sampling::kExpansionLevel), "expansion-level");
  EXPECT_FALSE(parse_sampling("paper").has_value());
}

TEST(PreparedExpansion, RefusesAnExpansionForestOfAnotherLevel) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 4), wrong(ShapeKind::kOctahedron, 2);
  CurveOptions o = with(Sampling::kExpansionLevel);
  o.expansion_forest = &wrong;
  EXPECT_THROW(PreparedExpansion(forest, Basis::kLinear, smooth, o), std::invalid_argument);
}

}  // namespace
}  // namespace spherelet::experiments
