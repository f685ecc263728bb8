#include "spherelet/service/elevation_grid.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>

#include "etopo60_forest.h"
#include "gdal_grid.h"

namespace spherelet {
namespace {

namespace fs = std::filesystem;
using testing_gdal::Grid;
using testing_gdal::read_with_gdal;

constexpr double kTolerance = 20;

// etopo60 at level 6, refined to T = 20 m below it (as `spherelet build --level 6 --tolerance 20
// --max-level 12` does), and the raster as GDAL reads it.
struct Served {
  std::unique_ptr<ForestService> service;
  Grid grid;
};

const Served& served() {
  static const std::unique_ptr<Served> s = [] {
    auto d = std::make_unique<Served>();
    BuildOptions o;
    o.level = 6;
    o.tolerance = kTolerance;
    o.max_level = 12;
    d->service = open_etopo60_forest(
        o, fs::temp_directory_path() / ("elevation-grid-" + std::to_string(getpid()) + ".forest"));
    d->grid = read_with_gdal(kEtopo60Raster);
    return d;
  }();
  return *s;
}

// Every value of g, at the points `at(i)`, within g.bound of the raster's bilinear surface as
// GDAL reads it (the points inside its outermost rows); the number of points checked.
template <typename At>
int expect_within_bound_of_source(const ElevationGrid& g, At at) {
  int checked = 0;
  for (size_t i = 0; i < g.values.size(); ++i) {
    const auto source = served().grid.bilinear(at(i));
    if (!source) continue;
    ++checked;
    EXPECT_LE(std::abs(g.values[i] - *source), g.bound) << "point " << i;
  }
  return checked;
}

// From the globe down to tiles whose half-pixel is below T, over the Himalaya and the Pacific:
// each pixel within the tile's bound of the source, and the bound the one asked for, or T.
TEST(ElevationGrid, TilePixelsAreWithinTheBoundOfTheSource) {
  constexpr int kPixels = 64;
  for (const TileAddress t :
       {TileAddress{0, 0, 0}, TileAddress{3, 5, 3}, TileAddress{5, 23, 13}, TileAddress{7, 94, 54},
        TileAddress{10, 759, 430}, TileAddress{12, 3036, 1720}, TileAddress{6, 2, 30}}) {
    const double e = tile_max_error(t, kPixels);
    const ElevationGrid g = tile_grid(*served().service, t, kPixels, e);
    ASSERT_EQ(g.values.size(), size_t{kPixels} * kPixels);
    EXPECT_LE(g.bound, std::max(e, kTolerance)) << t.z;
    const int checked = expect_within_bound_of_source(g, [&](size_t i) {
      const auto c = static_cast<double>(i % kPixels), r = static_cast<double>(i / kPixels);
      return tile_point(t, (c + 0.5) / kPixels, (r + 0.5) / kPixels);
    });
    EXPECT_EQ(checked, kPixels * kPixels) << t.z;
  }
}

// The batch is the points one by one (ForestService::elevation), bound and level included.
TEST(ElevationGrid, TilePixelsAreTheElevationsAtTheirCentres) {
  const TileAddress t{7, 94, 54};
  const double e = tile_max_error(t, 16);
  const ElevationGrid g = tile_grid(*served().service, t, 16, e);
  double bound = 0;
  for (int r = 0; r < 16; ++r) {
    for (int c = 0; c < 16; ++c) {
      const auto one =
          served().service->elevation(tile_point(t, (c + 0.5) / 16, (r + 0.5) / 16), e);
      ASSERT_TRUE(one);
      EXPECT_EQ(g.values[r * 16 + c], one->value);
      bound = std::max(bound, one->bound);
    }
  }
  EXPECT_EQ(g.bound, bound);
}

// A box across the antimeridian: cells from 170 E eastwards to 170 W, longitudes wrapped.
TEST(ElevationGrid, BoxAcrossTheAntimeridianWrapsItsLongitudes) {
  const LatLonBox box{170, -20, -170, -10};
  EXPECT_DOUBLE_EQ(box_width_degrees(box), 20);
  const ElevationGrid g = box_grid(*served().service, box, 40, 20, 100);
  ASSERT_EQ(g.width, 40);
  ASSERT_EQ(g.height, 20);
  auto at = [](size_t i) {
    const double lon = 170.25 + 0.5 * static_cast<double>(i % 40);
    return LatLon{-10.25 - 0.5 * static_cast<double>(i / 40), lon > 180 ? lon - 360 : lon};
  };
  EXPECT_EQ(g.values[39], served().service->elevation(at(39), 100)->value);
  EXPECT_EQ(expect_within_bound_of_source(g, at), 40 * 20);
}

// A cap round the north pole: every cell has a value, within the bound where GDAL's rows reach.
TEST(ElevationGrid, BoxAtAPoleHasAValueInEveryCell) {
  const ElevationGrid g = box_grid(*served().service, LatLonBox{-180, 80, 180, 90}, 72, 10, 50);
  EXPECT_TRUE(
      std::none_of(g.values.begin(), g.values.end(), [](double v) { return std::isnan(v); }));
  const int checked = expect_within_bound_of_source(g, [](size_t i) {
    return LatLon{89.5 - static_cast<double>(i / 72), -177.5 + 5.0 * static_cast<double>(i % 72)};
  });
  EXPECT_GT(checked, 0);
}

TEST(ElevationGrid, TileErrorIsHalfAPixelAtItsCentre) {
  // At zoom 1 the tile (0, 1) has its centre at 42.5 S-ish; the world is 512 pixels round.
  const TileAddress t{1, 0, 1};
  const double lat = tile_point(t, 0.5, 0.5).lat;
  EXPECT_NEAR(
      tile_max_error(t, 256),
      2 * std::numbers::pi * kEarthRadius * std::cos(lat * std::numbers::pi / 180) / 512 / 2, 1e-6);
}

// The icosahedron's root edge is 63.43 degrees (7,053 km), halved at each level: the max zoom is
// the first whose equatorial pixels are no wider than the deepest level's edges.
TEST(ElevationGrid, MaxZoomFollowsTheFinestLevel) {
  const ForestHeader& h = served().service->header();
  ASSERT_TRUE(h.has_deep_levels());
  const double edge =
      63.43494882 * std::numbers::pi / 180 * kEarthRadius / std::ldexp(1.0, h.deep_level);
  const int z = tile_max_zoom(*served().service, 256);
  EXPECT_LE(pixel_ground_size(z, 256, 0), edge);
  EXPECT_GT(pixel_ground_size(z - 1, 256, 0), edge);
}

// Cesium's getEstimatedLevelZeroGeometricErrorForAHeightmap(ellipsoid, 65, 2): the ellipsoid's
// largest radius times 2 pi / 4 over 130 posts; 77,067.34 m on WGS 84 (the figure Cesium's own
// terrain providers start from), halved per zoom, in proportion on another body.
TEST(ElevationGrid, GeographicTileErrorIsCesiumsForTheBodysEllipsoid) {
  EXPECT_NEAR(geographic_tile_error(0, 65, 6378137), 77067.34, 0.01);
  EXPECT_NEAR(geographic_tile_error(3, 65, 6378137), 77067.34 / 8, 0.01);
  EXPECT_NEAR(geographic_tile_error(0, 65, 3396190), 77067.34 * 3396190 / 6378137, 0.01);
}

}  // namespace
}  // namespace spherelet
