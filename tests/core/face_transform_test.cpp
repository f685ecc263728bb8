#include "spherelet/core/face_transform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "param_names.h"
#include "spherelet/core/cascade.h"
#include "spherelet/core/quadrature.h"

namespace spherelet {
namespace {

class FaceBasisOnShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, FaceBasisOnShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

double max_gamma(const FaceTransform& t, std::span<const double> c, int from_level = 0) {
  double m = 0;
  for (size_t k = t.forest().face_count(from_level); k < c.size(); ++k) {
    m = std::max(m, std::abs(c[k]));
  }
  return m;
}

SphereFunction square(int axis) {
  return [axis](const Vec3& p) {
    const double v = axis == 0 ? p.x : axis == 1 ? p.y : p.z;
    return v * v;
  };
}

// From level 1 on: the octahedron's eight roots are turned and mirrored copies of each other, so
// their x^2, y^2, z^2 moments coincide up to a swap and the level-0 systems only admit a
// least-squares solution.
TEST_P(FaceBasisOnShape, LiftedBioHaarKillsTheSquaresOfTheCoordinates) {
  const int level = 5;
  const GeodesicForest forest(GetParam(), level);
  const FaceTransform t(forest, Basis::kLiftedBioHaar);
  for (int axis = 0; axis < 3; ++axis) {
    auto c = sample_faces(forest, level, square(axis));
    t.analyse(c, level);
    EXPECT_LT(max_gamma(t, c, 1), 1e-12) << "axis " << axis;
  }
}

TEST_P(FaceBasisOnShape, BioHaarDoesNotKillSquares) {
  const int level = 4;
  const GeodesicForest forest(GetParam(), level);
  const FaceTransform t(forest, Basis::kBioHaar);
  auto c = sample_faces(forest, level, square(0));
  t.analyse(c, level);
  EXPECT_GT(max_gamma(t, c), 1e-4);
}

TEST_P(FaceBasisOnShape, BioHaarWaveletsHaveAVanishingIntegral) {
  const int level = 5;
  const GeodesicForest forest(GetParam(), level);
  const auto area = face_areas(forest, level);
  for (Basis b : {Basis::kBioHaar, Basis::kLiftedBioHaar}) {
    const FaceTransform t(forest, b);
    for (size_t m = 0; m < 3 * forest.face_count(1); m += 5) {
      const auto psi = cascade_wavelet(t, 1, m, level);
      double integral = 0, mass = 0;
      for (size_t k = 0; k < psi.size(); ++k) {
        integral += area[k] * psi[k];
        mass += area[k] * std::abs(psi[k]);
      }
      EXPECT_LT(std::abs(integral), 1e-12 * mass) << basis_name(b) << " m " << m;
    }
  }
}

TEST_P(FaceBasisOnShape, LiftingWeightsStayBounded) {
  // Well-posed systems: the weights neither blow up at deep levels nor near the base corners.
  const GeodesicForest forest(GetParam(), 6);
  const FaceTransform t(forest, Basis::kLiftedBioHaar);
  for (int j = 0; j < 6; ++j) {
    for (uint32_t f = 0; f < forest.face_count(j); ++f) {
      for (double w : t.lifting_weights(j, f)) ASSERT_LT(std::abs(w), 10.0) << "level " << j;
    }
  }
}

TEST_P(FaceBasisOnShape, AuntsAreThreeDistinctOtherFaces) {
  const GeodesicForest forest(GetParam(), 3);
  const FaceTransform t(forest, Basis::kLiftedBioHaar);
  for (int j = 0; j < 3; ++j) {
    for (uint32_t f = 0; f < forest.face_count(j); ++f) {
      const auto sites = t.lifting_sites(j, f);
      const std::set<uint32_t> distinct(sites.begin(), sites.end());
      EXPECT_EQ(distinct.size(), 4u) << "level " << j << " face " << f;
      for (uint32_t s : sites) EXPECT_LT(s, forest.face_count(j));
    }
  }
}

TEST(FaceTransform, BioHaarScalingFunctionIsTheIndicatorOfItsTriangle) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 4);
  const FaceTransform t(forest, Basis::kBioHaar);
  const auto phi = cascade_scaling_function(t, 1, 13, 4);
  for (size_t f = 0; f < phi.size(); ++f) {
    EXPECT_NEAR(phi[f], (f >> 6) == 13 ? 1.0 : 0.0, 1e-14) << "face " << f;
  }
}

TEST(FaceTransform, AnalysisOfAFaceAverageGivesTheParentAverage) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 2);
  const FaceTransform t(forest, Basis::kBioHaar);
  const auto area = face_areas(forest, 2);
  FlatVector<double> c(forest.face_count(2));
  for (size_t f = 0; f < c.size(); ++f) c[f] = static_cast<double>(f % 7);
  double expected = 0, total = 0;
  for (size_t f = 0; f < 16; ++f) {  // the descendants of root 0
    expected += area[f] * c[f];
    total += area[f];
  }
  t.analyse(c, 2);
  EXPECT_NEAR(c[0], expected / total, 1e-14);
}

}  // namespace
}  // namespace spherelet
