#include "spherelet/ingest/raster_layers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "raster_grid.h"
#include "spherelet/ingest/raster_samples.h"

namespace spherelet::ingest {
namespace {

// A pixel-registered grid of `value` with `width` x `height` samples spaced d degrees, its
// north-west corner at (north, west).
Raster grid(double west, double north, double d, int width, int height, double value) {
  Raster r = grid_raster(west, north, d, width, height, [value](double, double) { return value; });
  r.description = "grid of " + std::to_string(value);
  return r;
}

// The earth at 1 degree, 0 everywhere.
Raster base() {
  return grid(-180, 90, 1, 360, 180, 0);
}

// 100 at 0.1 degree over 10..20 E, 40..50 N, with a hole of 20 x 20 samples (44.05..45.95 N,
// 14.05..15.95 E at their centres) in its middle.
constexpr int kHole0 = 40, kHole1 = 60;  // rows and columns [kHole0, kHole1)
Raster overlay_with_hole() {
  Raster r = grid(10, 50, 0.1, 100, 100, 100);
  for (int row = kHole0; row < kHole1; ++row) {
    for (int col = kHole0; col < kHole1; ++col) r.values[row * 100 + col] = std::nan("");
  }
  r.description = "overlay";
  return r;
}

// The chessboard distance from sample (row, col) of a 100 x 100 overlay to the nearest sample
// it lacks, by brute force: beyond its edge, or in the hole.
int distance(int row, int col, bool hole) {
  int d = std::min({row + 1, col + 1, 100 - row, 100 - col});
  if (!hole) return d;
  auto gap = [](int x) { return x < kHole0 ? kHole0 - x : (x >= kHole1 ? x - kHole1 + 1 : 0); };
  return std::min(d, std::max(gap(row), gap(col)));
}

// The overlay's weight at a sample: 0 within 1 sample of what it lacks, 1 from F + 1 = 11 in
// (a 1-degree base over 0.1-degree samples: a feather of 10).
double weight(int row, int col, bool hole) {
  const double t = std::clamp((distance(row, col, hole) - 1) / 10.0, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

TEST(RasterLayers, TheFinerWinsWhereItHasDataAndTheBaseShowsElsewhere) {
  std::vector<Raster> o;
  o.push_back(overlay_with_hole());
  const RasterLayers layers(base(), std::move(o));
  ASSERT_EQ(layers.overlays().size(), 1u);
  EXPECT_EQ(layers.overlays()[0].feather, 10);
  EXPECT_NEAR(layers.at({42, 12}), 100.0, 1e-9);
  EXPECT_NEAR(layers.at({48.5, 18.5}), 100.0, 1e-9);
  EXPECT_EQ(layers.at({30, 0}), 0.0);
  EXPECT_EQ(layers.at({45, 15}), 0.0);  // the hole shows the base, not an invented value
  EXPECT_EQ(layers.at({50.5, 15}), 0.0);
  size_t winning = 0;
  for (int row = 0; row < 100; ++row) {
    for (int col = 0; col < 100; ++col) winning += weight(row, col, true) == 1.0;
  }
  EXPECT_EQ(layers.overlays()[0].winning, winning);
  EXPECT_NEAR(layers.overlays()[0].west, 10.05, 1e-12);
  EXPECT_NEAR(layers.overlays()[0].north, 49.95, 1e-12);
  EXPECT_NE(layers.description().find("overlay (feathered over 10 samples)"), std::string::npos);
}

// Across the overlay's edge and into its hole the surface rises from the base's 0 to the
// overlay's 100 without a step: each 0.001 degree changes it by at most the feather's steepest
// slope (1.5 x 100 over 10 samples of 0.1 degree), and it is the brute-force weight at each sample.
TEST(RasterLayers, FeatheredWithoutASeam) {
  std::vector<Raster> o;
  o.push_back(overlay_with_hole());
  const RasterLayers layers(base(), std::move(o));
  const double lat = 47.05;  // sample row 29, far from the hole's rows
  double previous = layers.at({lat, 9});
  double steepest = 0;
  for (int i = 1; i <= 13000; ++i) {  // 9 E to 22 E
    const double v = layers.at({lat, 9 + i * 0.001});
    ASSERT_GE(v, 0.0);
    ASSERT_LE(v, 100.0);
    steepest = std::max(steepest, std::abs(v - previous));
    previous = v;
  }
  EXPECT_LE(steepest, 1.5 * 100 / 10 / 0.1 * 0.001 * 1.01);
  EXPECT_GT(steepest, 0.1);  // it does rise
  for (int col = 0; col < 100; ++col) {
    EXPECT_NEAR(layers.at({lat, 10.05 + col * 0.1}), 100 * weight(29, col, true), 1e-9) << col;
  }
  // Down through the hole's middle column: out of the overlay's data and back.
  for (int row = 0; row < 100; ++row) {
    EXPECT_NEAR(layers.at({49.95 - row * 0.1, 15.05}), 100 * weight(row, 50, true), 1e-9) << row;
  }
}

// The samples are the overlay's where it reaches (with the surface's value there), the base's
// elsewhere: in the overlay's box, only the four base samples in its hole.
TEST(RasterLayers, SamplesAreTheFinersWhereItReachesAndTheBasesElsewhere) {
  std::vector<Raster> o;
  o.push_back(overlay_with_hole());
  const RasterLayers layers(base(), std::move(o));
  ASSERT_EQ(layers.row_count(), 180u + 100u);
  std::vector<SourceSample> row;
  double w = 0;
  std::vector<std::pair<double, double>> base_in_box;
  size_t base_samples = 0;
  for (size_t r = 0; r < 180; ++r) {
    layers.row(r, row, w);
    base_samples += row.size();
    for (const SourceSample& s : row) {
      EXPECT_EQ(s.value, 0.0);
      if (s.at.lat > 40 && s.at.lat < 50 && s.at.lon > 10 && s.at.lon < 20)
        base_in_box.emplace_back(s.at.lat, s.at.lon);
    }
  }
  const std::vector<std::pair<double, double>> hole{
      {44.5, 14.5}, {44.5, 15.5}, {45.5, 14.5}, {45.5, 15.5}};
  std::sort(base_in_box.begin(), base_in_box.end());
  EXPECT_EQ(base_in_box, hole);
  EXPECT_EQ(base_samples, 360u * 180u - 100u + 4u);
  size_t overlay_samples = 0, expected = 0;
  for (int r = 0; r < 100; ++r) {
    layers.row(180 + static_cast<size_t>(r), row, w);
    const double lat = 49.95 - r * 0.1;
    EXPECT_NEAR(w, std::cos(lat * std::numbers::pi / 180) * 0.01, 1e-12);
    overlay_samples += row.size();
    for (int col = 0; col < 100; ++col) expected += weight(r, col, true) > 0;
    for (const SourceSample& s : row) {
      const int col = static_cast<int>(std::lround((s.at.lon - 10.05) / 0.1));
      ASSERT_GT(weight(r, col, true), 0.0);
      EXPECT_NEAR(s.value, 100 * weight(r, col, true), 1e-9);
    }
  }
  EXPECT_EQ(overlay_samples, expected);
  EXPECT_EQ(expected, 10000u - 396u - 484u);  // less its outer ring, the hole and its ring
}

TEST(RasterLayers, OfTwoOverlaysTheFinerWinsAndOfTwoAsFineTheLater) {
  std::vector<Raster> o;
  o.push_back(grid(14, 46, 0.05, 40, 40, 200));  // finer, given first
  o.push_back(grid(10, 50, 0.1, 100, 100, 100));
  o.push_back(grid(16, 48, 0.1, 30, 30, 300));  // as fine as the second, given after it
  const RasterLayers layers(base(), std::move(o));
  EXPECT_NEAR(layers.at({45, 15}), 200.0, 1e-9);
  EXPECT_NEAR(layers.at({46.5, 17.5}), 300.0, 1e-9);
  EXPECT_NEAR(layers.at({42, 12}), 100.0, 1e-9);
  EXPECT_EQ(layers.overlays().back().description, "grid of 200.000000");
}

// A finer overlay drawn over a coarser one blends into it, not into the base: in the finer's
// feather the surface is (1 - w) 100 + w 200 where the coarser wins outright; and the coarser's
// samples that the finer reaches are not sources, the finer's are.
TEST(RasterLayers, AFinerOverlayFeathersIntoTheOneBeneathAndTakesOverItsSamples) {
  std::vector<Raster> o;
  o.push_back(grid(10, 50, 0.1, 100, 100, 100));  // A: 10..20 E, 40..50 N
  o.push_back(grid(14, 46, 0.05, 40, 40, 200));   // B: 14..16 E, 44..46 N, feather 10
  const RasterLayers layers(base(), std::move(o));
  ASSERT_EQ(layers.overlays()[1].feather, 10);
  // B's sample (row 20, column c) is at 45.975 - 1.0 = 44.975 N, 14.025 + 0.05 c E.
  for (int c = 0; c < 40; ++c) {
    const int d = std::min({c + 1, 40 - c, 21, 20});  // its chessboard distance to B's edges
    const double t = std::clamp((d - 1) / 10.0, 0.0, 1.0), w = t * t * (3 - 2 * t);
    EXPECT_NEAR(layers.at({44.975, 14.025 + 0.05 * c}), (1 - w) * 100 + w * 200, 1e-9) << c;
  }
  std::vector<SourceSample> row;
  double weight = 0;
  size_t a_in_b = 0, b_samples = 0;
  for (size_t r = 180; r < 180 + 100; ++r) {  // A's rows
    layers.row(r, row, weight);
    for (const SourceSample& x : row) {
      a_in_b += x.at.lat > 44.05 && x.at.lat < 45.95 && x.at.lon > 14.05 && x.at.lon < 15.95;
    }
  }
  for (size_t r = 280; r < 280 + 40; ++r) {  // B's rows
    layers.row(r, row, weight);
    b_samples += row.size();
    for (const SourceSample& x : row) EXPECT_GE(x.value, 100.0);
  }
  EXPECT_EQ(a_in_b, 0u);
  EXPECT_EQ(b_samples, 38u * 38u);  // all but its outer ring
}

// An overlay round the whole parallel that reaches a pole goes on beyond its pole row (no edge
// there), so that it wins at the pole; its other edge still fades into the base.
TEST(RasterLayers, AnOverlayRoundThePoleWinsAtThePole) {
  std::vector<Raster> o;
  o.push_back(grid(-180, 90, 0.5, 720, 20, 100));  // 80..90 N, every longitude
  ASSERT_TRUE(o[0].wraps);
  const RasterLayers layers(base(), std::move(o));
  EXPECT_NEAR(layers.at({89.75, 33}), 100.0, 1e-9);
  EXPECT_NEAR(layers.at({90, -120}), 100.0, 1e-9);
  EXPECT_NEAR(layers.at({90, 60}), 100.0, 1e-9);
  EXPECT_EQ(layers.at({80.25, 33}), 0.0);  // its southern ring
  EXPECT_EQ(layers.overlays()[0].winning, 720u * (20u - 2u));
}

TEST(RasterLayers, WithoutOverlaysItIsTheBaseRasterAndItsSamples) {
  Raster b = base();
  for (size_t i = 0; i < b.values.size(); ++i) b.values[i] = static_cast<double>(i % 977);
  const Raster copy = b;
  const RasterLayers layers(std::move(b), {});
  const RasterSamples reference(copy);
  ASSERT_EQ(layers.row_count(), reference.row_count());
  std::vector<SourceSample> mine, theirs;
  double w1 = 0, w2 = 0;
  for (size_t r = 0; r < reference.row_count(); ++r) {
    layers.row(r, mine, w1);
    reference.row(r, theirs, w2);
    ASSERT_EQ(w1, w2);
    ASSERT_EQ(mine.size(), theirs.size());
    for (size_t k = 0; k < mine.size(); ++k) {
      ASSERT_EQ(mine[k].value, theirs[k].value);
      ASSERT_EQ(mine[k].at.lat, theirs[k].at.lat);
      ASSERT_EQ(mine[k].at.lon, theirs[k].at.lon);
    }
  }
  EXPECT_EQ(layers.description(), copy.description);
}

template <typename F>
std::string refusal(F make) {
  try {
    make();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RasterLayers, RefusesWhatCannotBeLayeredNamingTheRaster) {
  EXPECT_NE(refusal([] {
              RasterLayers(grid(0, 50, 0.1, 10, 10, 1), {});
            }).find("does not cover the whole sphere"),
            std::string::npos);
  auto with = [](Raster o) {
    o.description = "that.tif";
    std::vector<Raster> v;
    v.push_back(std::move(o));
    return refusal([&] { RasterLayers(base(), std::move(v)); });
  };
  const std::string coarse = with(grid(0, 50, 2, 10, 10, 1));
  EXPECT_NE(coarse.find("that.tif is coarser"), std::string::npos) << coarse;
  EXPECT_NE(with(grid(0, 50, 0.1, 2, 10, 1)).find("that.tif is smaller than 3 x 3"),
            std::string::npos);
  Raster mars = grid(0, 50, 0.1, 10, 10, 1);
  mars.body = Body{"Mars", 3389500};
  Raster earth_base = base();
  earth_base.body = Body{"Earth", 6371008.8};
  std::vector<Raster> v;
  v.push_back(std::move(mars));
  const std::string other = refusal([&] { RasterLayers(std::move(earth_base), std::move(v)); });
  EXPECT_NE(other.find("lies on Mars, the raster beneath on Earth"), std::string::npos) << other;
}

}  // namespace
}  // namespace spherelet::ingest
