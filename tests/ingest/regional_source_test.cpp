#include "spherelet/ingest/regional_source.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "raster_grid.h"
#include "spherelet/ingest/raster_samples.h"

namespace spherelet::ingest {
namespace {

template <class F>
Raster grid(double west, double north, double d, int width, int height, F f) {
  return grid_raster(west, north, d, width, height, f);
}

// 10..20 E, 40..50 N at 0.1 degree: a slope rising 10 per degree east and 1 per degree north.
Raster alps() {
  return grid(10, 50, 0.1, 100, 100, [](double lat, double lon) { return 10 * lon + lat; });
}

// The angle between two points, in degrees, computed here from their unit vectors.
double degrees_between(LatLon a, LatLon b) {
  const Vec3 u = to_unit_vector(a), v = to_unit_vector(b);
  return std::acos(std::clamp(dot(u, v), -1.0, 1.0)) / kDegree;
}

TEST(RegionalSource, TheFootprintIsTheBoxOfTheSampleCentres) {
  const RegionalSource s(alps());
  EXPECT_NEAR(s.footprint().west, 10.05, 1e-12);
  EXPECT_NEAR(s.footprint().east, 19.95, 1e-12);
  EXPECT_NEAR(s.footprint().south, 40.05, 1e-12);
  EXPECT_NEAR(s.footprint().north, 49.95, 1e-12);
  // Across the antimeridian: 175 E to 175 W, west > east.
  const RegionalSource fiji(grid(175, -10, 1, 10, 5, [](double, double) { return 1.0; }));
  EXPECT_NEAR(fiji.footprint().west, 175.5, 1e-12);
  EXPECT_NEAR(fiji.footprint().east, -175.5, 1e-12);
  EXPECT_TRUE(fiji.footprint().contains({-12, 180}));
  // A band round the whole parallel spans every longitude.
  const RegionalSource band(grid(-180, 60, 1, 360, 30, [](double, double) { return 1.0; }));
  EXPECT_EQ(band.footprint().west, -180);
  EXPECT_EQ(band.footprint().east, 180);
  EXPECT_NEAR(band.footprint().north, 59.5, 1e-12);
}

// Inside the footprint, the raster's bilinear surface (here a plane, so exactly it); its samples
// are the raster's own, row for row.
TEST(RegionalSource, InsideItIsTheRastersSurfaceAndItsSamplesAreTheRasters) {
  const Raster r = alps();
  const RegionalSource s(alps());
  for (double lat = 40.05; lat <= 49.95; lat += 0.37) {
    for (double lon = 10.05; lon <= 19.95; lon += 0.41) {
      ASSERT_NEAR(s.at({lat, lon}), 10 * lon + lat, 1e-9) << lat << ", " << lon;
    }
  }
  const RasterSamples plain(r);
  ASSERT_EQ(s.row_count(), plain.row_count());
  std::vector<SourceSample> a, b;
  double wa = 0, wb = 0;
  for (size_t row : {size_t{0}, size_t{57}, size_t{99}}) {
    s.row(row, a, wa);
    plain.row(row, b, wb);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(wa, wb);
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].value, b[i].value);
  }
}

// Beyond it: the nearest edge value, fading by a smoothstep of the distance (computed here) to
// the raster's mean, which it is from the margin on. No step anywhere: along rays out of the
// footprint, and round it, neighbouring points 0.001 degree apart differ by at most the fade's
// steepest slope (1.5 times the largest edge-to-mean difference over the margin) plus the
// plane's own (10 per degree of longitude, over cos 51 degrees per degree of arc).
TEST(RegionalSource, BeyondItTheEdgeFadesToTheMeanWithoutAStep) {
  const RegionalSource s(alps());
  const double mean = 10 * 15 + 45;  // the plane's mean over its symmetric samples
  EXPECT_NEAR(s.mean(), mean, 1e-9);
  EXPECT_NEAR(s.margin(), 0.25 * 9.9, 1e-12);
  const double m = s.margin();
  auto smooth = [](double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3 - 2 * x);
  };
  // Beyond the columns, the two edges' values at the clamped latitude, blended across the gap
  // (350.1 degrees of longitude) by where the point lies in it, fading with the distance to the
  // nearer edge point.
  auto beyond = [&](LatLon p, double lat) {
    const double into = std::fmod(p.lon - 19.95 + 720, 360.0) / (360 - 9.9);
    const double edge = (1 - smooth(into)) * (10 * 19.95 + lat) + smooth(into) * (10 * 10.05 + lat);
    const double d = std::min(degrees_between(p, {lat, 19.95}), degrees_between(p, {lat, 10.05}));
    return mean + (edge - mean) * smooth(1 - d / m);
  };
  // Due east of the east edge, at 45 N: nearly the edge value (10 * 19.95 + 45), fading.
  for (double d : {0.0, 0.3, 1.0, 2.0}) {
    const LatLon p{45, 19.95 + d / std::cos(45 * kDegree)};
    EXPECT_NEAR(s.at(p), beyond(p, 45), 1e-6) << d;
    EXPECT_NEAR(s.at(p), mean + (10 * 19.95 + 45 - mean) * smooth(1 - d / m), 0.02) << d;
  }
  EXPECT_EQ(s.at({45, 40}), s.mean());
  EXPECT_EQ(s.at({-45, -100}), s.mean());
  EXPECT_EQ(s.at({90, 0}), s.mean());
  // North-west of the north-west corner: nearly that corner's value, fading.
  const LatLon nw{50.5, 9.5};
  EXPECT_NEAR(s.at(nw), beyond(nw, 49.95), 1e-6);
  // Continuity: round a ring 0.5 degree outside the footprint and across its edge.
  const double slope = 1.5 * (10 * 19.95 + 49.95 - mean) / m + 10 / std::cos(51 * kDegree) + 1;
  double worst = 0;
  auto walk = [&](LatLon a, LatLon b) {
    const int n = 20000;
    double last = s.at(a);
    for (int i = 1; i <= n; ++i) {
      const LatLon p{a.lat + (b.lat - a.lat) * i / n, a.lon + (b.lon - a.lon) * i / n};
      const double v = s.at(p), step = degrees_between(p, {a.lat + (b.lat - a.lat) * (i - 1) / n,
                                                           a.lon + (b.lon - a.lon) * (i - 1) / n});
      worst = std::max(worst, std::abs(v - last) / std::max(step, 1e-12));
      last = v;
    }
  };
  walk({39.5, 9.5}, {50.5, 9.5});
  walk({50.5, 9.5}, {50.5, 20.5});
  walk({50.5, 20.5}, {39.5, 20.5});
  walk({45, 15}, {45, 25});  // out through the east edge
  walk({45, 15}, {35, 15});  // out through the south edge
  walk({45, 15}, {55, 5});   // out through the corner
  EXPECT_LE(worst, slope);
  EXPECT_GT(worst, 5);  // the walks do cross the slopes
}

// Where the value could jump: across the narrow gap between the edges of a raster almost round
// the parallel (the two edges' values are blended across it), at a pole a raster reaches without
// wrapping (latitudes clamp to the pole, where the sampler blends into the pole's value), and at a
// pole a latitude band round the whole parallel does not reach (the margin ends before it, so
// every meridian arrives at the mean).
TEST(RegionalSource, NoStepAcrossANarrowGapNorAtAPole) {
  const RegionalSource wide(
      grid(-170, 30, 1, 340, 60, [](double lat, double lon) { return 100 * lon + lat; }));
  EXPECT_NEAR(wide.at({0, 179.9999}), wide.at({0, -179.9999}), 1);
  EXPECT_NEAR(wide.at({0, 169.5001}), wide.at({0, 169.5}), 1);
  EXPECT_NEAR(wide.at({0, -169.5001}), wide.at({0, -169.5}), 1);
  const RegionalSource cap(
      grid(0, 90, 1, 10, 10, [](double lat, double lon) { return 100 * lat + 10 * lon; }));
  EXPECT_EQ(cap.footprint().north, 90);
  EXPECT_NEAR(cap.at({89.8, 9.4999}), cap.at({89.8, 9.5001}), 0.5);
  EXPECT_NEAR(cap.at({89.8, 0.5001}), cap.at({89.8, 0.4999}), 0.5);
  const RegionalSource band(
      grid(-180, 60, 1, 360, 120, [](double lat, double lon) { return 100 * lat + lon; }));
  EXPECT_LE(band.margin(), 30.5);
  for (double lon : {0.0, 90.0, 180.0, -90.0}) {
    EXPECT_EQ(band.at({90, lon}), band.mean()) << lon;
    EXPECT_EQ(band.at({-90, lon}), band.mean()) << lon;
  }
}

// The holes' samples are no source: each row gives the raster's samples but its holes, in order,
// and the mask holds exactly them.
TEST(RegionalSource, TheHolesSamplesAreNoSource) {
  const Raster r = alps();
  std::vector<bool> holes(r.values.size(), false);
  for (size_t i = 0; i < holes.size(); ++i)
    holes[i] = (i % 100 >= 30 && i % 100 < 35) || i % 17 == 0;
  const RegionalSource s(alps(), holes);
  ASSERT_TRUE(s.holes());
  EXPECT_EQ(s.holes()->hole_count(),
            static_cast<uint64_t>(std::count(holes.begin(), holes.end(), true)));
  const RasterSamples plain(r);
  std::vector<SourceSample> got, all;
  double w = 0, w_all = 0;
  for (size_t row = 0; row < 100; ++row) {
    s.row(row, got, w);
    plain.row(row, all, w_all);
    EXPECT_EQ(w, w_all);
    std::vector<double> expected;
    for (size_t c = 0; c < 100; ++c) {
      if (!holes[row * 100 + c]) expected.push_back(all[c].value);
    }
    ASSERT_EQ(got.size(), expected.size()) << row;
    for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].value, expected[i]) << row;
  }
  EXPECT_FALSE(RegionalSource(alps(), std::vector<bool>(r.values.size(), false)).holes());
  EXPECT_THROW(RegionalSource(alps(), std::vector<bool>(7, true)), std::invalid_argument);
}

TEST(RegionalSource, RefusesARasterOfTheWholeSphereOrTooSmall) {
  EXPECT_THROW(RegionalSource(grid(-180, 90, 1, 360, 180, [](double, double) { return 0.0; })),
               std::invalid_argument);
  EXPECT_THROW(RegionalSource(grid(0, 1, 1, 1, 1, [](double, double) { return 0.0; })),
               std::invalid_argument);
}

}  // namespace
}  // namespace spherelet::ingest
