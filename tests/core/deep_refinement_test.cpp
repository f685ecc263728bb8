#include "spherelet/core/deep_refinement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "spherelet/core/quadrature.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {
namespace {

// Smooth but for a kink along a great circle and a steep front: large gammas in a few places.
double featured(const Vec3& p) {
  return std::sqrt(std::abs(p.x)) + 0.5 * std::tanh(12 * (p.z - 0.3));
}

double smooth(const Vec3& p) {
  return 1 + 0.5 * p.x + 0.25 * p.y * p.z;
}

// The perfect oracle of section 4.3 at the same level: the dense expansion, thresholded.
struct Dense {
  Dense(ShapeKind shape, Basis basis, int level, double eps)
      : forest(shape, level), transform(make_transform(forest, basis)) {
    const bool faces = is_face_basis(basis);
    samples =
        faces ? sample_faces(forest, level, featured) : sample_vertices(forest, level, featured);
    weights = faces ? face_areas(forest, level) : vertex_areas(forest, level);
    const auto [lo, hi] = std::minmax_element(samples.begin(), samples.end());
    range = *hi - *lo;
    coefficients = samples;
    transform->analyse(coefficients, level);
    count = apply_threshold(*transform, coefficients, level, eps, range);
    reconstruction = coefficients;
    transform->synthesise(reconstruction, 0, level);
    error = error_norms(samples, reconstruction, weights);
  }
  GeodesicForest forest;
  std::unique_ptr<WaveletTransform> transform;
  FlatVector<double> samples, weights, coefficients, reconstruction;
  double range = 0;
  ThresholdCount count;
  ErrorNorms error;
};

struct Case {
  ShapeKind shape;
  int level;
};
constexpr Case kCases[] = {{ShapeKind::kIcosahedron, 5}, {ShapeKind::kTetrahedron, 6}};
constexpr double kThresholds[] = {1.0 / 16, 1.0 / 64, 1.0 / 256};

// Figure 11: "the curves are identical". For the interpolating bases and Bio-Haar the search's
// gammas are the final ones, so it keeps exactly what dense thresholding keeps.
TEST(DeepRefinement, KeepsExactlyTheDenseThresholdedCoefficientsForTheUnliftedBases) {
  for (const Case& k : kCases) {
    for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly, Basis::kBioHaar}) {
      for (double eps : kThresholds) {
        const Dense dense(k.shape, b, k.level, eps);
        const DeepRefinement deep =
            deep_refinement({k.shape, b, k.level, eps, dense.range}, featured);
        EXPECT_EQ(deep.count.kept, dense.count.kept) << basis_name(b) << " eps " << eps;
        EXPECT_LT(deep.count.total, dense.count.total / 2) << basis_name(b) << " eps " << eps;
        const FlatVector<double> g =
            synthesise_on_dense(*deep.transform, deep.coefficients, dense.forest);
        for (size_t i = 0; i < g.size(); ++i) {
          ASSERT_NEAR(g[i], dense.reconstruction[i], 1e-12) << basis_name(b) << " eps " << eps;
        }
      }
    }
  }
}

// The lifted bases prune on the unlifted gammas (the local AnalysisI of section 4.3), then lift
// on the sparse tree, sampled two levels below its leaves, with its own integrals: close to the
// dense figures, not equal (measured: counts within 8 %, errors mostly within 5 %, at worst 29 %
// for lifted Quadratic). Lifted Bio-Haar's filters are the dense ones, so it is exact.
TEST(DeepRefinement, MatchesDenseThresholdingCloselyForTheLiftedBases) {
  for (const Case& k : kCases) {
    for (Basis b : {Basis::kLiftedLinear, Basis::kLiftedQuadratic, Basis::kLiftedButterfly,
                    Basis::kLiftedBioHaar}) {
      for (double eps : kThresholds) {
        const Dense dense(k.shape, b, k.level, eps);
        const DeepRefinement deep =
            deep_refinement({k.shape, b, k.level, eps, dense.range}, featured);
        const double kept = static_cast<double>(deep.count.kept);
        const double want = static_cast<double>(dense.count.kept);
        EXPECT_NEAR(kept / want, 1.0, 0.1) << basis_name(b) << " eps " << eps;
        if (b == Basis::kLiftedBioHaar) {
          EXPECT_EQ(deep.count.kept, dense.count.kept);
        }
        const FlatVector<double> g =
            synthesise_on_dense(*deep.transform, deep.coefficients, dense.forest);
        const double l1 = error_norms(dense.samples, g, dense.weights).relative_l1;
        EXPECT_NEAR(l1 / dense.error.relative_l1, 1.0, 0.35) << basis_name(b) << " eps " << eps;
      }
    }
  }
}

// The paper's procedure, the lifted analysis on the pruned tree alone: its leaves hold point
// samples where the dense analysis holds lifted averages, and the error grows.
TEST(DeepRefinement, LiftingOnThePrunedTreeAloneErrsMoreThanSamplingBelowItsLeaves) {
  const Case k = kCases[0];
  const double eps = 1.0 / 256;
  for (Basis b : {Basis::kLiftedLinear, Basis::kLiftedQuadratic}) {
    const Dense dense(k.shape, b, k.level, eps);
    double l1[2];
    for (int depth : {0, 2}) {
      const DeepRefinement deep =
          deep_refinement({k.shape, b, k.level, eps, dense.range, depth}, featured);
      const FlatVector<double> g =
          synthesise_on_dense(*deep.transform, deep.coefficients, dense.forest);
      l1[depth / 2] = error_norms(dense.samples, g, dense.weights).relative_l1;
    }
    EXPECT_GT(l1[0], 1.5 * dense.error.relative_l1) << basis_name(b);  // measured 1.9 and 2.7
    EXPECT_LT(l1[1], 1.1 * dense.error.relative_l1) << basis_name(b);
  }
}

TEST(DeepRefinement, PeakMemoryFollowsTheKeptCoefficientsNotTheLevel) {
  // A smooth function explored to levels 6 and 9: 64 times the triangles visited, the same held,
  // because its gammas fall below the threshold by level 4 or so.
  std::vector<DeepRefinement> runs;
  for (int level : {6, 9}) {
    runs.push_back(deep_refinement(
        {ShapeKind::kTetrahedron, Basis::kLiftedButterfly, level, 1.0 / 512, 1.0}, smooth));
    const DeepRefinementStats& s = runs.back().stats;
    EXPECT_EQ(s.visited, 4 * ((uint64_t{1} << (2 * level + 2)) - 1) / 3);  // every triangle
    // The search holds what it keeps and the current path, nothing else.
    EXPECT_LE(s.peak_held, s.kept + level + 1);
  }
  EXPECT_GT(runs[0].count.kept, 20u);  // not trivially empty
  EXPECT_LE(runs[1].count.kept, runs[0].count.kept + 20);
  EXPECT_LE(runs[1].stats.peak_bytes, runs[0].stats.peak_bytes * 5 / 4);
  EXPECT_LE(runs[1].forest->triangle_count(), runs[0].forest->triangle_count() * 5 / 4);
  // The dense forest of level 9 alone, without a transform or coefficients.
  EXPECT_LT(20 * runs[1].stats.peak_bytes,
            GeodesicForest(ShapeKind::kTetrahedron, 9).memory_bytes());
}

TEST(DeepRefinement, TheForestMeetsItsBasisRestriction) {
  const DeepRefinement deep =
      deep_refinement({ShapeKind::kOctahedron, Basis::kButterfly, 6, 1.0 / 128, 2.0}, featured);
  const SparseForest& f = *deep.forest;
  EXPECT_GT(deep.stats.restriction_added, 0u);
  for (uint32_t t = 0; t < f.triangle_count(); ++t) {
    if (!f.subdivided(t)) continue;
    const RequiredFaces need = required_faces(f.shape(), Restriction::kTwoNeighbourhood, f.id(t));
    for (int k = 0; k < need.count; ++k) EXPECT_TRUE(f.contains(need.face[k]));
  }
}

TEST(DeepRefinement, RejectsOptionsOutOfRange) {
  const DeepRefinementOptions ok{ShapeKind::kTetrahedron, Basis::kLinear, 2, 0.1, 1.0};
  auto with = [&](auto change) {
    DeepRefinementOptions o = ok;
    change(o);
    return o;
  };
  EXPECT_NO_THROW(deep_refinement(ok, smooth));
  EXPECT_THROW(deep_refinement(with([](auto& o) { o.level = -1; }), smooth), std::invalid_argument);
  EXPECT_THROW(deep_refinement(with([](auto& o) { o.level = 30; }), smooth), std::invalid_argument);
  EXPECT_THROW(deep_refinement(with([](auto& o) { o.threshold = -1; }), smooth),
               std::invalid_argument);
  EXPECT_THROW(deep_refinement(with([](auto& o) { o.threshold = NAN; }), smooth),
               std::invalid_argument);
  EXPECT_THROW(deep_refinement(with([](auto& o) { o.range = 0; }), smooth), std::invalid_argument);
  const double eps[] = {0.1};
  EXPECT_THROW(deep_refinement_curve(ok, smooth, eps, 1), std::invalid_argument);
  EXPECT_THROW(sampled_range(ShapeKind::kTetrahedron, 31, smooth), std::invalid_argument);
}

TEST(DeepRefinement, SampledRangeIsTheRangeOfTheDenseSamples) {
  const GeodesicForest dense(ShapeKind::kHemisphere, 5);
  const FlatVector<double> s = sample_vertices(dense, 5, featured);
  const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
  EXPECT_EQ(sampled_range(ShapeKind::kHemisphere, 5, featured), *hi - *lo);
}

TEST(DeepRefinement, CurveKeepsMoreAndErrsLessAsTheThresholdFalls) {
  const double eps[] = {1.0 / 8, 1.0 / 64, 1.0 / 512};
  const auto curve = deep_refinement_curve(
      {ShapeKind::kIcosahedron, Basis::kLiftedButterfly, 5, 0, 2.0}, featured, eps, 5);
  ASSERT_EQ(curve.size(), 3u);
  for (size_t i = 1; i < curve.size(); ++i) {
    EXPECT_GT(curve[i].coefficients, curve[i - 1].coefficients);
    EXPECT_LT(curve[i].error.relative_l1, curve[i - 1].error.relative_l1);
  }
  EXPECT_GT(curve.back().error.relative_l1, 0);
  EXPECT_EQ(curve[0].threshold, eps[0]);
}

}  // namespace
}  // namespace spherelet
