#include "spherelet/core/hole_mask.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace spherelet {
namespace {

// A 0.1-degree grid over 10..20 E, 40..50 N (north up) with random holes: whether a point is in
// one agrees, at random points and right at the cells' edges, with the nearest sample found here
// by brute force; the ranges are the flags' runs.
TEST(HoleMask, APointIsInAHoleWhenItsNearestSampleIs) {
  const HoleMask::Grid g{10.05, 49.95, 0.1, -0.1, 100, 100};
  std::mt19937 rng(3);
  std::vector<bool> holes(100 * 100);
  size_t count = 0;
  for (size_t i = 0; i < holes.size(); ++i) {
    holes[i] = (i / 100 > 30 && i / 100 < 60 && i % 100 > 20 && i % 100 < 45) || rng() % 50 == 0;
    count += holes[i];
  }
  const HoleMask m(g, holes);
  EXPECT_EQ(m.hole_count(), count);
  size_t in_ranges = 0;
  for (int r = 0; r < 100; ++r) {
    for (const auto& [b, e] : m.row(r)) {
      for (uint32_t c = b; c < e; ++c) EXPECT_TRUE(holes[r * 100 + c]);
      in_ranges += e - b;
    }
  }
  EXPECT_EQ(in_ranges, count);
  std::uniform_real_distribution<double> lat(39.9, 50.1), lon(9.9, 20.1);
  int inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const LatLon p{lat(rng), lon(rng)};
    int best_r = -1, best_c = -1;
    double best = 1e9;
    for (int r = 0; r < 100; ++r) {
      for (int c = 0; c < 100; ++c) {
        const double d =
            std::max(std::abs(p.lat - (49.95 - 0.1 * r)), std::abs(p.lon - (10.05 + 0.1 * c)));
        if (d < best) best = d, best_r = r, best_c = c;
      }
    }
    const bool expected = best <= 0.05 + 1e-12 && holes[best_r * 100 + best_c];
    if (std::abs(best - 0.05) < 1e-9) continue;  // on a cell's edge: either neighbour
    EXPECT_EQ(m.hole_at(p), expected) << p.lat << ", " << p.lon;
    inside += expected;
  }
  EXPECT_GT(inside, 1000);
  // Longitudes by whole turns, and nothing beyond the grid.
  EXPECT_EQ(m.hole_at({45.0, 13.0}), m.hole_at({45.0, 13.0 - 360}));
  EXPECT_FALSE(m.hole_at({45, 25}));
  EXPECT_FALSE(m.hole_at({60, 15}));
}

TEST(HoleMask, RowsFromAFileAreCheckedBeforeTheyAreTrusted) {
  const HoleMask::Grid g{0.5, 9.5, 1, -1, 10, 2};
  std::string error;
  const auto ok = HoleMask::from_rows(g, {{{1, 3}, {5, 10}}, {}}, &error);
  ASSERT_TRUE(ok) << error;
  EXPECT_EQ(ok->hole_count(), 7u);
  EXPECT_TRUE(ok->hole_at({9.5, 2.5}));
  EXPECT_FALSE(ok->hole_at({9.5, 3.5}));
  const std::vector<std::vector<HoleMask::Ranges>> bad = {
      {{{3, 1}}, {}},          // empty range
      {{{1, 3}, {2, 5}}, {}},  // overlapping
      {{{5, 6}, {1, 2}}, {}},  // unsorted
      {{{8, 11}}, {}},         // beyond the width
      {{}},                    // a row missing
  };
  for (const auto& rows : bad) {
    error.clear();
    EXPECT_FALSE(HoleMask::from_rows(g, rows, &error));
    EXPECT_NE(error.find("hole mask"), std::string::npos) << error;
  }
  EXPECT_FALSE(HoleMask::from_rows({0, 0, 0, -1, 10, 2}, {{}, {}}, &error));
  EXPECT_FALSE(HoleMask::from_rows({0, 0, 1, std::nan(""), 10, 2}, {{}, {}}, &error));
}

}  // namespace
}  // namespace spherelet
