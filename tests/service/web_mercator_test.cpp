#include "spherelet/service/web_mercator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace spherelet {
namespace {

// The Web Mercator world's edge: atan(sinh(pi)), in degrees.
constexpr double kMercatorEdge = 85.0511287798066;

TEST(WebMercator, TileCornersAreTheSchemesOwn) {
  EXPECT_NEAR(tile_point({0, 0, 0}, 0, 0).lat, kMercatorEdge, 1e-9);
  EXPECT_NEAR(tile_point({0, 0, 0}, 0, 0).lon, -180, 1e-12);
  EXPECT_NEAR(tile_point({0, 0, 0}, 1, 1).lat, -kMercatorEdge, 1e-9);
  // Zoom 1: the four quadrants meet at (0, 0); y grows southwards.
  EXPECT_NEAR(tile_point({1, 1, 1}, 0, 0).lat, 0, 1e-12);
  EXPECT_NEAR(tile_point({1, 1, 1}, 0, 0).lon, 0, 1e-12);
  EXPECT_LT(tile_point({1, 0, 1}, 0.5, 0.5).lat, 0);
  // Zoom 2, tile (1, 1): its north-west corner at 90 W, at the latitude whose Mercator y is pi/2.
  EXPECT_NEAR(tile_point({2, 1, 1}, 0, 0).lon, -90, 1e-12);
  EXPECT_NEAR(tile_point({2, 1, 1}, 0, 0).lat, 66.51326044311186, 1e-9);
}

TEST(WebMercator, CheckTileNamesWhatIsOutOfRange) {
  EXPECT_FALSE(check_tile({3, 7, 7}, 10));
  EXPECT_TRUE(check_tile({3, 8, 0}, 10));
  EXPECT_TRUE(check_tile({3, 0, 8}, 10));
  EXPECT_TRUE(check_tile({-1, 0, 0}, 10));
  const auto why = check_tile({11, 0, 0}, 10);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("0..10"), std::string::npos) << *why;
}

TEST(WebMercator, PixelSizeHalvesWithEachZoomAndShrinksWithLatitude) {
  const double equator = 2 * std::numbers::pi * kEarthRadius / 256;
  EXPECT_NEAR(pixel_ground_size(0, 256, 0), equator, 1e-6);
  EXPECT_NEAR(pixel_ground_size(3, 256, 0), equator / 8, 1e-6);
  EXPECT_NEAR(pixel_ground_size(0, 256, 60), equator / 2, 1e-6);
  // 156 km pixels at zoom 0; 153 m at zoom 10, the first at most 160 m.
  EXPECT_EQ(zoom_for_ground_size(160, 256), 10);
  EXPECT_EQ(zoom_for_ground_size(equator, 256), 0);
  EXPECT_EQ(zoom_for_ground_size(1e-9, 256), 24);
}

}  // namespace
}  // namespace spherelet
