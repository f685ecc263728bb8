#include "spherelet/core/patch_layout.h"

#include <gtest/gtest.h>

#include <vector>

#include "param_names.h"
#include "spherelet/core/coefficient_codec.h"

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

}  // namespace
}  // namespace spherelet
