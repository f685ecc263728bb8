#include "build_progress.h"

#include <gtest/gtest.h>

#include "spherelet/store/forest_builder.h"

namespace spherelet::cli {
namespace {

// The shares rise with the stages, from 0 at the first; a build without --tolerance has no
// refinement stages and reaches "writing" at a larger share of its (shorter) whole.
TEST(BuildShareBefore, RisesStageByStageAndLeavesOutWhatIsNotRun) {
  const char* stages[] = {"reading the raster",
                          "subdividing",
                          "sampling",
                          "analysing",
                          "cutting patches",
                          "bounding",
                          "synthesising",
                          "measuring against the source",
                          "writing",
                          "done"};
  double last = -1;
  for (const char* s : stages) {
    const double share = build_share_before(s, false);
    EXPECT_GT(share, last) << s;
    EXPECT_LT(share, 1.0 + 1e-12) << s;
    last = share;
  }
  EXPECT_EQ(build_share_before("reading the raster", true), 0);
  EXPECT_DOUBLE_EQ(build_share_before("done", true), 1);
  EXPECT_DOUBLE_EQ(build_share_before("done", false), 1);
  // The refinement is most of a refined build: its stages come after three tenths of it.
  const double refine = build_share_before("refining below the base level", true);
  EXPECT_GT(refine, 0.3);
  EXPECT_LT(refine, 0.45);
  EXPECT_LT(build_share_before("writing", false), 1);
  EXPECT_GT(build_share_before("writing", true), build_share_before("cutting deep patches", true));
  EXPECT_EQ(build_share_before("no such stage", true), 0);
}

// A stage ends where the next begins; the last ends the whole.
TEST(BuildShareAfter, IsTheNextStagesShareBefore) {
  for (const bool refined : {false, true}) {
    EXPECT_DOUBLE_EQ(build_share_after("reading the raster", refined),
                     build_share_before("subdividing", refined));
    EXPECT_DOUBLE_EQ(build_share_after("writing", refined), 1);
  }
  EXPECT_DOUBLE_EQ(build_share_after("refining below the base level", true),
                   build_share_before("bounding the base's faces against the deep levels", true));
  EXPECT_GT(build_share_after("refining below the base level", true),
            build_share_before("refining below the base level", true) + 0.4);
  EXPECT_EQ(build_share_after("no such stage", true), 0);
}

// Every stage build_forest tells has a cost of its own in the table (none counts as free).
TEST(BuildShareAfter, EveryStageOfTheBuilderWeighs) {
  for (const char* s : {build_stage::kSubdividing, build_stage::kSampling, build_stage::kAnalysing,
                        build_stage::kCuttingPatches, build_stage::kBounding,
                        build_stage::kSynthesising, build_stage::kMeasuring, build_stage::kRefining,
                        build_stage::kBoundingDeep, build_stage::kCuttingDeepPatches}) {
    EXPECT_GT(build_share_after(s, true), build_share_before(s, true)) << s;
  }
}

TEST(SecondsLeft, ScalesTheElapsedTimeByTheShareLeft) {
  EXPECT_DOUBLE_EQ(seconds_left(10, 0.25), 30);
  EXPECT_DOUBLE_EQ(seconds_left(10, 1), 0);
  EXPECT_LT(seconds_left(10, 0), 0);  // unknown before anything is done
}

}  // namespace
}  // namespace spherelet::cli
