#include "spherelet/core/base_shape.h"

#include <gtest/gtest.h>

namespace spherelet {
namespace {

TEST(BaseShape, RootCountsAreThoseOfThePaper) {
  EXPECT_EQ(base_shape(ShapeKind::kTetrahedron).root_count(), 4u);
  EXPECT_EQ(base_shape(ShapeKind::kOctahedron).root_count(), 8u);
  EXPECT_EQ(base_shape(ShapeKind::kIcosahedron).root_count(), 20u);
  EXPECT_EQ(base_shape(ShapeKind::kHemisphere).root_count(), 4u);
}

TEST(BaseShape, VerticesAreUnitAndFacesCounterClockwise) {
  for (ShapeKind kind : all_shapes()) {
    const BaseShape& s = base_shape(kind);
    for (const Vec3& v : s.vertices) EXPECT_NEAR(norm(v), 1.0, 1e-15);
    for (const Triangle& t : s.faces) {
      EXPECT_GT(triple(s.vertices[t[0]], s.vertices[t[1]], s.vertices[t[2]]), 0);
    }
  }
}

TEST(BaseShape, NeighboursAreSymmetric) {
  for (ShapeKind kind : all_shapes()) {
    const BaseShape& s = base_shape(kind);
    int missing = 0;
    for (uint64_t f = 0; f < s.root_count(); ++f) {
      for (int e = 0; e < 3; ++e) {
        const FaceEdge n = s.across[f][e];
        if (!n.valid()) {
          ++missing;
          continue;
        }
        EXPECT_EQ(s.across[n.face][n.edge], (FaceEdge{f, static_cast<uint8_t>(e)}));
      }
    }
    EXPECT_EQ(missing, s.closed() ? 0 : 4) << shape_name(kind);
  }
}

TEST(BaseShape, HemisphereIsTheNorthernOctahedron) {
  const BaseShape& h = base_shape(ShapeKind::kHemisphere);
  const BaseShape& o = base_shape(ShapeKind::kOctahedron);
  for (size_t f = 0; f < 4; ++f) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(h.vertices[h.faces[f][k]], o.vertices[o.faces[f][k]]);
      EXPECT_GE(h.vertices[h.faces[f][k]].z, 0);
    }
  }
}

TEST(BaseShape, IcosahedronHasVerticesAtThePoles) {
  const BaseShape& s = base_shape(ShapeKind::kIcosahedron);
  EXPECT_EQ(s.vertices.front(), (Vec3{0, 0, 1}));
  EXPECT_EQ(s.vertices.back(), (Vec3{0, 0, -1}));
}

TEST(BaseShape, NamesRoundTripAndUnknownNamesAreRefused) {
  for (ShapeKind kind : all_shapes()) EXPECT_EQ(parse_shape(shape_name(kind)), kind);
  EXPECT_FALSE(parse_shape(""));
  EXPECT_FALSE(parse_shape("Icosahedron"));
  EXPECT_FALSE(parse_shape("cube"));
}

TEST(BaseShape, TotalAreaIsThatOfTheSphereOrHemisphere) {
  EXPECT_DOUBLE_EQ(base_shape(ShapeKind::kIcosahedron).total_area(), 4 * M_PI);
  EXPECT_DOUBLE_EQ(base_shape(ShapeKind::kHemisphere).total_area(), 2 * M_PI);
}

}  // namespace
}  // namespace spherelet
