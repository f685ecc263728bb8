#include "spherelet/core/sparse_forest.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <tuple>
#include <unordered_map>

#include "param_names.h"
#include "spherelet/core/face_transform.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/vertex_transform.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {
namespace {

std::string bits(const Vec3& p) {
  std::string s(sizeof(Vec3), '\0');
  std::memcpy(s.data(), &p, sizeof(Vec3));
  return s;
}

// Dense vertex numbers by position: positions are the vertices' names in both forests.
std::unordered_map<std::string, uint32_t> dense_vertex_index(const GeodesicForest& dense) {
  std::unordered_map<std::string, uint32_t> index;
  const auto p = dense.positions();
  for (uint32_t v = 0; v < p.size(); ++v) index.emplace(bits(p[v]), v);
  return index;
}

void refine_completely(SparseForest& forest, int level) {
  for (int j = 0; j < level; ++j) {
    const uint32_t n = forest.triangle_count();
    for (uint32_t t = 0; t < n; ++t) {
      if (forest.id(t).level() == j) {
        ASSERT_TRUE(forest.refine(forest.id(t)));
      }
    }
  }
}

// Refines leaves picked uniformly among all triangles: deeper levels hold more of them, so the
// forest grows unevenly, some regions to `level`, others not at all.
void refine_randomly(SparseForest& forest, int level, int steps, unsigned seed) {
  std::mt19937 rng(seed);
  for (int s = 0; s < steps; ++s) {
    std::uniform_int_distribution<uint32_t> pick(0, forest.triangle_count() - 1);
    const uint32_t t = pick(rng);
    if (forest.id(t).level() < level) forest.refine(forest.id(t));
  }
}

double smooth_function(const Vec3& p) {
  return std::sin(3 * p.x) + p.y * p.z + 0.5 * std::exp(p.z);
}

// ---------------------------------------------------------------------------------------------
// Geometry and topology

class SparseOnShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, SparseOnShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

TEST_P(SparseOnShape, CornersAreBitIdenticalToTheDenseForestsFaces) {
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

TEST_P(SparseOnShape, VertexOriginsAreTheDenseOwnersOfTheirEdges) {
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

TEST_P(SparseOnShape, EdgeStencilsAreTheDenseStencils) {
  const int level = 3;
  const GeodesicForest dense(GetParam(), level);
  const BaseShape& shape = dense.shape();
  const auto pos = dense.positions();
  for (int j = 0; j < level; ++j) {
    const VertexStencils& s = dense.stencils(j);
    const std::array<const FlatVector<uint32_t>*, 8> raw = {&s.v1, &s.v2, &s.f1, &s.f2,
                                                            &s.e1, &s.e2, &s.e3, &s.e4};
    for (size_t i = 0; i < s.size(); ++i) {
      const EdgeStencil e = edge_stencil(shape, TriangleId::from_index(j, s.origin[i] >> 2),
                                         static_cast<int>(s.origin[i] & 3));
      for (int k = 0; k < 8; ++k) {
        const uint32_t want = (*raw[k])[i];
        ASSERT_EQ(e.site[k].valid(), want != VertexStencils::kNone) << "site " << k;
        if (!e.site[k].valid()) continue;
        const auto corners = triangle_vertices(shape, e.site[k].face);
        EXPECT_EQ(bits((*corners)[e.site[k].slot]), bits(pos[want])) << "site " << k;
      }
    }
  }
}

TEST_P(SparseOnShape, SitePredictionsAreTheDenseOnesToTheBit) {
  const int level = 3;
  const GeodesicForest dense(GetParam(), level);
  const auto pos = dense.positions();
  for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly}) {
    const VertexTransform t(dense, b);
    for (int j = 0; j < level; ++j) {
      const PredictionStencil& p = t.prediction(j);
      const VertexStencils& s = dense.stencils(j);
      for (size_t i = 0; i < p.count; ++i) {
        const EdgeStencil e =
            edge_stencil(dense.shape(), TriangleId::from_index(j, s.origin[i] >> 2),
                         static_cast<int>(s.origin[i] & 3));
        std::array<Vec3, 8> at{};
        for (int k = 0; k < 8; ++k) {
          if (e.site[k].valid())
            at[k] = (*triangle_vertices(dense.shape(), e.site[k].face))[e.site[k].slot];
        }
        const SitePrediction sp = site_prediction(predictor(b), e, at);
        ASSERT_EQ(sp.count, p.sites);
        for (int k = 0; k < sp.count; ++k) {
          EXPECT_EQ(bits(at[sp.raw[k]]), bits(pos[p.site[k][i]])) << basis_name(b) << " site " << k;
          EXPECT_EQ(sp.weight[k], p.weight_of(k, i)) << basis_name(b) << " site " << k;
        }
      }
    }
  }
}

TEST_P(SparseOnShape, FaceAuntsAreTheDenseLiftingSites) {
  const int level = 3;
  const GeodesicForest dense(GetParam(), level);
  const FaceTransform t(dense, Basis::kLiftedBioHaar);
  for (int j = 0; j < level; ++j) {
    for (uint32_t f = 0; f < dense.face_count(j); ++f) {
      const auto aunts = face_aunts(dense.shape(), TriangleId::from_index(j, f));
      const auto sites = t.lifting_sites(j, f);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(aunts[k].index(), sites[k + 1]);
    }
  }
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

TEST_P(SparseOnShape, RestrictionRulesHoldAfterRandomRefinements) {
  for (Restriction rule : {Restriction::kNeighbours, Restriction::kTwoNeighbourhood}) {
    SparseForest forest(GetParam(), rule);
    refine_randomly(forest, 9, 400, 7);
    EXPECT_GE(forest.level(), 7);
    expect_restricted(forest);
  }
}

TEST_P(SparseOnShape, TheRulesRefineNeighboursButNoRestrictionRefinesOnlyAncestors) {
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

TEST_P(SparseOnShape, ALentCacheFilledByEarlierWalksGivesAFreshCachesGeometry) {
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

// ---------------------------------------------------------------------------------------------
// Transforms

using BasisShape = std::tuple<Basis, ShapeKind>;
class SparseTransformOn : public ::testing::TestWithParam<BasisShape> {};
std::string basis_shape_name(const ::testing::TestParamInfo<BasisShape>& info) {
  std::string name(basis_name(std::get<0>(info.param)));
  for (char& c : name) c = c == '-' ? '_' : c;
  return name + "_" + std::string(shape_name(std::get<1>(info.param)));
}
INSTANTIATE_TEST_SUITE_P(All, SparseTransformOn,
                         ::testing::Combine(::testing::ValuesIn(all_bases()),
                                            ::testing::ValuesIn(all_shapes())),
                         basis_shape_name);

// The sparse coefficients in the dense layout, every absent one zero.
FlatVector<double> zero_extended(const SparseForest& sparse, Basis basis, std::span<const double> c,
                                 const GeodesicForest& dense) {
  const int level = dense.level();
  if (!is_face_basis(basis)) {
    FlatVector<double> out(dense.vertex_count(level), 0.0);
    const auto index = dense_vertex_index(dense);
    for (uint32_t v = 0; v < sparse.vertex_count(); ++v)
      out[index.at(bits(sparse.position(v)))] = c[v];
    return out;
  }
  FlatVector<double> out(dense.face_count(level), 0.0);
  for (uint32_t r = 0; r < sparse.shape().root_count(); ++r) out[r] = c[r];
  for (uint32_t t = 0; t < sparse.triangle_count(); ++t) {
    if (!sparse.subdivided(t)) continue;
    const TriangleId id = sparse.id(t);
    for (int m = 1; m <= 3; ++m) {
      out[dense.face_count(id.level()) + 3 * id.index() + m - 1] = c[sparse.child(t, m)];
    }
  }
  return out;
}

// Coefficients for the present slots; the central children's slots hold zero, as analysis
// leaves them.
FlatVector<double> random_coefficients(const SparseForest& sparse, Basis basis, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const bool faces = is_face_basis(basis);
  FlatVector<double> c(faces ? sparse.triangle_count() : sparse.vertex_count(), 0.0);
  for (size_t i = 0; i < c.size(); ++i) {
    const bool central = faces && sparse.id(static_cast<uint32_t>(i)).level() > 0 &&
                         sparse.id(static_cast<uint32_t>(i))
                                 .child_position(sparse.id(static_cast<uint32_t>(i)).level()) == 0;
    c[i] = central ? 0.0 : u(rng);
  }
  return c;
}

TEST_P(SparseTransformOn, SynthesisEqualsDenseSynthesisWithAbsentCoefficientsZeroed) {
  const auto [basis, shape] = GetParam();
  const int level = shape == ShapeKind::kIcosahedron ? 3 : 4;
  SparseForest sparse(shape, restriction_for(basis));
  refine_randomly(sparse, level, 60, 3);
  ASSERT_EQ(sparse.level(), level);
  const GeodesicForest dense(shape, level);
  const SparseTransform st(sparse, basis, SparseQuadrature{level});
  const auto dt = make_transform(dense, basis);

  const FlatVector<double> coefficients = random_coefficients(sparse, basis, 11);
  FlatVector<double> c = coefficients;
  st.synthesise(c);
  if (!is_face_basis(basis)) {
    FlatVector<double> d = zero_extended(sparse, basis, coefficients, dense);
    dt->synthesise(d, 0, level);
    const auto index = dense_vertex_index(dense);
    for (uint32_t v = 0; v < sparse.vertex_count(); ++v) {
      ASSERT_NEAR(c[v], d[index.at(bits(sparse.position(v)))], 1e-12) << "vertex " << v;
    }
  } else {
    // lambda of every present triangle against the dense synthesis stopped at its level.
    for (int j = 0; j <= level; ++j) {
      FlatVector<double> d = zero_extended(sparse, basis, coefficients, dense);
      dt->synthesise(d, 0, j);
      for (uint32_t t = 0; t < sparse.triangle_count(); ++t) {
        if (sparse.id(t).level() != j) continue;
        ASSERT_NEAR(c[t], d[sparse.id(t).index()], 1e-12) << sparse.id(t).to_string();
      }
    }
  }
  // Analysis inverts it: the same coefficients as the dense analysis of that dense function.
  st.analyse(c);
  for (size_t i = 0; i < c.size(); ++i) ASSERT_NEAR(c[i], coefficients[i], 1e-12) << i;
}

TEST_P(SparseTransformOn, PerfectReconstructionOnDeepAdaptiveForests) {
  const auto [basis, shape] = GetParam();
  SparseForest sparse(shape, restriction_for(basis));
  std::mt19937 rng(5);
  for (int k = 0; k < 3; ++k) {  // three random paths to level 12, and their surroundings
    auto root = std::uniform_int_distribution<uint64_t>(0, sparse.shape().root_count() - 1);
    const uint64_t path = std::uniform_int_distribution<uint64_t>(0, (1 << 24) - 1)(rng);
    ASSERT_TRUE(sparse.insert(TriangleId::from_index(12, (root(rng) << 24) + path)));
  }
  refine_randomly(sparse, 12, 100, 5);
  ASSERT_EQ(sparse.level(), 12);
  const SparseTransform st(sparse, basis);
  const FlatVector<double> original = random_coefficients(sparse, basis, 2);
  FlatVector<double> c = original;
  st.synthesise(c);
  st.analyse(c);
  for (size_t i = 0; i < c.size(); ++i) ASSERT_NEAR(c[i], original[i], 1e-10) << i;
}

TEST_P(SparseTransformOn, OnACompleteForestTheLocalQuadratureIsTheDenseTransform) {
  const auto [basis, shape] = GetParam();
  const int level = 3;
  SparseForest sparse(shape, restriction_for(basis));
  refine_completely(sparse, level);
  const GeodesicForest dense(shape, level);
  const SparseTransform st(sparse, basis);
  const auto dt = make_transform(dense, basis);
  const bool faces = is_face_basis(basis);
  FlatVector<double> d = faces ? sample_faces(dense, level, smooth_function)
                               : sample_vertices(dense, level, smooth_function);
  FlatVector<double> c(st.coefficient_count(), 0.0);
  if (faces) {
    for (uint32_t t = 0; t < sparse.triangle_count(); ++t) {
      if (sparse.id(t).level() == level) c[t] = d[sparse.id(t).index()];
    }
  } else {
    const auto index = dense_vertex_index(dense);
    for (uint32_t v = 0; v < sparse.vertex_count(); ++v)
      c[v] = d[index.at(bits(sparse.position(v)))];
  }
  dt->analyse(d, level);
  st.analyse(c);
  const FlatVector<double> e = zero_extended(sparse, basis, c, dense);
  for (size_t i = 0; i < d.size(); ++i) ASSERT_NEAR(e[i], d[i], 1e-12) << i;
}

// Interpolating bases leave lambda_j = f at every level, so the sparse gammas of point samples are
// the dense ones wherever they are present, whatever is absent.
TEST_P(SparseOnShape, UnliftedVertexAnalysisOfSamplesGivesTheDenseGammasToTheBit) {
  const int level = 4;
  const GeodesicForest dense(GetParam(), level);
  const auto index = dense_vertex_index(dense);
  for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly}) {
    SparseForest sparse(GetParam(), restriction_for(b));
    refine_randomly(sparse, level, 80, 9);
    const SparseTransform st(sparse, b);
    FlatVector<double> c(sparse.vertex_count());
    for (uint32_t v = 0; v < c.size(); ++v) c[v] = smooth_function(sparse.position(v));
    st.analyse(c);
    FlatVector<double> d = sample_vertices(dense, level, smooth_function);
    make_transform(dense, b)->analyse(d, level);
    for (uint32_t v = 0; v < c.size(); ++v) {
      ASSERT_EQ(c[v], d[index.at(bits(sparse.position(v)))]) << basis_name(b) << " vertex " << v;
    }
  }
}

// Face bases: lambda of a face is its average, whatever happens elsewhere, so leaves holding the
// dense averages give the dense gammas of the subdivided faces (lifting reads only aunts, which
// the restriction keeps present).
TEST_P(SparseOnShape, FaceAnalysisOfDenseAveragesGivesTheDenseGammas) {
  const int level = 4;
  const GeodesicForest dense(GetParam(), level);
  for (Basis b : {Basis::kBioHaar, Basis::kLiftedBioHaar}) {
    SparseForest sparse(GetParam(), restriction_for(b));
    refine_randomly(sparse, level, 80, 4);
    const SparseTransform st(sparse, b, SparseQuadrature{level});
    const auto dt = make_transform(dense, b);
    const FlatVector<double> samples = sample_faces(dense, level, smooth_function);
    FlatVector<double> c(sparse.triangle_count(), 0.0);
    for (int j = 0; j <= level; ++j) {
      FlatVector<double> d = samples;
      dt->analyse(d, level, j);  // the prefix holds lambda_j
      for (uint32_t t = 0; t < sparse.triangle_count(); ++t) {
        if (sparse.id(t).level() == j && !sparse.subdivided(t)) c[t] = d[sparse.id(t).index()];
      }
    }
    st.analyse(c);
    FlatVector<double> d = samples;
    dt->analyse(d, level);
    FlatVector<double> mask(sparse.triangle_count(), 1.0);
    const FlatVector<double> e = zero_extended(sparse, b, c, dense);
    const FlatVector<double> present = zero_extended(sparse, b, mask, dense);
    for (size_t i = 0; i < d.size(); ++i) {
      if (present[i] != 0) {
        ASSERT_NEAR(e[i], d[i], 1e-12) << basis_name(b) << " " << i;
      }
    }
  }
}

TEST(SparseTransform, LocalLiftingWeightsStayCloseToTheDenseOnesOnAdaptiveForests) {
  // Near the edge of a refined region some of a vertex's next-level neighbours are absent; their
  // part of I_{j,k} still counts (one-point rule at their level), so the weights stay close.
  const int level = 5;
  for (Basis b : {Basis::kLiftedLinear, Basis::kLiftedButterfly}) {
    SparseForest sparse(ShapeKind::kOctahedron, restriction_for(b));
    refine_randomly(sparse, level, 150, 8);
    const SparseTransform local(sparse, b);
    const SparseTransform exact(sparse, b, SparseQuadrature{level});
    double worst = 0;
    for (uint32_t v = static_cast<uint32_t>(sparse.shape().vertices.size());
         v < sparse.vertex_count(); ++v) {
      for (int k = 0; k < 2; ++k) {
        const double a = local.lifting_weights(v)[k], e = exact.lifting_weights(v)[k];
        ASSERT_GT(e, 0);
        worst = std::max(worst, std::abs(a - e) / e);
      }
    }
    EXPECT_LT(worst, 0.05) << basis_name(b);  // measured: 0.7 % and 3.5 %
    EXPECT_GT(worst, 0) << basis_name(b);     // the forest is adaptive: they are not the same
  }
}

// The local lifting rule (basis.h) on partially refined forests: the weights come from the ids
// around each vertex, present or not, so the sparse transform is the dense one with kLocal, and
// that at any depth (here one level deeper than the sparse forest).
class SparseLocalRuleOn : public ::testing::TestWithParam<BasisShape> {};
INSTANTIATE_TEST_SUITE_P(Lifted, SparseLocalRuleOn,
                         ::testing::Combine(::testing::Values(Basis::kLiftedLinear,
                                                              Basis::kLiftedQuadratic,
                                                              Basis::kLiftedButterfly),
                                            ::testing::ValuesIn(all_shapes())),
                         basis_shape_name);

TEST_P(SparseLocalRuleOn, SynthesisEqualsDenseLocalSynthesisWithAbsentCoefficientsZeroed) {
  const auto [basis, shape] = GetParam();
  const int level = shape == ShapeKind::kIcosahedron ? 3 : 4;
  SparseForest sparse(shape, restriction_for(basis));
  refine_randomly(sparse, level, 60, 3);
  ASSERT_EQ(sparse.level(), level);
  const GeodesicForest dense(shape, level + 1);
  const SparseTransform st(sparse, basis, SparseQuadrature{.lifting = LiftingIntegrals::kLocal});
  EXPECT_EQ(st.lifting_integrals(), LiftingIntegrals::kLocal);
  const auto dt = make_transform(dense, basis, LiftingIntegrals::kLocal);
  const auto index = dense_vertex_index(dense);
  // The weights themselves are the dense ones to the bit.
  const auto& vt = dynamic_cast<const VertexTransform&>(*dt);
  for (uint32_t v = static_cast<uint32_t>(sparse.shape().vertices.size());
       v < sparse.vertex_count(); ++v) {
    const int j = sparse.vertex_level(v) - 1;
    const size_t i = index.at(bits(sparse.position(v))) - dense.stencils(j).first_vertex;
    ASSERT_EQ(st.lifting_weights(v)[0], vt.lift_v1(j)[i]) << "vertex " << v;
    ASSERT_EQ(st.lifting_weights(v)[1], vt.lift_v2(j)[i]) << "vertex " << v;
  }

  const FlatVector<double> coefficients = random_coefficients(sparse, basis, 11);
  FlatVector<double> c = coefficients;
  st.synthesise(c);
  FlatVector<double> d = zero_extended(sparse, basis, coefficients, dense);
  dt->synthesise(d, 0, level + 1);
  double scale = 0;
  for (double x : d) scale = std::max(scale, std::abs(x));
  for (uint32_t v = 0; v < sparse.vertex_count(); ++v) {
    ASSERT_NEAR(c[v], d[index.at(bits(sparse.position(v)))], 1e-12 * scale) << "vertex " << v;
  }
  st.analyse(c);
  for (size_t i = 0; i < c.size(); ++i) ASSERT_NEAR(c[i], coefficients[i], 1e-12) << i;

  // The failure case: the paper's rule on the same sparse forest is not the dense local one.
  const SparseTransform finest(sparse, basis);
  FlatVector<double> e = coefficients;
  finest.synthesise(e);
  double differs = 0;
  for (uint32_t v = 0; v < sparse.vertex_count(); ++v) {
    differs = std::max(differs, std::abs(e[v] - d[index.at(bits(sparse.position(v)))]));
  }
  EXPECT_GT(differs, 1e-6 * scale);
}

TEST_P(SparseLocalRuleOn, WeightsOfAVertexAreTheSameInEveryForestHoldingIt) {
  const auto [basis, shape] = GetParam();
  SparseForest small(shape, restriction_for(basis)), large(shape, restriction_for(basis));
  refine_randomly(small, 6, 40, 1);
  refine_randomly(large, 8, 200, 2);
  const SparseQuadrature local{.lifting = LiftingIntegrals::kLocal};
  const SparseTransform a(small, basis, local), b(large, basis, local);
  int common = 0;
  for (uint32_t v = 0; v < small.vertex_count(); ++v) {
    const auto w = large.find_vertex(small.position(v));
    if (!w || small.vertex_level(v) == 0) continue;
    ++common;
    ASSERT_EQ(a.lifting_weights(v), b.lifting_weights(*w)) << "vertex " << v;
    ASSERT_GT(a.lifting_weights(v)[0], 0);
  }
  EXPECT_GT(common, 10);
}

TEST(SparseTransform, LocalRuleWeightsCostTheForestNotItsDepth) {
  // One path to level 22 under Butterfly's rule: the dense integrals at that level would need
  // 4^22 faces; the local rule reads a few rings per vertex present.
  SparseForest forest(ShapeKind::kIcosahedron, Restriction::kTwoNeighbourhood);
  ASSERT_TRUE(forest.insert(TriangleId::parse("13-0123012301230123012301").value()));
  ASSERT_EQ(forest.level(), 22);
  const SparseTransform t(forest, Basis::kLiftedButterfly,
                          SparseQuadrature{.lifting = LiftingIntegrals::kLocal});
  const FlatVector<double> original = random_coefficients(forest, Basis::kLiftedButterfly, 4);
  FlatVector<double> c = original;
  t.synthesise(c);
  t.analyse(c);
  for (size_t i = 0; i < c.size(); ++i) ASSERT_NEAR(c[i], original[i], 1e-10) << i;
  // On a near-regular mesh a vertex's one-point area is four times its children's: s near 1/8.
  for (uint32_t v = forest.vertex_count() - 50; v < forest.vertex_count(); ++v) {
    EXPECT_NEAR(t.lifting_weights(v)[0], 0.125, 0.02);
  }
}

TEST(SparseTransform, RejectsWeakRestrictionsShortArraysAndChangedForests) {
  SparseForest loose(ShapeKind::kOctahedron, Restriction::kNone);
  loose.refine(TriangleId::root(1));
  EXPECT_THROW(SparseTransform(loose, Basis::kButterfly), std::invalid_argument);
  EXPECT_THROW(SparseTransform(loose, Basis::kLiftedBioHaar), std::invalid_argument);
  EXPECT_THROW(SparseTransform(loose, Basis::kLinear, SparseQuadrature{0}), std::invalid_argument);
  const SparseTransform t(loose, Basis::kLiftedLinear);
  std::vector<double> c(t.coefficient_count() - 1);
  EXPECT_THROW(t.analyse(c), std::invalid_argument);
  c.resize(t.coefficient_count());
  EXPECT_NO_THROW(t.synthesise(c));
  loose.refine(TriangleId::root(2));
  c.resize(loose.vertex_count());
  EXPECT_THROW(t.synthesise(c), std::invalid_argument);
}

TEST_P(SparseOnShape, ThresholdingZeroesWhatDenseThresholdingZeroes) {
  const int level = 4;
  const GeodesicForest dense(GetParam(), level);
  for (Basis b : {Basis::kLiftedButterfly, Basis::kBioHaar}) {
    SparseForest sparse(GetParam(), restriction_for(b));
    refine_completely(sparse, level);
    const SparseTransform st(sparse, b);
    const auto dt = make_transform(dense, b);
    const bool faces = is_face_basis(b);
    FlatVector<double> d = faces ? sample_faces(dense, level, smooth_function)
                                 : sample_vertices(dense, level, smooth_function);
    FlatVector<double> c = random_coefficients(sparse, b, 1);
    const FlatVector<double> e0 = zero_extended(sparse, b, c, dense);
    std::copy(e0.begin(), e0.end(), d.begin());
    const ThresholdCount want = apply_threshold(*dt, d, level, 0.05, 2.0);
    const ThresholdCount got = apply_threshold(st, c, 0.05, 2.0);
    EXPECT_EQ(got.kept, want.kept) << basis_name(b);
    EXPECT_EQ(got.total, want.total) << basis_name(b);
    EXPECT_LT(got.kept, got.total);
    const FlatVector<double> e = zero_extended(sparse, b, c, dense);
    for (size_t i = 0; i < d.size(); ++i) ASSERT_EQ(e[i], d[i]) << basis_name(b) << " " << i;
  }
}

TEST_P(SparseOnShape, OnADenseForestTheExpansionAgreesWithSparseSynthesis) {
  const int level = 5;
  const GeodesicForest dense(GetParam(), level);
  for (Basis b : {Basis::kLiftedButterfly, Basis::kLiftedQuadratic, Basis::kLiftedBioHaar}) {
    SparseForest sparse(GetParam(), restriction_for(b));
    refine_randomly(sparse, 4, 80, 6);
    const SparseTransform st(sparse, b);  // local quadrature: not the dense filters
    FlatVector<double> c = random_coefficients(sparse, b, 3);
    const FlatVector<double> on_dense = synthesise_on_dense(st, c, dense);
    st.synthesise(c);
    if (!is_face_basis(b)) {
      const auto index = dense_vertex_index(dense);
      for (uint32_t v = 0; v < sparse.vertex_count(); ++v) {
        ASSERT_NEAR(c[v], on_dense[index.at(bits(sparse.position(v)))], 1e-12) << basis_name(b);
      }
      continue;
    }
    // A leaf's lambda is the average of the dense values inside it.
    const FlatVector<double> area = face_areas(dense, level);
    for (uint32_t t = 0; t < sparse.triangle_count(); ++t) {
      const TriangleId id = sparse.id(t);
      const uint64_t first = id.range_min(level).index(), last = id.range_max(level).index();
      double sum = 0, a = 0;
      for (uint64_t k = first; k <= last; ++k) {
        sum += area[k] * on_dense[k];
        a += area[k];
      }
      ASSERT_NEAR(c[t], sum / a, 1e-12 * std::max(1.0, std::abs(c[t])))
          << basis_name(b) << " " << id.to_string();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// extend(): a transform kept across batches of refinement, as a client keeps it between patches

// Each batch refines some leaves of `forest`, from `seed`: random leaves to `level`, and one path
// to the bottom (the deepest first, so that a batch also adds coarse vertices next to fine ones).
void refine_batch(SparseForest& forest, int level, unsigned seed) {
  refine_randomly(forest, level, 12, seed);
  std::mt19937 rng(seed);
  const uint32_t root =
      std::uniform_int_distribution<uint32_t>(0, forest.shape().root_count() - 1)(rng);
  TriangleId id = TriangleId::root(root);
  for (int j = 0; j < level; ++j) id = id.child(static_cast<int>(rng() % 4));
  ASSERT_TRUE(forest.insert(id));
}

struct ExtendCase {
  Basis basis;
  LiftingIntegrals lifting;
};
class SparseExtendOn : public ::testing::TestWithParam<std::tuple<ExtendCase, ShapeKind>> {};
std::vector<ExtendCase> extend_cases() {
  std::vector<ExtendCase> out;
  for (Basis b : all_bases()) {
    out.push_back({b, LiftingIntegrals::kFinest});
    if (is_lifted(b) && is_vertex_basis(b)) out.push_back({b, LiftingIntegrals::kLocal});
  }
  return out;
}
INSTANTIATE_TEST_SUITE_P(All, SparseExtendOn,
                         ::testing::Combine(::testing::ValuesIn(extend_cases()),
                                            ::testing::ValuesIn(all_shapes())),
                         [](const auto& param_info) {
                           const ExtendCase c = std::get<0>(param_info.param);
                           std::string name(basis_name(c.basis));
                           for (char& ch : name) ch = ch == '-' ? '_' : ch;
                           if (c.lifting == LiftingIntegrals::kLocal) name += "_local";
                           return name + "_" +
                                  std::string(shape_name(std::get<1>(param_info.param)));
                         });

TEST_P(SparseExtendOn, AfterBatchesInAnyOrderItIsAFreshBuildToTheBit) {
  const auto [c, shape] = GetParam();
  const SparseQuadrature q{.lifting = c.lifting};
  const int level = shape == ShapeKind::kIcosahedron ? 5 : 6;
  const std::vector<std::vector<unsigned>> orders = {{1, 2, 3, 4}, {4, 3, 2, 1}, {3, 1, 4, 2}};
  for (const auto& order : orders) {
    SparseForest forest(shape, restriction_for(c.basis));
    SparseTransform t(forest, c.basis, q);
    for (unsigned seed : order) {
      refine_batch(forest, level, seed);
      if (seed == order[1]) refine_batch(forest, level, seed);  // a batch that may add nothing
      t.extend();
      const SparseTransform fresh(forest, c.basis, q);
      ASSERT_TRUE(t.identical(fresh)) << "after batch " << seed;
      ASSERT_EQ(t.coefficient_count(), fresh.coefficient_count());
      // And so the same synthesis, to the bit.
      const FlatVector<double> original = random_coefficients(forest, c.basis, seed);
      FlatVector<double> a = original, b = original;
      t.synthesise(a);
      fresh.synthesise(b);
      ASSERT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
    }
    ASSERT_EQ(forest.level(), level);
  }
}

TEST(SparseTransform, ExtendKeepsTheLocalRulesWeightsAndRedoesThePapers) {
  // Why the paper's rule is made again and the local rule's is not: refining next to a vertex
  // changes its finest-level integral, never its local one.
  SparseForest forest(ShapeKind::kIcosahedron, restriction_for(Basis::kLiftedButterfly));
  refine_completely(forest, 2);
  SparseTransform local(forest, Basis::kLiftedButterfly, {.lifting = LiftingIntegrals::kLocal});
  SparseTransform finest(forest, Basis::kLiftedButterfly);
  const uint32_t v = forest.vertex_count() - 1;
  const auto local_before = local.lifting_weights(v), finest_before = finest.lifting_weights(v);
  refine_completely(forest, 4);
  std::vector<double> c(forest.vertex_count());
  EXPECT_THROW(local.synthesise(c), std::invalid_argument);
  local.extend();
  finest.extend();
  EXPECT_EQ(local.lifting_weights(v), local_before);
  EXPECT_NE(finest.lifting_weights(v), finest_before);
  EXPECT_TRUE(finest.identical(SparseTransform(forest, Basis::kLiftedButterfly)));
  EXPECT_FALSE(finest.identical(local));
  EXPECT_NO_THROW(local.synthesise(c));
  // A fixed quadrature level the forest has outgrown is refused, as by the constructor.
  SparseForest small(ShapeKind::kOctahedron, Restriction::kNone);
  SparseTransform at_one(small, Basis::kLiftedLinear, SparseQuadrature{1});
  small.refine(TriangleId::root(0));
  EXPECT_NO_THROW(at_one.extend());
  small.refine(TriangleId::root(0).child(0));
  EXPECT_THROW(at_one.extend(), std::invalid_argument);
}

}  // namespace
}  // namespace spherelet
