#include "spherelet/core/sparse_forest.h"

#include <gtest/gtest.h>

#include "sparse_fixtures.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/point_location.h"

namespace spherelet {
namespace {

using namespace testing_sparse;

class SparseForestOnShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, SparseForestOnShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

TEST_P(SparseForestOnShape, CornersAreBitIdenticalToTheDenseForestsFaces) {
  const int level = 4;
  const GeodesicForest dense(GetParam(), level);
  SparseForest sparse(GetParam(), Restriction::kTwoNeighbourhood);
  refine_randomly(sparse, level, 300, 1);
  const auto pos = dense.positions();
  for (uint32_t t = 0; t < sparse.triangle_count(); ++t) {
    const TriangleId id = sparse.id(t);
    const Triangle& f = dense.faces(id.level())[id.index()];
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(bits(sparse.position(sparse.corners(t)[k])), bits(pos[f[k]])) << id.to_string();
    }
    const auto procedural = sparse.corner_positions(id);
    EXPECT_EQ(bits(procedural[1]), bits(pos[f[1]]));
  }
}

TEST_P(SparseForestOnShape, VertexOriginsAreTheDenseOwnersOfTheirEdges) {
  const int level = 3;
  const GeodesicForest dense(GetParam(), level);
  SparseForest sparse(GetParam(), Restriction::kNone);
  refine_completely(sparse, level);
  ASSERT_EQ(sparse.vertex_count(), dense.vertex_count(level));
  const auto index = dense_vertex_index(dense);
  for (int j = 0; j < level; ++j) {
    const VertexStencils& s = dense.stencils(j);
    for (size_t i = 0; i < s.size(); ++i) {
      const auto v = sparse.find_vertex(dense.positions()[s.first_vertex + i]);
      ASSERT_TRUE(v.has_value());
      EXPECT_EQ(sparse.vertex_level(*v), j + 1);
      const IdEdge o = sparse.origin(*v);
      EXPECT_EQ(o.id.index(), s.origin[i] >> 2);
      EXPECT_EQ(static_cast<uint32_t>(o.edge), s.origin[i] & 3);
    }
  }
  EXPECT_FALSE(sparse.find_vertex({0.6, 0.8, 0}).has_value());
}

// The invariant of section 4.1, checked with the ids' own neighbour walk.
void expect_restricted(const SparseForest& forest) {
  const BaseShape& shape = forest.shape();
  for (uint32_t t = 0; t < forest.triangle_count(); ++t) {
    if (!forest.subdivided(t)) continue;
    const TriangleId id = forest.id(t);
    std::vector<TriangleId> need;
    if (forest.restriction() == Restriction::kNeighbours) {
      for (TriangleId a : face_aunts(shape, id)) need.push_back(a);
    }
    for (int e = 0; e < 3 && forest.restriction() == Restriction::kTwoNeighbourhood; ++e) {
      const auto n = edge_neighbour(shape, id, e);
      if (!n) continue;
      need.push_back(n->id);
      for (int k = 0; k < 3; ++k) {
        if (const auto nn = edge_neighbour(shape, n->id, k)) need.push_back(nn->id);
      }
    }
    for (TriangleId f : need) {
      EXPECT_TRUE(forest.contains(f))
          << id.to_string() << " is subdivided without " << f.to_string();
    }
  }
}

TEST_P(SparseForestOnShape, RestrictionRulesHoldAfterRandomRefinements) {
  for (Restriction rule : {Restriction::kNeighbours, Restriction::kTwoNeighbourhood}) {
    SparseForest forest(GetParam(), rule);
    refine_randomly(forest, 9, 400, 7);
    EXPECT_GE(forest.level(), 7);
    expect_restricted(forest);
  }
}

TEST_P(SparseForestOnShape, TheRulesRefineNeighboursButNoRestrictionRefinesOnlyAncestors) {
  const TriangleId deep = TriangleId::parse("00-3102031").value();
  SparseForest none(GetParam(), Restriction::kNone);
  ASSERT_TRUE(none.insert(deep));
  EXPECT_EQ(none.subdivided_count(), 7u);
  SparseForest two(GetParam(), Restriction::kTwoNeighbourhood);
  ASSERT_TRUE(two.insert(deep));
  EXPECT_GT(two.subdivided_count(), 7u);
  expect_restricted(two);
}

// ---------------------------------------------------------------------------------------------
// PooledGeometryCache

TEST(SparseForest, MemoryFollowsTheTrianglesPresentNotTheLevel) {
  // One path to level 22 under Butterfly's rule: a few dozen triangles per level, where the dense
  // forest would need 4 * 4^22.
  SparseForest forest(ShapeKind::kIcosahedron, Restriction::kTwoNeighbourhood);
  const TriangleId deep = TriangleId::parse("13-0123012301230123012301").value();
  ASSERT_TRUE(forest.insert(deep));
  EXPECT_EQ(forest.level(), 22);
  EXPECT_LT(forest.triangle_count(), 22u * 200);
  EXPECT_LT(forest.memory_bytes(), 100 * size_t{forest.triangle_count() + forest.vertex_count()});
  expect_restricted(forest);
}

TEST(SparseForest, RefusesTrianglesThatAreNotPresentOrNotInTheShape) {
  SparseForest forest(ShapeKind::kTetrahedron, Restriction::kNone);
  const uint32_t before = forest.triangle_count();
  EXPECT_FALSE(forest.refine(TriangleId()));
  EXPECT_FALSE(forest.refine(TriangleId::root(5)));                   // the tetrahedron has 4
  EXPECT_FALSE(forest.refine(TriangleId::parse("01-0312").value()));  // not present yet
  EXPECT_FALSE(forest.insert(TriangleId::root(7)));
  EXPECT_FALSE(forest.insert(TriangleId::from_raw(uint64_t{1} << 57)));  // no sentinel
  EXPECT_EQ(forest.triangle_count(), before);
  const TriangleId deepest = TriangleId::from_index(TriangleId::kMaxLevel, 77);
  ASSERT_TRUE(forest.insert(deepest));
  EXPECT_FALSE(forest.refine(deepest));  // nothing below level 29
  EXPECT_TRUE(forest.refine(TriangleId::root(2)));
}

}  // namespace
}  // namespace spherelet
