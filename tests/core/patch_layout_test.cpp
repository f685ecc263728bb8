#include "spherelet/core/patch_layout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "param_names.h"
#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {
namespace {

TEST(PatchLayout, BandsAlignOnTheFinestLevel) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 7);
  const PatchLayout layout(forest, 3);
  EXPECT_EQ(layout.patch_levels(), (std::vector<int>{0, 1, 4}));
  EXPECT_EQ(layout.band_end(0), 1);
  EXPECT_EQ(layout.band_end(1), 4);
  EXPECT_EQ(layout.band_end(4), 7);
  EXPECT_FALSE(layout.is_patch_level(2));
  EXPECT_EQ(layout.patch_level_of(1), 0);
  EXPECT_EQ(layout.patch_level_of(2), 1);
  EXPECT_EQ(layout.patch_level_of(5), 4);
  EXPECT_EQ(layout.patch_level_of(7), 4);
}

TEST(PatchLayout, RefusesBandZero) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 2);
  EXPECT_THROW(PatchLayout(forest, 0), std::invalid_argument);
}

class PatchLayoutShapes : public ::testing::TestWithParam<ShapeKind> {};

// Every vertex new at some level belongs to exactly one patch, and only its own band's.
TEST_P(PatchLayoutShapes, PatchesPartitionTheWaveletCoefficients) {
  const GeodesicForest forest(GetParam(), 5);
  const PatchLayout layout(forest, 2);
  std::vector<int> hits(forest.vertex_count(5), 0);
  for (int a : layout.patch_levels()) {
    const uint64_t faces = forest.face_count(a);
    for (uint64_t f = 0; f < faces; ++f) {
      for (uint32_t v : layout.patch_vertices(TriangleId::from_index(a, f))) {
        ASSERT_LT(v, hits.size());
        EXPECT_GE(v, forest.vertex_count(a));
        EXPECT_LT(v, forest.vertex_count(layout.band_end(a)));
        ++hits[v];
      }
    }
  }
  for (uint32_t v = 0; v < forest.vertex_count(0); ++v) EXPECT_EQ(hits[v], 0);
  for (uint32_t v = forest.vertex_count(0); v < hits.size(); ++v) ASSERT_EQ(hits[v], 1) << v;
}

TEST_P(PatchLayoutShapes, PatchVerticesAreInTheirTriangle) {
  const GeodesicForest forest(GetParam(), 4);
  const PatchLayout layout(forest, 2);
  const auto pos = forest.positions();
  const auto faces = forest.faces(2);
  for (uint64_t f = 0; f < faces.size(); ++f) {
    const Vec3 &a = pos[faces[f][0]], &b = pos[faces[f][1]], &c = pos[faces[f][2]];
    for (uint32_t v : layout.patch_vertices(TriangleId::from_index(2, f))) {
      // Inside or on the boundary of the flat triangle's cone (a small tolerance for edges).
      const Vec3& p = pos[v];
      EXPECT_GE(triple(a, b, p), -1e-12);
      EXPECT_GE(triple(b, c, p), -1e-12);
      EXPECT_GE(triple(c, a, p), -1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllShapes, PatchLayoutShapes,
                         ::testing::Values(ShapeKind::kTetrahedron, ShapeKind::kOctahedron,
                                           ShapeKind::kIcosahedron, ShapeKind::kHemisphere),
                         testing_names::shape_param_name);

TEST(ApplyPatch, WritesDequantizedGammasIntoTheirSlots) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 3);
  const PatchLayout layout(forest, 3);
  const TriangleId t = TriangleId::from_index(0, 5);
  const std::vector<uint32_t> v = layout.patch_vertices(t);
  std::vector<int64_t> q(v.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = static_cast<int64_t>(i % 5) - 2;
  std::vector<uint8_t> bytes;
  encode_coefficients(q, bytes);
  std::vector<double> c(forest.vertex_count(3), 99.0);
  std::string error;
  ASSERT_TRUE(apply_patch(layout, t, bytes, v.size(), 0.5, c, &error)) << error;
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(c[v[i]], 0.5 * static_cast<double>(q[i]));
}

TEST(ApplyPatch, FailsWithWrongCountAndLeavesTheArray) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 3);
  const PatchLayout layout(forest, 3);
  const TriangleId t = TriangleId::from_index(0, 5);
  std::vector<double> c(forest.vertex_count(3), 99.0);
  std::string error;
  EXPECT_FALSE(apply_patch(layout, t, {}, 3, 1.0, c, &error));
  EXPECT_FALSE(error.empty());
  for (double x : c) EXPECT_EQ(x, 99.0);
}

// The reach the closure must cover, measured: the most steps across edges of level a from a
// patch triangle T to a triangle of level a holding a finest vertex where one of T's wavelets
// is not zero. Each owner's wavelets get gammas in [1, 2) and nothing else: the synthesis is
// exactly 0 outside their supports and (for these values) not 0 inside.
int measured_reach(Basis basis, ShapeKind shape, int finest, int band, int a) {
  const GeodesicForest forest(shape, finest);
  const auto transform = make_transform(forest, basis, LiftingIntegrals::kLocal);
  const PatchLayout layout(forest, band);
  EXPECT_TRUE(layout.is_patch_level(a));
  const auto faces = forest.faces(finest);
  const int shift = 2 * (finest - a);
  int worst = 0;
  for (uint32_t owner = 0; owner < forest.face_count(a); ++owner) {
    FlatVector<double> c(forest.vertex_count(finest), 0.0);
    double g = 1;
    for (uint32_t v : layout.patch_vertices(TriangleId::from_index(a, owner))) {
      c[v] = g;
      g = 1 + std::fmod(g * 1.618034, 1.0);
    }
    transform->synthesise(c, 0, finest);
    std::set<uint32_t> touched;
    for (size_t f = 0; f < faces.size(); ++f) {
      for (uint32_t v : faces[f]) {
        if (c[v] != 0) touched.insert(static_cast<uint32_t>(f >> shift));
      }
    }
    // Breadth first across edges of level a from the owner.
    std::map<uint64_t, int> steps = {{owner, 0}};
    std::vector<uint64_t> ring = {owner}, next;
    for (int d = 1; !ring.empty(); ++d) {
      next.clear();
      for (uint64_t t : ring) {
        for (int e = 0; e < 3; ++e) {
          const FaceEdge nb = forest.across(a, static_cast<uint32_t>(t), e);
          if (nb.face == FaceEdge::kNoFace || steps.contains(nb.face)) continue;
          steps[nb.face] = d;
          next.push_back(nb.face);
        }
      }
      ring.swap(next);
    }
    for (uint32_t t : touched) worst = std::max(worst, steps.at(t));
  }
  return worst;
}

// The closure walks exactly as far as the wavelets reach, on every shape: far enough for the
// promise, and not a ring further. Measured in one configuration: the patches of level 2 with
// band 2 on a forest of level 6 (the band (2, 4] and two levels below it).
class ClosureReach : public ::testing::TestWithParam<testing_names::BasisOnShape> {};

TEST_P(ClosureReach, IsTheWaveletsReach) {
  const auto [basis, shape] = GetParam();
  EXPECT_EQ(measured_reach(basis, shape, 6, 2, 2), closure_rings(basis, shape));
}

INSTANTIATE_TEST_SUITE_P(
    Bases, ClosureReach,
    ::testing::Combine(::testing::Values(Basis::kLazy, Basis::kLinear, Basis::kLiftedLinear,
                                         Basis::kQuadratic, Basis::kLiftedQuadratic,
                                         Basis::kButterfly, Basis::kLiftedButterfly),
                       ::testing::Values(ShapeKind::kTetrahedron, ShapeKind::kOctahedron,
                                         ShapeKind::kIcosahedron, ShapeKind::kHemisphere)),
    testing_names::basis_on_shape_name);

}  // namespace
}  // namespace spherelet
