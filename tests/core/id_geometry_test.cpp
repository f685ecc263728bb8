#include "spherelet/core/id_geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <thread>
#include <vector>

#include "sparse_fixtures.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/quadrature.h"

namespace spherelet {
namespace {

using namespace testing_sparse;

class IdGeometryOnShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, IdGeometryOnShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

// Random ids of `shape` at levels 0 to 12.
std::vector<TriangleId> random_ids(const BaseShape& shape, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<TriangleId> ids;
  for (int i = 0; i < n; ++i) {
    TriangleId t = TriangleId::root(static_cast<uint32_t>(rng() % shape.root_count()));
    const int level = static_cast<int>(rng() % 13);
    for (int j = 0; j < level; ++j) t = t.child(static_cast<int>(rng() % 4));
    ids.push_back(t);
  }
  return ids;
}

void expect_fresh_geometry(IdGeometryCache& lent, const BaseShape& shape,
                           const std::vector<TriangleId>& ids) {
  IdGeometryCache fresh(shape);
  for (TriangleId t : ids) {
    const auto a = lent.corners(t);
    const auto b = fresh.corners(t);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(bits(a[k]), bits(b[k])) << t.to_string();
      const auto x = lent.across(t, k);
      const auto y = fresh.across(t, k);
      ASSERT_EQ(x.has_value(), y.has_value()) << t.to_string();
      if (x) {
        ASSERT_EQ(x->id, y->id) << t.to_string();
        ASSERT_EQ(x->edge, y->edge) << t.to_string();
      }
    }
  }
}

TEST(PooledGeometryCache, AReturnedCacheIsLentAgain) {
  const BaseShape& shape = base_shape(ShapeKind::kIcosahedron);
  const IdGeometryCache* first = nullptr;
  {
    const PooledGeometryCache a(shape);
    first = &*a;
  }
  const PooledGeometryCache b(shape);
  EXPECT_EQ(&*b, first);
}

TEST(PooledGeometryCache, CachesLentAtOnceAreDistinctAndShapesDoNotShare) {
  const BaseShape& ico = base_shape(ShapeKind::kIcosahedron);
  const BaseShape& tet = base_shape(ShapeKind::kTetrahedron);
  {
    const PooledGeometryCache a(ico);  // an icosahedron cache now waits in the pool
  }
  const PooledGeometryCache t(tet);
  const PooledGeometryCache a(ico);
  const PooledGeometryCache b(ico);
  EXPECT_NE(&*a, &*b);
  EXPECT_NE(&*t, &*a);
  EXPECT_NE(&*t, &*b);
}

TEST(PooledGeometryCache, KeepsAtMostItsLimitPerShape) {
  const BaseShape& shape = base_shape(ShapeKind::kOctahedron);
  {
    std::vector<std::unique_ptr<PooledGeometryCache>> held;
    for (size_t i = 0; i < PooledGeometryCache::kKept + 5; ++i) {
      held.push_back(std::make_unique<PooledGeometryCache>(shape));
    }
    EXPECT_EQ(PooledGeometryCache::kept(shape), 0u);
  }
  EXPECT_EQ(PooledGeometryCache::kept(shape), PooledGeometryCache::kKept);
}

TEST_P(IdGeometryOnShape, ALentCacheFilledByEarlierWalksGivesAFreshCachesGeometry) {
  const BaseShape& shape = base_shape(GetParam());
  {
    const PooledGeometryCache earlier(shape);
    for (TriangleId t : random_ids(shape, 3000, 1)) earlier->corners(t);
  }
  const PooledGeometryCache lent(shape);
  expect_fresh_geometry(*lent, shape, random_ids(shape, 3000, 2));
}

TEST(PooledGeometryCache, ThreadsBorrowingAtOnceEachGetCorrectGeometry) {
  const BaseShape& shape = base_shape(ShapeKind::kHemisphere);
  std::vector<std::thread> threads;
  for (unsigned w = 0; w < 4; ++w) {
    threads.emplace_back([&shape, w] {
      for (unsigned round = 0; round < 20; ++round) {
        const PooledGeometryCache lent(shape);
        expect_fresh_geometry(*lent, shape, random_ids(shape, 50, 100 * w + round));
      }
    });
  }
  for (auto& t : threads) t.join();
}

// Around every vertex of level 3, the ring holds the faces of that level that have the vertex as
// a corner (counted from the dense forest's face table), each once, v's own face first; and the
// local rule's integral is a third of their areas (the dense forest's vertex_areas, to rounding;
// ring_vertex_areas to the bit).
TEST_P(IdGeometryOnShape, CornerRingsAreTheFacesAroundAVertexAndTheirIntegralIsTheDenseOne) {
  const int level = 3;
  const GeodesicForest dense(GetParam(), level);
  const auto faces = dense.faces(level);
  const FlatVector<double> areas = vertex_areas(dense, level);
  const FlatVector<double> rings = ring_vertex_areas(dense, level);
  std::vector<int> valence(dense.vertex_count(level), 0);
  for (const Triangle& f : faces) {
    for (uint32_t v : f) ++valence[v];
  }
  IdGeometryCache geometry(dense.shape());
  std::vector<bool> seen(dense.vertex_count(level), false);
  for (uint32_t f = 0; f < faces.size(); ++f) {
    for (int slot = 0; slot < 3; ++slot) {
      const uint32_t v = faces[f][slot];
      if (seen[v]) continue;
      seen[v] = true;
      const Corner c{TriangleId::from_index(level, f), slot};
      const CornerRing ring = corner_ring(geometry, c);
      ASSERT_EQ(ring.count, valence[v]) << c.face.to_string();
      EXPECT_EQ(ring.corner[0].face, c.face);
      std::vector<TriangleId> distinct;
      for (int k = 0; k < ring.count; ++k) {
        const Corner& r = ring.corner[k];
        EXPECT_EQ(faces[r.face.index()][r.slot], v) << "ring face " << r.face.to_string();
        EXPECT_EQ(std::count(distinct.begin(), distinct.end(), r.face), 0);
        distinct.push_back(r.face);
      }
      const double integral = local_integral(geometry, c);
      EXPECT_NEAR(integral, areas[v], 1e-14 * areas[v]);
      EXPECT_EQ(integral, rings[v]);
    }
  }
}

}  // namespace
}  // namespace spherelet
