#include "spherelet/core/error_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace spherelet {
namespace {

TEST(ErrorNorms, IdenticalFunctionsHaveNoError) {
  const std::vector<double> f = {1, -2, 3}, w = {1, 1, 2};
  const ErrorNorms e = error_norms(f, f, w);
  EXPECT_EQ(e.relative_l1, 0);
  EXPECT_EQ(e.relative_l2, 0);
  EXPECT_EQ(e.max_abs, 0);
}

TEST(ErrorNorms, WeightsCountAsAreas) {
  // f = 1 everywhere, g misses by 1 on a sample of weight 3 out of 4.
  const std::vector<double> f = {1, 1}, g = {1, 2}, w = {1, 3};
  const ErrorNorms e = error_norms(f, g, w);
  EXPECT_DOUBLE_EQ(e.relative_l1, 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(e.relative_l2, std::sqrt(3.0 / 4.0));
  EXPECT_DOUBLE_EQ(e.relative_linf, 1.0);
  EXPECT_DOUBLE_EQ(e.max_abs, 1.0);
  EXPECT_DOUBLE_EQ(e.rms, std::sqrt(3.0 / 4.0));
}

TEST(ErrorNorms, AZeroReferenceGivesInfiniteRelativeErrorsNotNaN) {
  const std::vector<double> f = {0, 0}, g = {0, 1}, w = {1, 1};
  const ErrorNorms e = error_norms(f, g, w);
  EXPECT_TRUE(std::isinf(e.relative_l1));
  EXPECT_FALSE(std::isnan(e.relative_l2));
  EXPECT_EQ(error_norms(f, f, w).relative_l1, 0);
}

}  // namespace
}  // namespace spherelet
