#include "spherelet/core/point_synthesis.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "param_names.h"
#include "spherelet/core/point_evaluation.h"

namespace spherelet {
namespace {

using testing_names::basis_on_shape_name;
using testing_names::BasisOnShape;

// Every shape: the icosahedron's base vertices have valence 5, the octahedron's 4, the
// tetrahedron's 3; the hemisphere adds a boundary (section 4.2) and a valence-4 pole.
class SynthesiseAtEveryBasis : public ::testing::TestWithParam<BasisOnShape> {
 protected:
  Basis basis() const { return std::get<0>(GetParam()); }
  ShapeKind shape() const { return std::get<1>(GetParam()); }
};

INSTANTIATE_TEST_SUITE_P(All, SynthesiseAtEveryBasis,
                         ::testing::Combine(::testing::ValuesIn(all_bases()),
                                            ::testing::ValuesIn(all_shapes())),
                         basis_on_shape_name);

FlatVector<double> random_values(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  FlatVector<double> c(n);
  for (double& x : c) x = u(rng);
  return c;
}

double max_abs(std::span<const double> c) {
  double m = 0;
  for (double x : c) m = std::max(m, std::abs(x));
  return m;
}

// Random points, the poles, points on and next to the antimeridian, every base vertex, some
// vertices of finer levels (new ones with valence 6, boundary ones on the hemisphere) and points
// just beside them.
std::vector<LatLon> probe_points(const GeodesicForest& forest, uint32_t seed) {
  std::mt19937 rng(seed);
  const double south = forest.shape().closed() ? -90 : 0;
  std::uniform_real_distribution<double> lat(south, 90), lon(-180, 180);
  std::vector<LatLon> points;
  for (int i = 0; i < 150; ++i) points.push_back({lat(rng), lon(rng)});
  points.push_back({90, 0});
  points.push_back({-90, 0});
  points.push_back({90, 123});
  for (double l : {-60.0, -10.0, 0.0, 0.5, 33.0, 89.0}) {
    for (double m : {180.0, -180.0, 179.999999999, -179.999999999, 540.0}) points.push_back({l, m});
  }
  const auto pos = forest.positions();
  const uint32_t n = forest.vertex_count(forest.level());
  for (uint32_t k = 0; k < n; k += (k < forest.vertex_count(0) ? 1 : 97)) {
    const LatLon at = to_lat_lon(pos[k]);
    points.push_back(at);
    points.push_back({at.lat - 1e-7, at.lon + 1e-7});
  }
  return points;
}

// The reference: dense synthesis of the whole array with the gammas beyond `cut` zeroed, then
// point_evaluation.h.
FlatVector<double> dense_synthesis(const WaveletTransform& t, std::span<const double> c, int cut) {
  const int level = t.forest().level();
  FlatVector<double> lambda(c.begin(), c.end());
  std::fill(lambda.begin() + static_cast<std::ptrdiff_t>(t.coefficient_count(cut)), lambda.end(),
            0.0);
  t.synthesise(lambda, 0, level);
  return lambda;
}

void expect_same_values(const WaveletTransform& t, std::span<const double> c, int cut,
                        const std::vector<LatLon>& points) {
  const FlatVector<double> lambda = dense_synthesis(t, c, cut);
  const double tolerance = 1e-12 * std::max(1.0, max_abs(lambda));
  const DenseCoefficients source(t, c);
  int compared = 0;
  for (const LatLon& p : points) {
    const auto expected = evaluate(t.forest(), t.basis(), lambda, p);
    const auto got = synthesise_at(t, source, p, cut);
    ASSERT_EQ(got.has_value(), expected.has_value()) << p.lat << " " << p.lon;
    if (!expected) continue;
    ++compared;
    EXPECT_NEAR(*got, *expected, tolerance) << p.lat << " " << p.lon << " cut " << cut;
  }
  EXPECT_GT(compared, 100);
}

TEST_P(SynthesiseAtEveryBasis, PointValueEqualsEvaluationOfTheSynthesisedArray) {
  // Levels 0 and 1 have no or one level of stencils; 5 and 6 have every interior case.
  for (int level : {0, 1, shape() == ShapeKind::kIcosahedron ? 6 : 5}) {
    const GeodesicForest forest(shape(), level);
    const auto t = make_transform(forest, basis());
    const FlatVector<double> c = random_values(t->coefficient_count(level), 7);
    expect_same_values(*t, c, level, probe_points(forest, 11));
  }
}

TEST_P(SynthesiseAtEveryBasis, CutLevelEqualsDenseSynthesisWithFinerGammasZeroed) {
  const int level = 4;
  const GeodesicForest forest(shape(), level);
  const auto t = make_transform(forest, basis());
  const FlatVector<double> c = random_values(t->coefficient_count(level), 8);
  const auto points = probe_points(forest, 12);
  for (int cut = 0; cut < level; ++cut) expect_same_values(*t, c, cut, points);
}

TEST_P(SynthesiseAtEveryBasis, CutLevelIgnoresTheFinerGammas) {
  const int level = 4, cut = 2;
  const GeodesicForest forest(shape(), level);
  const auto t = make_transform(forest, basis());
  FlatVector<double> c = random_values(t->coefficient_count(level), 9);
  const DenseCoefficients source(*t, c);
  auto points = probe_points(forest, 13);
  // The vertex whose gamma changes below (the Lazy wavelet is nonzero only there).
  points.push_back(to_lat_lon(forest.positions()[t->coefficient_count(cut) - 1]));
  std::vector<std::optional<double>> before;
  for (const LatLon& p : points) before.push_back(synthesise_at(*t, source, p, cut));
  // Changing the gammas beyond the cut changes nothing; changing one below it changes something.
  for (size_t k = t->coefficient_count(cut); k < c.size(); ++k) c[k] += 1;
  bool changed = false;
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(synthesise_at(*t, source, points[i], cut), before[i]);
  }
  c[t->coefficient_count(cut) - 1] += 1;
  for (size_t i = 0; i < points.size(); ++i) {
    changed |= synthesise_at(*t, source, points[i], cut) != before[i];
  }
  EXPECT_TRUE(changed);
}

TEST_P(SynthesiseAtEveryBasis, UnitVectorAndLatLonGiveTheSameValue) {
  const int level = 4;
  const GeodesicForest forest(shape(), level);
  const auto t = make_transform(forest, basis());
  const FlatVector<double> c = random_values(t->coefficient_count(level), 10);
  const DenseCoefficients source(*t, c);
  auto points = probe_points(forest, 14);
  // Face bases jump across edges, where the two roundings of a point may pick different faces;
  // keep the random points, which lie on no edge.
  if (is_face_basis(basis())) points.resize(150);
  for (const LatLon& p : points) {
    const auto a = synthesise_at(*t, source, p);
    // A non-unit vector: only its direction counts.
    const auto b = synthesise_at(*t, source, to_unit_vector(p) * 3.5, level);
    ASSERT_EQ(a.has_value(), b.has_value());
    if (a) {
      EXPECT_NEAR(*a, *b, 1e-12 * std::max(1.0, std::abs(*a)));
    }
  }
}

TEST(SynthesiseAt, PointsOutsideTheHemisphereHaveNoValue) {
  const GeodesicForest forest(ShapeKind::kHemisphere, 3);
  const auto t = make_transform(forest, Basis::kLiftedButterfly);
  const FlatVector<double> c(t->coefficient_count(3), 1.0);
  const DenseCoefficients source(*t, c);
  EXPECT_FALSE(synthesise_at(*t, source, LatLon{-45, 10}));
  EXPECT_FALSE(synthesise_at(*t, source, LatLon{-90, 0}));
  EXPECT_FALSE(synthesise_at(*t, source, Vec3{0.3, 0.2, -0.5}, 3));
  EXPECT_TRUE(synthesise_at(*t, source, LatLon{0, 10}));  // the equator belongs to it
  EXPECT_TRUE(synthesise_at(*t, source, LatLon{45, 10}));
}

TEST(SynthesiseAt, NonFinitePointsHaveNoValue) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 3);
  for (Basis basis : {Basis::kLiftedButterfly, Basis::kLiftedBioHaar}) {
    const auto t = make_transform(forest, basis);
    const FlatVector<double> c(t->coefficient_count(3), 1.0);
    const DenseCoefficients source(*t, c);
    EXPECT_FALSE(synthesise_at(*t, source, LatLon{NAN, 10}));
    EXPECT_FALSE(synthesise_at(*t, source, LatLon{10, INFINITY}));
    EXPECT_FALSE(synthesise_at(*t, source, Vec3{NAN, 0, 1}, 3));
    EXPECT_FALSE(synthesise_at(*t, source, Vec3{INFINITY, 0, 0}, 3));
    EXPECT_FALSE(synthesise_at(*t, source, Vec3{0, 0, 0}, 3));
  }
}

TEST(SynthesiseAt, CutLevelOutsideTheForestThrows) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 3);
  const auto t = make_transform(forest, Basis::kButterfly);
  const FlatVector<double> c(t->coefficient_count(3), 1.0);
  const DenseCoefficients source(*t, c);
  EXPECT_THROW(synthesise_at(*t, source, LatLon{10, 10}, -1), std::invalid_argument);
  EXPECT_THROW(synthesise_at(*t, source, LatLon{10, 10}, 4), std::invalid_argument);
  EXPECT_TRUE(synthesise_at(*t, source, LatLon{10, 10}, 0));
}

TEST(DenseCoefficients, ShortArrayThrows) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 3);
  for (Basis basis : {Basis::kLinear, Basis::kBioHaar}) {
    const auto t = make_transform(forest, basis);
    const FlatVector<double> c(t->coefficient_count(3) - 1, 1.0);
    EXPECT_THROW(DenseCoefficients(*t, c), std::invalid_argument);
  }
}

TEST(SynthesiseAt, ConstantLambdaZeroGivesThatConstantEverywhere) {
  // All gammas zero: every basis but Lazy reproduces constants (section 3.4: the prediction
  // weights sum to one; the face bases' children inherit the parent's average).
  const GeodesicForest forest(ShapeKind::kIcosahedron, 4);
  for (Basis basis : all_bases()) {
    if (basis == Basis::kLazy) continue;
    const auto t = make_transform(forest, basis);
    FlatVector<double> c(t->coefficient_count(4), 0.0);
    std::fill(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(t->coefficient_count(0)), 2.5);
    const DenseCoefficients source(*t, c);
    for (const LatLon& p : probe_points(forest, 15)) {
      EXPECT_NEAR(*synthesise_at(*t, source, p), 2.5, 1e-12) << basis_name(basis);
    }
  }
}

// Other holders of coefficients plug in through CoefficientSource; this one keeps a handful of
// a dense array's gammas (those of the vertices numbered 0 mod 5), named by triangle ids, with the
// dense transform's lifting weights (the paper's rule needs them from the source).
class FewGammas final : public CoefficientSource {
 public:
  FewGammas(const WaveletTransform& t, std::span<const double> dense)
      : forest_(t.forest()), dense_(t, dense), c_(dense) {}
  double base_lambda(uint32_t k) const override { return c_[k]; }
  double vertex_gamma(TriangleId owner, int edge) const override {
    const uint32_t m = forest_.faces(owner.level() + 1)[4 * owner.index()][edge];
    return m % 5 == 0 ? c_[m] : 0.0;
  }
  std::optional<std::array<double, 2>> lifting_weights(TriangleId owner, int edge) const override {
    return dense_.lifting_weights(owner, edge);
  }

 private:
  const GeodesicForest& forest_;
  DenseCoefficients dense_;
  std::span<const double> c_;
};

// A source without the weights of the paper's rule cannot be walked: the walker says so.
class NoWeights final : public CoefficientSource {
 public:
  double base_lambda(uint32_t) const override { return 1; }
  double vertex_gamma(TriangleId, int) const override { return 1; }
};

TEST(SynthesiseAt, ThePapersRuleNeedsTheSourcesWeights) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 3);
  const auto t = make_transform(forest, Basis::kLiftedLinear, LiftingIntegrals::kFinest);
  EXPECT_THROW(synthesise_at(*t, NoWeights(), LatLon{10, 20}), std::logic_error);
  const auto local = make_transform(forest, Basis::kLiftedLinear, LiftingIntegrals::kLocal);
  EXPECT_TRUE(synthesise_at(*local, NoWeights(), LatLon{10, 20}).has_value());
}

TEST(SynthesiseAt, OtherCoefficientSourcesAreReadThroughTheInterface) {
  const GeodesicForest forest(ShapeKind::kHemisphere, 4);
  const auto t = make_transform(forest, Basis::kLiftedQuadratic);
  const FlatVector<double> c = random_values(t->coefficient_count(4), 16);
  FlatVector<double> kept = c;
  for (size_t m = forest.vertex_count(0); m < kept.size(); ++m) {
    if (m % 5 != 0) kept[m] = 0;
  }
  const FewGammas sparse(*t, c);
  const FlatVector<double> lambda = dense_synthesis(*t, kept, 4);
  for (const LatLon& p : probe_points(forest, 17)) {
    const auto expected = evaluate(forest, t->basis(), lambda, p);
    const auto got = synthesise_at(*t, sparse, p);
    ASSERT_EQ(got.has_value(), expected.has_value());
    if (got) {
      EXPECT_NEAR(*got, *expected, 1e-12 * std::max(1.0, max_abs(lambda)));
    }
  }
}

// The batch of corner_values: each face's corners are the dense synthesis's lambda_j at its
// vertices (synthesised to the faces' level j, the finer gammas unused), and the batch gives each
// face's values to the bit of its own walk, whatever else is in the batch.
TEST_P(SynthesiseAtEveryBasis, BatchCornerValuesAreTheDenseLambdasAndEachWalksOwn) {
  if (!is_vertex_basis(basis())) GTEST_SKIP() << "the face bases are walked per point";
  constexpr int kLevel = 5, kTop = 4;
  const GeodesicForest forest(shape(), kLevel);
  const auto t = make_transform(forest, basis(), LiftingIntegrals::kLocal);
  const FlatVector<double> c = random_values(t->coefficient_count(kLevel), 31);
  FlatVector<double> lambda(c.begin(), c.end());
  t->synthesise(lambda, 0, kTop);
  const DenseCoefficients source(*t, c);
  const PointSynthesis walk(shape(), basis(), LiftingIntegrals::kLocal, kLevel);
  // A compact run of faces and scattered ones (the sets merge where they meet, not elsewhere).
  std::vector<TriangleId> tops;
  const uint64_t faces = forest.face_count(kTop);
  for (uint64_t f = 0; f < std::min<uint64_t>(faces, 120); ++f)
    tops.push_back(TriangleId::from_index(kTop, f));
  for (uint64_t f = 120; f < faces; f += 37) tops.push_back(TriangleId::from_index(kTop, f));
  const auto batch = walk.corner_values(source, tops, kTop);
  ASSERT_EQ(batch.size(), tops.size());
  const double tolerance = 1e-12 * std::max(1.0, max_abs(lambda));
  for (size_t k = 0; k < tops.size(); ++k) {
    const Triangle& v = forest.faces(kTop)[tops[k].index()];
    for (int s = 0; s < 3; ++s) EXPECT_NEAR(batch[k][s], lambda[v[s]], tolerance) << k << " " << s;
    ASSERT_EQ(batch[k], walk.corner_values(source, tops[k], kTop)) << k;
  }
  // Several levels in one batch are refused.
  tops.push_back(TriangleId::from_index(kTop - 1, 0));
  EXPECT_THROW(walk.corner_values(source, tops, kTop), std::invalid_argument);
}

// A dense array without its transform's lifting weights: the walker takes them by its own rule.
class WeightsFromIds final : public CoefficientSource {
 public:
  WeightsFromIds(const WaveletTransform& t, std::span<const double> c) : dense_(t, c) {}
  double base_lambda(uint32_t k) const override { return dense_.base_lambda(k); }
  double vertex_gamma(TriangleId owner, int edge) const override {
    return dense_.vertex_gamma(owner, edge);
  }

 private:
  DenseCoefficients dense_;
};

// The refined local rule (basis.h's kLocalRefined) in the walker: its weights from ids are the
// dense transform's to the bit, so a walk with them gives the bits of a walk with the
// transform's own weights, at every level's corners, and the dense synthesis's values.
class RefinedWalkOn : public ::testing::TestWithParam<BasisOnShape> {};
INSTANTIATE_TEST_SUITE_P(Lifted, RefinedWalkOn,
                         ::testing::Combine(::testing::Values(Basis::kLiftedLinear,
                                                              Basis::kLiftedQuadratic,
                                                              Basis::kLiftedButterfly),
                                            ::testing::ValuesIn(all_shapes())),
                         basis_on_shape_name);

TEST_P(RefinedWalkOn, WeightsFromIdsAreTheDenseTransformsToTheBit) {
  const auto [basis, shape] = GetParam();
  // Past the floor's reach (Linear 7, Butterfly 6, Quadratic 4): the walker folds on ids there.
  const int level = basis == Basis::kLiftedLinear ? 7 : basis == Basis::kLiftedButterfly ? 6 : 4;
  const GeodesicForest forest(shape, level);
  const auto t = make_transform(forest, basis, LiftingIntegrals::kLocalRefined);
  const FlatVector<double> c = random_values(t->coefficient_count(level), 22);
  const DenseCoefficients with(*t, c);
  const WeightsFromIds without(*t, c);
  const PointSynthesis walk(shape, basis, LiftingIntegrals::kLocalRefined, level);
  const uint64_t faces = forest.face_count(level);
  int compared = 0;
  for (uint64_t f = 0; f < faces; f += faces / 97 + 1, ++compared) {
    const TriangleId id = TriangleId::from_index(level, f);
    ASSERT_EQ(walk.corner_values(without, id, level), walk.corner_values(with, id, level)) << f;
  }
  EXPECT_GT(compared, 90);
  const FlatVector<double> lambda = dense_synthesis(*t, c, level);
  auto points = probe_points(forest, 23);
  points.resize(60);
  for (const LatLon& p : points) {
    const auto expected = evaluate(forest, basis, lambda, p);
    const auto got = walk.value_at(without, p, level);
    ASSERT_EQ(got.has_value(), expected.has_value());
    if (got) {
      EXPECT_NEAR(*got, *expected, 1e-12 * std::max(1.0, max_abs(lambda)));
    }
  }
  // The failure case: the walk with the local rule's weights is another synthesis.
  const PointSynthesis local(shape, basis, LiftingIntegrals::kLocal, level);
  double differs = 0;
  for (const LatLon& p : points) {
    const auto a = local.value_at(without, p, level), b = walk.value_at(without, p, level);
    if (a && b) differs = std::max(differs, std::abs(*a - *b));
  }
  EXPECT_GT(differs, 1e-6);
}

// The O(level) claim: the (vertex, level) values per query grow by a bounded amount per level
// (about 24 for Butterfly, whose stencil reaches two rings out; section 3.4).
TEST(SynthesiseAt, WorkPerQueryGrowsLinearlyWithTheLevel) {
  std::vector<double> per_query;
  for (int level : {2, 4, 6}) {
    const GeodesicForest forest(ShapeKind::kIcosahedron, level);
    const auto t = make_transform(forest, Basis::kLiftedButterfly);
    const FlatVector<double> c = random_values(t->coefficient_count(level), 18);
    const DenseCoefficients source(*t, c);
    PointSynthesisCount count;
    auto points = probe_points(forest, 19);
    points.resize(150);  // the random ones
    for (const LatLon& p : points) ASSERT_TRUE(synthesise_at(*t, source, p, level, &count));
    per_query.push_back(static_cast<double>(count.lambdas) / static_cast<double>(points.size()));
  }
  const double step1 = per_query[1] - per_query[0], step2 = per_query[2] - per_query[1];
  EXPECT_GT(step1, 0);
  // Geometric growth would multiply the step by about 16 over two levels.
  EXPECT_LT(step2, 1.5 * step1);
  EXPECT_LT(per_query[2], 40 * 7);  // a small constant per level
}

TEST(SynthesiseAt, ConcurrentQueriesGiveTheSerialAnswers) {
  const int level = 5;
  const GeodesicForest forest(ShapeKind::kOctahedron, level);
  const auto t = make_transform(forest, Basis::kLiftedButterfly);
  const FlatVector<double> c = random_values(t->coefficient_count(level), 20);
  const DenseCoefficients source(*t, c);
  const auto points = probe_points(forest, 21);
  std::vector<std::optional<double>> serial;
  for (const LatLon& p : points) serial.push_back(synthesise_at(*t, source, p));
  std::vector<std::vector<std::optional<double>>> results(4);
  std::vector<std::thread> threads;
  for (auto& r : results) {
    threads.emplace_back([&] {
      for (const LatLon& p : points) r.push_back(synthesise_at(*t, source, p));
    });
  }
  for (auto& th : threads) th.join();
  for (const auto& r : results) EXPECT_EQ(r, serial);
}

}  // namespace
}  // namespace spherelet
