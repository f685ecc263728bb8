#include "spherelet/store/store_synthesis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "param_names.h"
#include "spherelet/core/point_synthesis.h"
#include "spherelet/core/wavelet_transform.h"
#include "spherelet/store/forest_builder.h"

namespace spherelet {
namespace {

namespace fs = std::filesystem;
using testing_names::basis_on_shape_name;
using testing_names::BasisOnShape;

// Relief-like data with detail at every level, metres.
double relief(const Vec3& p) {
  return 3000 * std::exp(-30 * (p.x - 0.3) * (p.x - 0.3)) + 500 * std::sin(17 * p.y) * p.z -
         800 * std::cos(9 * p.x * p.z);
}

// With the rule spherelet build writes by default unless told otherwise.
std::string forest_file(Basis basis, ShapeKind shape, int level, int band,
                        LiftingIntegrals lifting = BuildOptions{}.lifting) {
  BuildOptions o;
  o.shape = shape;
  o.basis = basis;
  o.lifting = lifting;
  o.level = level;
  o.band = band;
  o.quantum = 0.5;
  const BuiltForest built = build_forest(o, relief);
  const std::string path =
      (fs::temp_directory_path() / ("spherelet-store-synthesis-" + std::string(basis_name(basis)) +
                                    "-" + std::string(shape_name(shape)) + "-" +
                                    std::string(lifting_integrals_name(lifting)) + ".forest"))
          .string();
  std::string error;
  EXPECT_TRUE(write_forest(path, built.header, built.patches, &error)) << error;
  return path;
}

// The reference: the dense forest, transform and coefficients that ForestService used to hold.
struct Dense {
  std::unique_ptr<GeodesicForest> forest;
  std::unique_ptr<WaveletTransform> transform;
  FlatVector<double> c;
  std::unique_ptr<DenseCoefficients> source;
};

Dense dense_of(const ForestStore& store) {
  Dense d;
  d.forest = std::make_unique<GeodesicForest>(store.header().shape, store.header().level);
  d.transform = make_transform(*d.forest, store.header().basis, store.header().lifting);
  std::string error;
  EXPECT_TRUE(load_coefficients(store, *d.forest, d.c, &error)) << error;
  d.source = std::make_unique<DenseCoefficients>(*d.transform, d.c);
  return d;
}

// Random points, the poles, the antimeridian, and vertices of every level with points beside them.
std::vector<LatLon> probe_points(const GeodesicForest& forest, uint32_t seed) {
  std::mt19937 rng(seed);
  const double south = forest.shape().closed() ? -90 : 0;
  std::uniform_real_distribution<double> lat(south, 90), lon(-180, 180);
  std::vector<LatLon> points;
  for (int i = 0; i < 120; ++i) points.push_back({lat(rng), lon(rng)});
  for (double m : {180.0, -180.0, 179.999999999}) points.push_back({12.5, m});
  points.push_back({90, 0});
  points.push_back({-90, 0});
  points.push_back({-45, 10});  // outside the hemisphere
  const auto pos = forest.positions();
  const uint32_t n = forest.vertex_count(forest.level());
  for (uint32_t k = 0; k < n; k += (k < forest.vertex_count(1) ? 1 : 53)) {
    const LatLon at = to_lat_lon(pos[k]);
    points.push_back(at);
    points.push_back({at.lat - 1e-7, at.lon + 1e-7});
  }
  return points;
}

class StoreSynthesisEveryBasis : public ::testing::TestWithParam<BasisOnShape> {
 protected:
  Basis basis() const { return std::get<0>(GetParam()); }
  ShapeKind shape() const { return std::get<1>(GetParam()); }
};

INSTANTIATE_TEST_SUITE_P(Unlifted, StoreSynthesisEveryBasis,
                         ::testing::Combine(::testing::Values(Basis::kLinear, Basis::kQuadratic,
                                                              Basis::kButterfly),
                                            ::testing::ValuesIn(all_shapes())),
                         basis_on_shape_name);
// The lifted ones with the refined local rule (the one spherelet build writes): SynthesisI from
// ids, the weights from lifting_integrals.h's engine on ids.
INSTANTIATE_TEST_SUITE_P(Lifted, StoreSynthesisEveryBasis,
                         ::testing::Combine(::testing::Values(Basis::kLiftedLinear,
                                                              Basis::kLiftedQuadratic,
                                                              Basis::kLiftedButterfly),
                                            ::testing::ValuesIn(all_shapes())),
                         basis_on_shape_name);

TEST_P(StoreSynthesisEveryBasis, ValueEqualsDenseSynthesisAtVerticesAndRandomPoints) {
  const int level = shape() == ShapeKind::kIcosahedron ? 5 : 6;
  std::string error;
  const auto store = ForestStore::open(forest_file(basis(), shape(), level, 2), &error);
  ASSERT_TRUE(store) << error;
  const Dense d = dense_of(*store);
  const StoreSynthesis s(*store);
  const auto points = probe_points(*d.forest, 5);
  std::vector<int> cuts = store->patch_levels();
  cuts.push_back(level);
  cuts.push_back(level - 1);  // not a patch level: part of a band
  int compared = 0;
  for (int cut : cuts) {
    for (const LatLon& p : points) {
      const auto expected = synthesise_at(*d.transform, *d.source, p, cut);
      const auto got = s.value_at(p, cut);
      ASSERT_EQ(got.has_value(), expected.has_value()) << p.lat << " " << p.lon;
      if (!expected) continue;
      ++compared;
      EXPECT_NEAR(*got, *expected, 1e-9 * (1 + std::abs(*expected)))
          << p.lat << " " << p.lon << " cut " << cut;
    }
  }
  EXPECT_GT(compared, 500);
}

TEST(StoreSynthesis, ATinyCacheGivesTheSameValuesAndStaysBounded) {
  for (Basis basis : {Basis::kButterfly, Basis::kLiftedButterfly}) {
    std::string error;
    const auto store = ForestStore::open(forest_file(basis, ShapeKind::kOctahedron, 6, 2), &error);
    ASSERT_TRUE(store) << error;
    const StoreSynthesis big(*store), tiny(*store, 2);
    const Dense d = dense_of(*store);
    for (const LatLon& p : probe_points(*d.forest, 6)) {
      EXPECT_EQ(big.value_at(p, 6), tiny.value_at(p, 6)) << p.lat << " " << p.lon;
    }
    // Two slots hold at most two decoded patches, whatever was asked.
    EXPECT_LT(tiny.gammas().memory_bytes(), big.gammas().memory_bytes());
    EXPECT_GT(tiny.gammas().decoded_count(), big.gammas().decoded_count());
  }
}

// Synthesis is local (section 3.2), lifting included: one point reads the patches on its path
// and their neighbours', a few dozen per patch level at most, not the file. The octahedron of level
// 6 in bands of 2 has 8 + 128 + 2,048 patches.
TEST(StoreSynthesis, APointDecodesAFewPatchesPerPatchLevel) {
  for (Basis basis : {Basis::kButterfly, Basis::kLiftedButterfly}) {
    std::string error;
    const auto store = ForestStore::open(forest_file(basis, ShapeKind::kOctahedron, 6, 2), &error);
    ASSERT_TRUE(store) << error;
    for (const LatLon& p : {LatLon{12.5, 180}, LatLon{90, 0}, LatLon{-33.3, 71.7}}) {
      const StoreSynthesis s(*store);
      ASSERT_TRUE(s.value_at(p, 6));
      EXPECT_GE(s.gammas().decoded_count(), store->patch_levels().size());
      // The update step reads the gammas on the edges around every vertex on the path, a ring
      // wider than the prediction's (section 3.5): more patches, as many per level.
      const size_t per_level = is_lifted(basis) ? 40 : 12;
      EXPECT_LE(s.gammas().decoded_count(), per_level * store->patch_levels().size())
          << basis_name(basis) << " " << p.lat << " " << p.lon;
    }
  }
}

TEST(StoreSynthesis, ConcurrentQueriesAgreeWithSequentialOnes) {
  std::string error;
  const auto store =
      ForestStore::open(forest_file(Basis::kQuadratic, ShapeKind::kIcosahedron, 5, 2), &error);
  ASSERT_TRUE(store) << error;
  const StoreSynthesis s(*store, 8);
  const Dense d = dense_of(*store);
  const auto points = probe_points(*d.forest, 7);
  std::vector<std::optional<double>> expected;
  for (const LatLon& p : points) expected.push_back(s.value_at(p, 5));
  std::vector<std::thread> threads;
  std::vector<int> mismatches(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = 0; i < points.size(); ++i) {
        if (s.value_at(points[i], 5) != expected[i]) ++mismatches[t];
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int m : mismatches) EXPECT_EQ(m, 0);
}

TEST(StoreSynthesis, NonFiniteAndOutsidePointsHaveNoValue) {
  std::string error;
  const auto store =
      ForestStore::open(forest_file(Basis::kLinear, ShapeKind::kHemisphere, 4, 2), &error);
  ASSERT_TRUE(store) << error;
  const StoreSynthesis s(*store);
  EXPECT_FALSE(s.value_at(LatLon{NAN, 10}, 4));
  EXPECT_FALSE(s.value_at(Vec3{0, 0, 0}, 4));
  EXPECT_FALSE(s.value_at(Vec3{INFINITY, 0, 1}, 4));
  EXPECT_FALSE(s.value_at(LatLon{-30, 10}, 4));
  EXPECT_TRUE(s.value_at(LatLon{30, 10}, 4));
  EXPECT_TRUE(s.value_at(Vec3{0.2, 0.1, 3}, 2));
}

TEST(StoreSynthesis, CutLevelOutsideTheForestThrows) {
  std::string error;
  const auto store =
      ForestStore::open(forest_file(Basis::kLinear, ShapeKind::kTetrahedron, 4, 2), &error);
  ASSERT_TRUE(store) << error;
  const StoreSynthesis s(*store);
  EXPECT_THROW(s.value_at(LatLon{1, 2}, -1), std::invalid_argument);
  EXPECT_THROW(s.value_at(LatLon{1, 2}, 5), std::invalid_argument);
  EXPECT_THROW(s.value_at(Vec3{0, 0, 0}, 5), std::invalid_argument);
}

// The paper's rule takes every I_{j,k} from the whole forest down to level L (section 3.5): no
// synthesis from a few patches.
TEST(StoreSynthesis, ConstructionFailsForLiftedBasesWithTheFinestRule) {
  constexpr auto kFinest = LiftingIntegrals::kFinest;
  constexpr auto kLocal = LiftingIntegrals::kLocal;
  EXPECT_FALSE(StoreSynthesis::supports(Basis::kLiftedButterfly, kFinest));
  EXPECT_TRUE(StoreSynthesis::supports(Basis::kLiftedButterfly, kLocal));
  EXPECT_TRUE(StoreSynthesis::supports(Basis::kLiftedQuadratic, LiftingIntegrals::kLocalRefined));
  EXPECT_FALSE(StoreSynthesis::supports(Basis::kBioHaar, kLocal));
  EXPECT_TRUE(StoreSynthesis::supports(Basis::kButterfly, kFinest));
  std::string error;
  const auto store = ForestStore::open(
      forest_file(Basis::kLiftedLinear, ShapeKind::kTetrahedron, 3, 2, kFinest), &error);
  ASSERT_TRUE(store) << error;
  EXPECT_THROW(StoreSynthesis s(*store), std::invalid_argument);
}

// A patch whose count disagrees with its triangle (a file damaged before its checksums were
// computed) is an error when it is read, not a crash or a wrong value.
TEST(StoreGammas, GammaFailsWithAPatchOfTheWrongCount) {
  BuildOptions o;
  o.shape = ShapeKind::kOctahedron;
  o.basis = Basis::kLinear;
  o.level = 4;
  o.band = 2;
  BuiltForest built = build_forest(o, relief);
  auto& entry = built.patches.entries.back().front();  // the first patch of the finest band
  entry.coefficient_count += 1;
  entry.coefficients.push_back(0);  // zero run 0, value 0: one more coefficient
  entry.coefficients.push_back(0);
  const std::string path =
      (fs::temp_directory_path() / "spherelet-store-gammas-bad.forest").string();
  std::string error;
  ASSERT_TRUE(write_forest(path, built.header, built.patches, &error)) << error;
  const auto store = ForestStore::open(path, &error);
  ASSERT_TRUE(store) << error;
  const StoreGammas g(*store);
  const TriangleId patch = TriangleId::from_index(built.patches.patch_levels.back(), 0);
  EXPECT_THROW(g.gamma(patch, 0), std::runtime_error);
}

}  // namespace
}  // namespace spherelet
