#include "spherelet/experiments/sqrt_abs.h"

#include <gtest/gtest.h>

namespace spherelet::experiments {
namespace {

TEST(SqrtAbs, LiftedLinearNeedsFarFewerCoefficientsForTheSameError) {
  // Figure 10: about a third. Ours, at level 6: between 0.3 and 0.6 at every error both reach.
  const SqrtAbsResult r = run_sqrt_abs(ShapeKind::kIcosahedron, 6, 14);
  ASSERT_GE(r.ratios.size(), 3u);
  for (const auto& ratio : r.ratios) {
    EXPECT_LT(ratio.lifted / ratio.linear, 0.6) << "at relative l1 " << ratio.relative_l1;
    EXPECT_GT(ratio.lifted / ratio.linear, 0.1) << "at relative l1 " << ratio.relative_l1;
  }
  EXPECT_EQ(r.points.size(), 2u * 15u);
}

}  // namespace
}  // namespace spherelet::experiments
