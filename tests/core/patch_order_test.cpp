#include "spherelet/core/patch_order.h"

#include <gtest/gtest.h>

#include <bit>
#include <vector>

#include "param_names.h"
#include "spherelet/core/patch_layout.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {
namespace {

bool same_bits(const Vec3& a, const Vec3& b) {
  return std::bit_cast<uint64_t>(a.x) == std::bit_cast<uint64_t>(b.x) &&
         std::bit_cast<uint64_t>(a.y) == std::bit_cast<uint64_t>(b.y) &&
         std::bit_cast<uint64_t>(a.z) == std::bit_cast<uint64_t>(b.z);
}

TEST(PatchOrder, PatchLevelsAreThoseOfPatchLayout) {
  for (int level = 1; level <= 7; ++level) {
    const GeodesicForest forest(ShapeKind::kOctahedron, level);
    for (int band = 1; band <= 4; ++band) {
      const PatchLayout layout(forest, band);
      EXPECT_EQ(patch_levels_for(level, band), layout.patch_levels()) << level << " " << band;
      for (int a = 0; a <= level; ++a) {
        EXPECT_EQ(band_end_for(level, band, a), layout.is_patch_level(a) ? layout.band_end(a) : -1);
      }
    }
  }
}

TEST(PatchOrder, PatchLevelsAreEmptyForBadBandOrLevel) {
  EXPECT_TRUE(patch_levels_for(10, 0).empty());
  EXPECT_TRUE(patch_levels_for(0, 3).empty());
  EXPECT_TRUE(patch_levels_for(30, 3).empty());
  EXPECT_EQ(band_end_for(10, 3, 2), -1);
  EXPECT_EQ(band_end_for(10, 0, 0), -1);
}

class PatchOrderShapes : public ::testing::TestWithParam<ShapeKind> {};

// Every patch of every patch level: the same vertices as the dense layout, in the same order,
// compared by the bits of their positions (a midpoint is the same sum wherever it is computed).
TEST_P(PatchOrderShapes, EdgesAreThePatchVerticesOfTheDenseLayout) {
  const int level = 5;
  const GeodesicForest forest(GetParam(), level);
  const auto pos = forest.positions();
  IdGeometryCache geometry(forest.shape());
  for (int band : {1, 2, 3}) {
    const PatchLayout layout(forest, band);
    size_t total = 0;
    for (int a : layout.patch_levels()) {
      for (uint64_t f = 0; f < forest.face_count(a); ++f) {
        const TriangleId t = TriangleId::from_index(a, f);
        const std::vector<uint32_t> dense = layout.patch_vertices(t);
        const std::vector<IdEdge> edges = patch_edges(geometry, t, layout.band_end(a));
        ASSERT_EQ(edges.size(), dense.size()) << t.to_string();
        for (size_t i = 0; i < dense.size(); ++i) {
          const auto c = geometry.corners(edges[i].id);
          const Vec3 m = midpoints(c)[edges[i].edge];
          ASSERT_TRUE(same_bits(m, pos[dense[i]])) << t.to_string() << " #" << i;
        }
        total += edges.size();
      }
    }
    // Together the patches carry every gamma once.
    EXPECT_EQ(total, forest.vertex_count(level) - forest.vertex_count(0));
  }
}

TEST_P(PatchOrderShapes, ShapeOverloadMatchesTheCachedOne) {
  const BaseShape& shape = base_shape(GetParam());
  IdGeometryCache geometry(shape);
  const TriangleId t = TriangleId::from_index(1, 2);
  const std::vector<IdEdge> a = patch_edges(shape, t, 4);
  const std::vector<IdEdge> b = patch_edges(geometry, t, 4);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].edge, b[i].edge);
  }
}

INSTANTIATE_TEST_SUITE_P(AllShapes, PatchOrderShapes,
                         ::testing::Values(ShapeKind::kTetrahedron, ShapeKind::kOctahedron,
                                           ShapeKind::kIcosahedron, ShapeKind::kHemisphere),
                         testing_names::shape_param_name);

}  // namespace
}  // namespace spherelet
