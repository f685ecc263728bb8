#include "spherelet/core/wavelet_transform.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <type_traits>
#include <vector>

#include "param_names.h"
#include "spherelet/core/quadrature.h"

namespace spherelet {
namespace {

using testing_names::basis_on_shape_name;
using testing_names::BasisOnShape;

class EveryBasisOnEveryShape : public ::testing::TestWithParam<BasisOnShape> {
 protected:
  Basis basis() const { return std::get<0>(GetParam()); }
  ShapeKind shape() const { return std::get<1>(GetParam()); }
};

INSTANTIATE_TEST_SUITE_P(All, EveryBasisOnEveryShape,
                         ::testing::Combine(::testing::ValuesIn(all_bases()),
                                            ::testing::ValuesIn(all_shapes())),
                         basis_on_shape_name);

FlatVector<double> random_values(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1000, 1000);
  FlatVector<double> c(n);
  for (double& x : c) x = u(rng);
  return c;
}

double max_abs(std::span<const double> c) {
  double m = 0;
  for (double x : c) m = std::max(m, std::abs(x));
  return m;
}

TEST_P(EveryBasisOnEveryShape, PerfectReconstructionOfRandomData) {
  const int level = 5;
  const GeodesicForest forest(shape(), level);
  const auto t = make_transform(forest, basis());
  const FlatVector<double> input = random_values(t->coefficient_count(level), 42);
  FlatVector<double> c = input;
  t->analyse(c, level);
  if (basis() != Basis::kLazy) {
    EXPECT_NE(c, input) << "analysis must compute something";
  }
  t->synthesise(c, 0, level);
  double error = 0;
  for (size_t k = 0; k < c.size(); ++k) error = std::max(error, std::abs(c[k] - input[k]));
  EXPECT_LE(error / max_abs(input), 1e-12);
}

TEST_P(EveryBasisOnEveryShape, PartialTransformsBetweenAnyTwoLevelsInvertEachOther) {
  const int level = 4;
  const GeodesicForest forest(shape(), level);
  const auto t = make_transform(forest, basis());
  const FlatVector<double> input = random_values(t->coefficient_count(level), 7);
  FlatVector<double> full = input;
  t->analyse(full, level);
  FlatVector<double> staged = input;
  t->analyse(staged, level, 2);  // two levels at a time give the same coefficients
  t->analyse(staged, 2, 0);
  for (size_t k = 0; k < full.size(); ++k) EXPECT_NEAR(staged[k], full[k], 1e-9);
  t->synthesise(staged, 0, 3);
  t->synthesise(staged, 3, level);
  for (size_t k = 0; k < input.size(); ++k) EXPECT_NEAR(staged[k], input[k], 1e-9);
}

TEST_P(EveryBasisOnEveryShape, ConstantsGiveZeroWaveletCoefficients) {
  const int level = 5;
  const GeodesicForest forest(shape(), level);
  const auto t = make_transform(forest, basis());
  FlatVector<double> c(t->coefficient_count(level), 123.0);
  t->analyse(c, level);
  const std::span<const double> gamma = std::span<const double>(c).subspan(t->coefficient_count(0));
  if (basis() == Basis::kLazy) {
    // The Lazy wavelet only subsamples (section 3.3): its gammas are the samples themselves.
    for (double g : gamma) EXPECT_EQ(g, 123.0);
    return;
  }
  EXPECT_LT(max_abs(gamma), 1e-10 * 123);
  // The coarse scaling coefficients keep the constant.
  for (size_t k = 0; k < t->coefficient_count(0); ++k) EXPECT_NEAR(c[k], 123.0, 1e-9);
}

static_assert(!std::is_copy_constructible_v<WaveletTransform>);
static_assert(!std::is_copy_assignable_v<WaveletTransform>);

TEST(WaveletTransform, OneTransformServesSeveralThreadsAtOnce) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 5);
  for (Basis b : {Basis::kLiftedButterfly, Basis::kLiftedBioHaar}) {
    const auto t = make_transform(forest, b);
    std::vector<FlatVector<double>> expected, actual;
    for (uint32_t seed = 0; seed < 4; ++seed) {
      expected.push_back(random_values(t->coefficient_count(5), seed));
      t->analyse(expected.back(), 5);
      actual.push_back(random_values(t->coefficient_count(5), seed));
    }
    std::vector<std::thread> threads;
    for (auto& a : actual) {
      threads.emplace_back([&t, &a] {
        for (int r = 0; r < 20; ++r) {
          t->analyse(a, 5);
          t->synthesise(a, 0, 5);
        }
        t->analyse(a, 5);
      });
    }
    for (auto& th : threads) th.join();
    for (size_t i = 0; i < actual.size(); ++i) {
      for (size_t k = 0; k < actual[i].size(); ++k) {
        ASSERT_NEAR(actual[i][k], expected[i][k], 1e-9) << basis_name(b);
      }
    }
  }
}

TEST(WaveletTransform, RefusesLevelsOutsideTheForestAndShortArrays) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 3);
  const auto t = make_transform(forest, Basis::kButterfly);
  FlatVector<double> c(t->coefficient_count(3), 0.0);
  EXPECT_THROW(t->analyse(c, 4), std::invalid_argument);
  EXPECT_THROW(t->analyse(c, 3, -1), std::invalid_argument);
  EXPECT_THROW(t->synthesise(c, 2, 1), std::invalid_argument);
  EXPECT_THROW(t->analyse(std::span<double>(c).first(10), 3), std::invalid_argument);
  EXPECT_NO_THROW(t->analyse(std::span<double>(c).first(t->coefficient_count(2)), 2));
}

TEST(WaveletTransform, CoefficientCountsFollowTheFamily) {
  const GeodesicForest forest(ShapeKind::kTetrahedron, 3);
  EXPECT_EQ(make_transform(forest, Basis::kButterfly)->coefficient_count(3),
            forest.vertex_count(3));
  EXPECT_EQ(make_transform(forest, Basis::kBioHaar)->coefficient_count(3), forest.face_count(3));
}

double mean_abs(std::span<const double> c) {
  double s = 0;
  for (double x : c) s += std::abs(x);
  return s / static_cast<double>(c.size());
}

TEST(WaveletTransform, SmoothFunctionsHaveGammasThatShrinkLevelByLevel) {
  // For a smooth f the mean |gamma| falls by about 4 per level. Butterfly predicts better than
  // Linear on average; its maximum is not smaller, because the paper's unmodified weights do
  // not reproduce linear functions around the icosahedron's twelve valence-5 vertices.
  const int level = 7;
  const GeodesicForest forest(ShapeKind::kIcosahedron, level);
  const auto f = [](const Vec3& p) { return std::sin(3 * p.x) * std::cos(2 * p.y) + p.z; };
  double finest[2];
  int i = 0;
  for (Basis b : {Basis::kLinear, Basis::kButterfly}) {
    const auto t = make_transform(forest, b);
    auto c = sample_vertices(forest, level, f);
    t->analyse(c, level);
    const std::span<const double> all(c);
    auto gammas = [&](int j) {
      return all.subspan(forest.vertex_count(j),
                         forest.vertex_count(j + 1) - forest.vertex_count(j));
    };
    for (int j = 4; j < level; ++j) {
      EXPECT_LT(mean_abs(gammas(j)), mean_abs(gammas(j - 1)) / 3) << basis_name(b) << " " << j;
    }
    finest[i++] = mean_abs(gammas(level - 1));
  }
  EXPECT_LT(finest[1], finest[0] / 2);
}

}  // namespace
}  // namespace spherelet
