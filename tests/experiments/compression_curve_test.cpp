#include "spherelet/experiments/compression_curve.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace spherelet::experiments
