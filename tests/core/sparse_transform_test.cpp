#include "spherelet/core/sparse_transform.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <tuple>
#include <vector>

#include "sparse_fixtures.h"
#include "spherelet/core/face_transform.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/sparse_on_dense.h"
#include "spherelet/core/vertex_transform.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {
namespace {

using namespace testing_sparse;

class SparseTransformOnShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, SparseTransformOnShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

class SparseTransformOn : public ::testing::TestWithParam<BasisShape> {};
INSTANTIATE_TEST_SUITE_P(All, SparseTransformOn,
                         ::testing::Combine(::testing::ValuesIn(all_bases()),
                                            ::testing::ValuesIn(all_shapes())),
                         basis_shape_name);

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
TEST_P(SparseTransformOnShape, UnliftedVertexAnalysisOfSamplesGivesTheDenseGammasToTheBit) {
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
TEST_P(SparseTransformOnShape, FaceAnalysisOfDenseAveragesGivesTheDenseGammas) {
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

// The refined local rule (basis.h's kLocalRefined, lifting_integrals.h) takes its integrals from
// ids a few levels below each vertex, present or not: on complete and on adaptive forests the
// weights are the dense transform's with kLocalRefined to the bit, so the synthesis is the dense
// one with the absent coefficients zero.
class SparseRefinedRuleOn : public ::testing::TestWithParam<BasisShape> {};
INSTANTIATE_TEST_SUITE_P(Lifted, SparseRefinedRuleOn,
                         ::testing::Combine(::testing::Values(Basis::kLiftedLinear,
                                                              Basis::kLiftedQuadratic,
                                                              Basis::kLiftedButterfly),
                                            ::testing::ValuesIn(all_shapes())),
                         basis_shape_name);

void expect_dense_refined(const SparseForest& sparse, Basis basis) {
  const int level = sparse.level();
  const GeodesicForest dense(sparse.shape_kind(), level);
  const SparseQuadrature refined{.lifting = LiftingIntegrals::kLocalRefined};
  const SparseTransform st(sparse, basis, refined);
  EXPECT_EQ(st.lifting_integrals(), LiftingIntegrals::kLocalRefined);
  const auto dt = make_transform(dense, basis, LiftingIntegrals::kLocalRefined);
  const auto& vt = dynamic_cast<const VertexTransform&>(*dt);
  const auto index = dense_vertex_index(dense);
  for (uint32_t v = static_cast<uint32_t>(sparse.shape().vertices.size());
       v < sparse.vertex_count(); ++v) {
    const int j = sparse.vertex_level(v) - 1;
    const size_t i = index.at(bits(sparse.position(v))) - dense.stencils(j).first_vertex;
    ASSERT_EQ(st.lifting_weights(v)[0], vt.lift_v1(j)[i]) << "vertex " << v;
    ASSERT_EQ(st.lifting_weights(v)[1], vt.lift_v2(j)[i]) << "vertex " << v;
  }
  const FlatVector<double> coefficients = random_coefficients(sparse, basis, 5);
  FlatVector<double> c = coefficients;
  st.synthesise(c);
  FlatVector<double> d = zero_extended(sparse, basis, coefficients, dense);
  dt->synthesise(d, 0, level);
  double scale = 0;
  for (double x : d) scale = std::max(scale, std::abs(x));
  for (uint32_t v = 0; v < sparse.vertex_count(); ++v) {
    ASSERT_NEAR(c[v], d[index.at(bits(sparse.position(v)))], 1e-12 * scale) << "vertex " << v;
  }
  st.analyse(c);
  for (size_t i = 0; i < c.size(); ++i) ASSERT_NEAR(c[i], coefficients[i], 1e-12) << i;
}

TEST_P(SparseRefinedRuleOn, WeightsAreTheDenseOnesToTheBitOnCompleteAndAdaptiveForests) {
  const auto [basis, shape] = GetParam();
  // Past the floor's reach (Linear 7, Butterfly 6, Quadratic 4) somewhere: there the folds run on
  // ids below the forest's leaves.
  const int deep = basis == Basis::kLiftedLinear ? 7 : basis == Basis::kLiftedButterfly ? 6 : 4;
  SparseForest adaptive(shape, restriction_for(basis));
  refine_randomly(adaptive, deep - 1, 40, 7);
  TriangleId path = TriangleId::root(0);
  for (int j = 0; j < deep; ++j) path = path.child((j * 7 + 1) % 4);
  ASSERT_TRUE(adaptive.insert(path));
  ASSERT_EQ(adaptive.level(), deep);
  expect_dense_refined(adaptive, basis);
  SparseForest complete(shape, restriction_for(basis));
  refine_completely(complete, 3);
  expect_dense_refined(complete, basis);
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

TEST_P(SparseTransformOnShape, ThresholdingZeroesWhatDenseThresholdingZeroes) {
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
    // The refined rule takes extend()'s path of the local one (lifted Quadratic's depth 3 on ids
    // makes its rebuilds slow, and its path is the same).
    if (b == Basis::kLiftedLinear || b == Basis::kLiftedButterfly) {
      out.push_back({b, LiftingIntegrals::kLocalRefined});
    }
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
                           if (c.lifting == LiftingIntegrals::kLocalRefined) {
                             name += "_local_refined";
                           }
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
