#include "spherelet/core/threshold.h"

#include <gtest/gtest.h>

#include <cmath>

#include "spherelet/core/quadrature.h"

namespace spherelet {
namespace {

FlatVector<double> analysed(const WaveletTransform& t, int level) {
  auto c =
      is_face_basis(t.basis())
          ? sample_faces(t.forest(), level, [](const Vec3& p) { return std::sqrt(std::abs(p.x)); })
          : sample_vertices(t.forest(), level,
                            [](const Vec3& p) { return std::sqrt(std::abs(p.x)); });
  t.analyse(c, level);
  return c;
}

TEST(Threshold, ZeroToleranceKeepsEveryNonzeroCoefficient) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 4);
  for (Basis b : {Basis::kLiftedButterfly, Basis::kBioHaar}) {
    const auto t = make_transform(forest, b);
    auto c = analysed(*t, 4);
    size_t nonzero = t->coefficient_count(0);
    for (size_t k = t->coefficient_count(0); k < c.size(); ++k) nonzero += c[k] != 0;
    const ThresholdCount n = apply_threshold(*t, c, 4, 0.0, 1.0);
    EXPECT_EQ(n.kept, nonzero);
    EXPECT_EQ(n.total, c.size());
  }
}

TEST(Threshold, AThresholderReusedAcrossTolerancesMatchesOneOffThresholding) {
  const GeodesicForest forest(ShapeKind::kTetrahedron, 5);
  for (Basis b : {Basis::kButterfly, Basis::kLiftedBioHaar}) {
    const auto t = make_transform(forest, b);
    const Thresholder reusable(*t, 5);
    for (int i : {2, 6, 10}) {
      auto a = analysed(*t, 5);
      auto c = a;
      const ThresholdCount once = apply_threshold(*t, a, 5, std::ldexp(1.0, -i), 1.0);
      const ThresholdCount again = reusable.apply(c, std::ldexp(1.0, -i), 1.0);
      EXPECT_EQ(once.kept, again.kept);
      EXPECT_EQ(a, c);
    }
  }
}

// The weight a rule gives one wavelet: the largest tolerance that keeps it alone (range 1).
double weight_of(const Thresholder& th, size_t size, size_t m) {
  double lo = 0, hi = 100;
  for (int step = 0; step < 80; ++step) {
    const double mid = 0.5 * (lo + hi);
    FlatVector<double> c(size, 0.0);
    c[m] = 1;
    th.apply(c, mid, 1.0);
    (c[m] != 0 ? lo : hi) = mid;
  }
  return lo;
}

TEST(Threshold, L1RuleAgreesAtTheFinestLevelAndWeighsCoarserWaveletsTwicePerLevel) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 4);
  const auto t = make_transform(forest, Basis::kLinear);
  const Thresholder l2(*t, 4), l1(*t, 4, ThresholdRule::kL1);
  const size_t n = forest.vertex_count(4);
  for (int j : {0, 1, 3}) {
    const size_t m = forest.vertex_count(j) + 1;  // new at level j + 1: a wavelet of level j
    const double ratio = weight_of(l1, n, m) / weight_of(l2, n, m);
    const double expected = std::ldexp(1.0, 3 - j);
    EXPECT_GT(ratio, 0.7 * expected) << j;
    EXPECT_LT(ratio, 1.4 * expected) << j;
  }
}

TEST(Threshold, HugeToleranceLeavesOnlyTheRoots) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 4);
  const auto t = make_transform(forest, Basis::kLinear);
  auto c = analysed(*t, 4);
  const ThresholdCount n = apply_threshold(*t, c, 4, 1e9, 1.0);
  EXPECT_EQ(n.kept, forest.vertex_count(0));
  for (size_t k = forest.vertex_count(0); k < c.size(); ++k) EXPECT_EQ(c[k], 0);
}

TEST(Threshold, KeptCountFallsAsToleranceGrowsAndErrorRises) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 6);
  const auto t = make_transform(forest, Basis::kLiftedLinear);
  const auto exact =
      sample_vertices(forest, 6, [](const Vec3& p) { return std::sqrt(std::abs(p.x)); });
  size_t previous_kept = SIZE_MAX;
  double previous_error = -1;
  for (int i = 12; i >= 0; i -= 3) {
    auto c = analysed(*t, 6);
    const ThresholdCount n = apply_threshold(*t, c, 6, std::ldexp(1.0, -i), 1.0);
    t->synthesise(c, 0, 6);
    double error = 0;
    for (size_t k = 0; k < c.size(); ++k) error = std::max(error, std::abs(c[k] - exact[k]));
    EXPECT_LE(n.kept, previous_kept);
    EXPECT_GE(error, previous_error);
    previous_kept = n.kept;
    previous_error = error;
  }
}

}  // namespace
}  // namespace spherelet
