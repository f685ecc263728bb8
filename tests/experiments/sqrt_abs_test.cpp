#include "spherelet/experiments/sqrt_abs.h"

#include <gtest/gtest.h>

namespace spherelet::experiments {
namespace {

TEST(SqrtAbs, LiftedLinearNeedsFarFewerCoefficientsForTheSameError) {
  // Figure 10: for the same relative l1 error, lifted Linear needs "about a third" of Linear's
  // coefficients. Measured here at level 6 (icosahedron, error at level 7; 2026-12-18), lifted /
  // linear: 0.325 at l1 3e-2, 0.352 at 1e-2, 0.444 at 3e-3, 0.469 at 1e-3 (3e-4 is out of reach).
  // The two finer points sit near level 6's floor, where the lifted curve flattens first: at
  // level 8 the same points are 0.35-0.38 (docs/paper-results.md). So the coarse points, away
  // from the floor, are held to [0.28, 0.40] around a third, and every point to [0.25, 0.55].
  // A lifting that stopped paying (the ratio towards 1), or whose share rose by a seventh at the
  // coarse points, fails; the old check, (0.1, 0.6), let the share nearly double. The margins
  // (about 14 % below and above the coarse figures, 17 % above the finest) leave room for
  // round-off between compilers and builds.
  const SqrtAbsResult r = run_sqrt_abs(ShapeKind::kIcosahedron, 6, 14);
  ASSERT_GE(r.ratios.size(), 3u);
  int coarse = 0;
  for (const auto& ratio : r.ratios) {
    const double share = ratio.lifted / ratio.linear;
    EXPECT_LE(share, 0.55) << "at relative l1 " << ratio.relative_l1;
    EXPECT_GE(share, 0.25) << "at relative l1 " << ratio.relative_l1;
    if (ratio.relative_l1 >= 1e-2) {
      ++coarse;
      EXPECT_LE(share, 0.40) << "at relative l1 " << ratio.relative_l1;
      EXPECT_GE(share, 0.28) << "at relative l1 " << ratio.relative_l1;
    }
  }
  EXPECT_EQ(coarse, 2) << "both curves reach relative l1 3e-2 and 1e-2";
  EXPECT_EQ(r.points.size(), 2u * 15u);
}

}  // namespace
}  // namespace spherelet::experiments
