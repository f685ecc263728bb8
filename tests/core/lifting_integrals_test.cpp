#include "spherelet/core/lifting_integrals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "param_names.h"
#include "spherelet/core/cascade.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {
namespace {

TEST(RefinedRule, EachPredictorHasItsDepthAndTheFloorIsLevelSix) {
  EXPECT_EQ(refined_rule(Predictor::kLinear).depth, 0);
  EXPECT_EQ(refined_rule(Predictor::kButterfly).depth, 1);
  EXPECT_EQ(refined_rule(Predictor::kQuadratic).depth, 3);
  EXPECT_THROW(refined_rule(Predictor::kLazy), std::invalid_argument);
  const RefinedRule& q = refined_rule(Predictor::kQuadratic);
  EXPECT_EQ(q.floor, 6);
  EXPECT_EQ(refined_start(q, 0), 6);
  EXPECT_EQ(refined_start(q, 3), 6);
  EXPECT_EQ(refined_start(q, 4), 7);
  EXPECT_EQ(refined_start(refined_rule(Predictor::kLinear), 9), 9);
}

// Richardson's steps remove errors that shrink by their ratios per level exactly: J_n = I + a
// 4^-n + b 8^-n gives I back from three starts; one step leaves the 8^-n term, reduced.
TEST(RefinedRule, ExtrapolationRemovesErrorsShrinkingByItsRatios) {
  const RefinedRule& q = refined_rule(Predictor::kQuadratic);
  const double exact = 0.37, a = 0.2, b = -0.05;
  const auto j = [&](int n) { return exact + a * std::pow(4.0, -n) + b * std::pow(8.0, -n); };
  const int level = 4, start = 7;
  EXPECT_NEAR(refined_estimate(q, level, start, {j(7), j(6), j(5)}), exact, 1e-15);
  const RefinedRule& butterfly = refined_rule(Predictor::kButterfly);
  const double one = refined_estimate(butterfly, level, 5, {j(5), j(4), 0.0});
  EXPECT_LT(std::abs(one - exact), 0.5 * std::abs(j(5) - exact));
  EXPECT_GT(std::abs(one - exact), 1e-9);
  // Linear's depth 0 above the floor: the one-point rule itself.
  EXPECT_EQ(refined_estimate(refined_rule(Predictor::kLinear), 8, 8, {0.25, 1.0, 1.0}), 0.25);
}

class RefinedOnShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, RefinedOnShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

// A corner of every vertex of level j.
std::vector<Corner> corners_of(const GeodesicForest& f, int j) {
  std::vector<Corner> out(f.vertex_count(j));
  const auto faces = f.faces(j);
  for (size_t k = 0; k < faces.size(); ++k) {
    for (int s = 0; s < 3; ++s) out[faces[k][s]] = {TriangleId::from_index(j, k), s};
  }
  return out;
}

TEST_P(RefinedOnShape, IndexedOnePointIsVertexAreasToTheBit) {
  const GeodesicForest forest(GetParam(), 4);
  IdGeometryCache geometry(forest.shape());
  for (int j : {0, 2, 4}) {
    const FlatVector<double> want = vertex_areas(forest, j);
    const std::vector<Corner> corner = corners_of(forest, j);
    for (size_t v = 0; v < want.size(); ++v) {
      ASSERT_EQ(indexed_one_point(geometry, corner[v]), want[v]) << "level " << j << " " << v;
    }
  }
}

// The coarse levels start at the floor: I_{2,v} is the Richardson steps on the integrals of
// phi_{2,v} by the one-point rules of levels 6, 5 and 4 (cascade.h's coarsening, which sums in
// another order, so to rounding).
TEST_P(RefinedOnShape, CoarseLevelsFoldFromTheFloorLevel) {
  const GeodesicForest f6(GetParam(), 6), f5(GetParam(), 5), f4(GetParam(), 4);
  for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly}) {
    const VertexTransform t6(f6, b), t5(f5, b), t4(f4, b);
    const auto j6 = scaling_integrals(t6, 6), j5 = scaling_integrals(t5, 5),
               j4 = scaling_integrals(t4, 4);
    const RefinedRule& rule = refined_rule(predictor(b));
    RefinedIntegrals ids(f6.shape(), predictor(b));
    const std::vector<Corner> corner = corners_of(f6, 2);
    for (size_t v = 0; v < corner.size(); ++v) {
      const double want = refined_estimate(rule, 2, 6, {j6[2][v], j5[2][v], j4[2][v]});
      ASSERT_NEAR(ids.at(corner[v]), want, 1e-14 * std::abs(want)) << basis_name(b) << " " << v;
    }
  }
}

// The two engines are one rule: the dense one (over a deeper temporary forest, or over the
// forest itself, a virtual level and ids: temporary_vertices = 0) gives the id engine's bits for
// every vertex of every level.
class RefinedEngines : public ::testing::TestWithParam<std::tuple<Basis, ShapeKind>> {};
INSTANTIATE_TEST_SUITE_P(Lifted, RefinedEngines,
                         ::testing::Combine(::testing::Values(Basis::kLinear, Basis::kQuadratic,
                                                              Basis::kButterfly),
                                            ::testing::ValuesIn(all_shapes())),
                         testing_names::basis_on_shape_name);

void expect_dense_is_ids(const GeodesicForest& forest, Basis basis, uint64_t temporary,
                         RefinedIntegrals& ids) {
  const VertexTransform t(forest, basis);
  int levels = 0;
  refined_integrals(
      forest, predictor(basis), t.predictions(),
      [&](int j, std::span<const double> dense) {
        ++levels;
        ASSERT_EQ(dense.size(), forest.vertex_count(j));
        const std::vector<Corner> corner = corners_of(forest, j);
        for (size_t v = 0; v < dense.size(); ++v) {
          ASSERT_EQ(dense[v], ids.at(corner[v])) << "level " << j << " vertex " << v;
          // Quadratic's integrals may be negative (docs/core.md): its weights near the coordinate
          // planes are far from the regular ones.
          if (basis != Basis::kQuadratic) {
            ASSERT_GT(dense[v], 0);
          }
        }
      },
      temporary);
  EXPECT_EQ(levels, forest.level() + 1);
}

TEST_P(RefinedEngines, DenseEngineGivesTheIdEnginesBits) {
  const auto [basis, shape] = GetParam();
  RefinedIntegrals ids(base_shape(shape), predictor(basis));
  // Levels past the floor's reach (Linear 7, Butterfly 6, Quadratic 4), on ids and on a deeper
  // temporary forest; then without it, the forest's arrays, the virtual level and ids beyond.
  if (basis == Basis::kQuadratic) {
    expect_dense_is_ids(GeodesicForest(shape, 4), basis, kRefinedTemporaryVertices, ids);
    expect_dense_is_ids(GeodesicForest(shape, 3), basis, 0, ids);  // start 4 virtual, 5.. ids
    return;
  }
  expect_dense_is_ids(GeodesicForest(shape, basis == Basis::kLinear ? 7 : 6), basis,
                      kRefinedTemporaryVertices, ids);
  expect_dense_is_ids(GeodesicForest(shape, 5), basis, 0, ids);  // start 6 on the virtual level
  expect_dense_is_ids(GeodesicForest(shape, 3), basis, 0, ids);  // starts 5 and 6 on ids
}

// Memoisation in caches of fixed size: a cache too small to hold anything for long gives the
// same bits, and an answer does not depend on what was asked before.
TEST(RefinedIntegrals, TinyCachesGiveTheSameBits) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 7);
  RefinedIntegrals big(forest.shape(), Predictor::kButterfly),
      tiny(forest.shape(), Predictor::kButterfly, 8);
  const std::vector<Corner> corner = corners_of(forest, 7);
  for (size_t v = corner.size(); v-- > corner.size() - 3000;) {
    ASSERT_EQ(big.at(corner[v]), tiny.at(corner[v])) << v;
  }
  EXPECT_LT(tiny.memory_bytes(), big.memory_bytes());
}

// A deeper dense table (table_level) is the same rule: the levels it covers read from it give the
// bits the folds on ids give, and the levels past it are folded as before.
TEST(RefinedIntegrals, ADeeperTableGivesTheSameBits) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 7);
  RefinedIntegrals folded(forest.shape(), Predictor::kButterfly),
      tabled(forest.shape(), Predictor::kButterfly, 15, 6);
  EXPECT_EQ(folded.table_level(), 5);  // the rule's own: floor 6 - depth 1
  EXPECT_EQ(tabled.table_level(), 6);
  for (int level : {5, 6, 7}) {
    const std::vector<Corner> corner = corners_of(forest, level);
    for (size_t v = 0; v < corner.size(); v += 7) {
      ASSERT_EQ(folded.at(corner[v]), tabled.at(corner[v])) << level << " " << v;
    }
  }
}

}  // namespace
}  // namespace spherelet
