#include "spherelet/core/geodesic_forest.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "param_names.h"

namespace spherelet {
namespace {

constexpr uint32_t kNone = VertexStencils::kNone;

class ForestOnEveryShape : public ::testing::TestWithParam<ShapeKind> {};

INSTANTIATE_TEST_SUITE_P(Shapes, ForestOnEveryShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

TEST_P(ForestOnEveryShape, CountsFollowEulerAtEveryLevel) {
  const GeodesicForest forest(GetParam(), 6);
  const int euler = forest.shape().closed() ? 2 : 1;
  for (int j = 0; j <= 6; ++j) {
    const auto v = static_cast<int64_t>(forest.vertex_count(j));
    const auto e = static_cast<int64_t>(forest.edge_count(j));
    const auto f = static_cast<int64_t>(forest.face_count(j));
    EXPECT_EQ(f, static_cast<int64_t>(forest.shape().root_count()) << (2 * j));
    EXPECT_EQ(v - e + f, euler) << "level " << j;
    if (j > 0) {
      // One new vertex per edge of the level above.
      EXPECT_EQ(v - forest.vertex_count(j - 1), forest.edge_count(j - 1));
    }
  }
  EXPECT_EQ(forest.positions().size(), forest.vertex_count(6));
}

TEST_P(ForestOnEveryShape, NewVerticesAreProjectedMidpointsOfTheirStencilEdge) {
  const GeodesicForest forest(GetParam(), 4);
  const auto p = forest.positions();
  for (const Vec3& v : p) EXPECT_NEAR(norm(v), 1.0, 1e-15);
  for (int j = 0; j < 4; ++j) {
    const VertexStencils& s = forest.stencils(j);
    ASSERT_EQ(s.first_vertex, forest.vertex_count(j));
    ASSERT_EQ(s.size(), forest.vertex_count(j + 1) - forest.vertex_count(j));
    for (size_t i = 0; i < s.size(); ++i) {
      const Vec3 expected = normalized(p[s.v1[i]] + p[s.v2[i]]);
      EXPECT_LT(norm(p[s.first_vertex + i] - expected), 1e-15);
    }
  }
}

TEST_P(ForestOnEveryShape, ChildrenKeepTheirParentVertexAndTheCentralChildTheMidpoints) {
  const GeodesicForest forest(GetParam(), 3);
  for (int j = 0; j < 3; ++j) {
    const auto coarse = forest.faces(j);
    const auto fine = forest.faces(j + 1);
    for (size_t f = 0; f < coarse.size(); ++f) {
      for (int c = 1; c <= 3; ++c) EXPECT_EQ(fine[4 * f + c][c - 1], coarse[f][c - 1]);
      for (int e = 0; e < 3; ++e) {
        // Corner e of the central child is the midpoint of the parent's edge e.
        const uint32_t m = fine[4 * f][e];
        EXPECT_GE(m, forest.vertex_count(j));
        const Vec3 mid = normalized(forest.positions()[coarse[f][(e + 1) % 3]] +
                                    forest.positions()[coarse[f][(e + 2) % 3]]);
        EXPECT_LT(norm(forest.positions()[m] - mid), 1e-15);
      }
    }
  }
}

TEST_P(ForestOnEveryShape, FacesAreCounterClockwiseFromOutside) {
  const GeodesicForest forest(GetParam(), 4);
  const auto p = forest.positions();
  for (const Triangle& t : forest.faces(4)) EXPECT_GT(triple(p[t[0]], p[t[1]], p[t[2]]), 0);
}

TEST_P(ForestOnEveryShape, EdgeNeighboursAreSymmetricDistinctAndShareTheEdge) {
  const int top = 5;
  const GeodesicForest forest(GetParam(), top);
  for (int j = 0; j <= top; ++j) {
    uint64_t boundary = 0;
    const auto faces = forest.faces(j);
    for (uint32_t f = 0; f < faces.size(); ++f) {
      std::set<uint64_t> distinct;
      for (int e = 0; e < 3; ++e) {
        const FaceEdge n = forest.across(j, f, e);
        if (!n.valid()) {
          ++boundary;
          continue;
        }
        distinct.insert(n.face);
        ASSERT_LT(n.face, faces.size());
        const FaceEdge back = forest.across(j, static_cast<uint32_t>(n.face), n.edge);
        EXPECT_EQ(back, (FaceEdge{f, static_cast<uint8_t>(e)})) << "level " << j << " face " << f;
        // Shared edges run opposite ways.
        const Triangle& a = faces[f];
        const Triangle& b = faces[n.face];
        EXPECT_EQ(a[(e + 1) % 3], b[(n.edge + 2) % 3]);
        EXPECT_EQ(a[(e + 2) % 3], b[(n.edge + 1) % 3]);
      }
      // Three distinct neighbours (fewer only across the hemisphere's boundary), never itself.
      // Three distinct neighbours, fewer only by the edges on the hemisphere's boundary.
      int missing = 0;
      for (int e = 0; e < 3; ++e) missing += !forest.across(j, f, e).valid();
      EXPECT_EQ(distinct.size(), 3u - missing);
      EXPECT_LE(missing, forest.shape().closed() ? 0 : 1);
      EXPECT_EQ(distinct.count(f), 0u);
    }
    EXPECT_EQ(boundary, forest.shape().closed() ? 0u : uint64_t{4} << j) << "level " << j;
  }
}

TEST_P(ForestOnEveryShape, StencilSitesAreCoarseVerticesAndMissingOnlyAtTheBoundary) {
  const GeodesicForest forest(GetParam(), 4);
  for (int j = 0; j < 4; ++j) {
    const VertexStencils& s = forest.stencils(j);
    for (size_t i = 0; i < s.size(); ++i) {
      for (const auto* site : {&s.v1, &s.v2, &s.f1}) EXPECT_LT((*site)[i], s.first_vertex);
      const bool on_boundary = s.f2[i] == kNone;
      if (forest.shape().closed()) {
        EXPECT_FALSE(on_boundary);
      } else {
        // On the hemisphere's boundary (the equator) both ends of the edge have z = 0.
        EXPECT_EQ(on_boundary, std::abs(forest.positions()[s.v1[i]].z) < 1e-12 &&
                                   std::abs(forest.positions()[s.v2[i]].z) < 1e-12);
      }
      for (const auto* site : {&s.f2, &s.e1, &s.e2, &s.e3, &s.e4}) {
        if ((*site)[i] != kNone) {
          EXPECT_LT((*site)[i], s.first_vertex);
        } else {
          EXPECT_FALSE(forest.shape().closed());
        }
      }
    }
  }
}

TEST(GeodesicForest, IcosahedronButterflyStencilsHaveEightDistinctSites) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 4);
  for (int j = 0; j < 4; ++j) {
    const VertexStencils& s = forest.stencils(j);
    for (size_t i = 0; i < s.size(); ++i) {
      const std::set<uint32_t> sites = {s.v1[i], s.v2[i], s.f1[i], s.f2[i],
                                        s.e1[i], s.e2[i], s.e3[i], s.e4[i]};
      EXPECT_EQ(sites.size(), 8u);
    }
  }
}

TEST(GeodesicForest, NewVerticesStayCloseToTheirStencilInMemory) {
  // The sweep order keeps a new vertex's coarse neighbours nearby: the median index distance
  // from a level-8 vertex to its edge's ends is small compared with the level's size.
  const GeodesicForest forest(ShapeKind::kIcosahedron, 8);
  const VertexStencils& s = forest.stencils(7);
  std::vector<uint32_t> distance;
  for (size_t i = 0; i < s.size(); ++i) {
    const uint32_t m = s.first_vertex + static_cast<uint32_t>(i);
    distance.push_back(m - std::min(s.v1[i], s.v2[i]));
  }
  std::nth_element(distance.begin(), distance.begin() + distance.size() / 2, distance.end());
  EXPECT_LT(distance[distance.size() / 2], s.size());
  EXPECT_GT(distance[distance.size() / 2], 0u);
}

// The lower-numbered face of the two sharing an edge owns its midpoint, and the midpoints are
// numbered by owner, then by the owner's edge (so a parallel subdivision numbers them as a
// sequential sweep would).
TEST_P(ForestOnEveryShape, NewVerticesAreNumberedByOwningFaceThenEdge) {
  const GeodesicForest forest(GetParam(), 4);
  for (int j = 0; j < 4; ++j) {
    const VertexStencils& s = forest.stencils(j);
    ASSERT_EQ(s.first_vertex, forest.vertex_count(j));
    ASSERT_EQ(s.size(), forest.vertex_count(j + 1) - forest.vertex_count(j));
    for (size_t i = 0; i < s.size(); ++i) {
      const uint32_t f = s.origin[i] >> 2;
      const int e = static_cast<int>(s.origin[i] & 3);
      if (i > 0) {
        ASSERT_LT(s.origin[i - 1], s.origin[i]) << j << " " << i;
      }
      const FaceEdge across = forest.across(j, f, e);
      EXPECT_TRUE(!across.valid() || across.face > f) << j << " " << i;
      // The central child of the owner has the midpoint of edge e as its corner e.
      EXPECT_EQ(forest.faces(j + 1)[4 * size_t{f}][e], s.first_vertex + i);
    }
  }
}

TEST(GeodesicForest, RejectsLevelsOutOfRange) {
  EXPECT_THROW(GeodesicForest(ShapeKind::kIcosahedron, -1), std::invalid_argument);
  EXPECT_THROW(GeodesicForest(ShapeKind::kIcosahedron, GeodesicForest::kMaxLevel + 1),
               std::invalid_argument);
}

TEST(GeodesicForest, LevelZeroIsTheBaseShape) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 0);
  EXPECT_EQ(forest.vertex_count(0), 6u);
  EXPECT_EQ(forest.face_count(0), 8u);
  EXPECT_EQ(forest.edge_count(0), 12u);
  // A forest with no level below the roots still answers neighbour queries from the shape.
  for (uint32_t f = 0; f < 8; ++f) {
    for (int e = 0; e < 3; ++e) EXPECT_EQ(forest.across(0, f, e), forest.shape().across[f][e]);
  }
}

TEST(GeodesicForest, EveryLevelAgreesWithTheBaseShapeAtItsRoots) {
  for (int level : {1, 2}) {
    const GeodesicForest forest(ShapeKind::kIcosahedron, level);
    for (uint32_t f = 0; f < 20; ++f) {
      for (int e = 0; e < 3; ++e) EXPECT_EQ(forest.across(0, f, e), forest.shape().across[f][e]);
    }
  }
}

}  // namespace
}  // namespace spherelet
