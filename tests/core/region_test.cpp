#include "spherelet/core/region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "spherelet/core/point_location.h"

namespace spherelet {
namespace {

TEST(LatLonBox, ContainsAcrossTheAntimeridian) {
  const LatLonBox box{170, -10, -170, 10};
  EXPECT_TRUE(box.contains({0, 175}));
  EXPECT_TRUE(box.contains({0, -175}));
  EXPECT_TRUE(box.contains({0, 180}));
  EXPECT_TRUE(box.contains({0, 185}));  // longitudes wrap
  EXPECT_FALSE(box.contains({0, 0}));
  EXPECT_FALSE(box.contains({20, 175}));
}

TEST(LatLonBox, WholeGlobeContainsEverything) {
  const LatLonBox box;
  EXPECT_TRUE(box.contains({90, 0}));
  EXPECT_TRUE(box.contains({-90, 123}));
  EXPECT_TRUE(box.contains({0, -180}));
}

// Conservative: a triangle that holds a point of the box is never reported as missing it.
TEST(LatLonBox, MayIntersectNeverMissesATriangleHoldingABoxPoint) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> lat(-90, 90), lon(-180, 180), size(0.01, 40);
  const BaseShape& shape = base_shape(ShapeKind::kIcosahedron);
  for (int i = 0; i < 2000; ++i) {
    const double w = lon(rng), s = std::max(-90.0, lat(rng) - 1);
    const LatLonBox box{w, s, std::remainder(w + size(rng), 360.0), std::min(90.0, s + size(rng))};
    ASSERT_FALSE(check_box(box));
    // A point inside the box, and the triangle holding it at a random level.
    const double t = std::uniform_real_distribution<double>(0, 1)(rng);
    double width = box.east - box.west;
    if (width < 0) width += 360;
    const LatLon p{box.south + t * (box.north - box.south), box.west + t * width};
    ASSERT_TRUE(box.contains(p));
    const int level = static_cast<int>(rng() % 12);
    const auto id = locate(shape, p, level);
    ASSERT_TRUE(id);
    const auto v = triangle_vertices(shape, *id);
    EXPECT_TRUE(box.may_intersect((*v)[0], (*v)[1], (*v)[2]))
        << id->to_string() << " box " << box.west << "," << box.south << "," << box.east << ","
        << box.north;
  }
}

TEST(LatLonBox, MayIntersectRejectsFarTriangles) {
  const LatLonBox box{10, 10, 11, 11};
  const BaseShape& shape = base_shape(ShapeKind::kIcosahedron);
  const auto far = locate(shape, LatLon{-60, -120}, 6);
  const auto v = triangle_vertices(shape, *far);
  EXPECT_FALSE(box.may_intersect((*v)[0], (*v)[1], (*v)[2]));
}

TEST(CheckBox, RefusesEveryMalformedBox) {
  EXPECT_FALSE(check_box({-180, -90, 180, 90}));
  EXPECT_FALSE(check_box({170, -10, -170, 10}));
  EXPECT_TRUE(check_box({NAN, 0, 1, 1}));
  EXPECT_TRUE(check_box({0, 0, INFINITY, 1}));
  EXPECT_TRUE(check_box({-181, 0, 1, 1}));
  EXPECT_TRUE(check_box({0, 0, 181, 1}));
  EXPECT_TRUE(check_box({0, -91, 1, 1}));
  EXPECT_TRUE(check_box({0, 0, 1, 91}));
  EXPECT_TRUE(check_box({0, 10, 1, 5}));
}

}  // namespace
}  // namespace spherelet
