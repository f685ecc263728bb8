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

// Boxes on a whole-degree lattice meet exactly when a lattice point lies in both, and one holds
// another exactly when every lattice point of the inner lies in the outer: checked point by point
// with contains(), on random boxes, some across the antimeridian and some all the way round.
TEST(LatLonBox, MeetsAndHoldsAgreeWithThePointsOfTheLattice) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> lon(-180, 180), lat(-90, 90);
  auto random_box = [&] {
    if (rng() % 10 == 0) return LatLonBox{-180, -40, 180, 40};
    int s = lat(rng), n = lat(rng);
    if (s > n) std::swap(s, n);
    return LatLonBox{double(lon(rng)), double(s), double(lon(rng)), double(n)};
  };
  int met = 0, held = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const LatLonBox a = random_box(), b = random_box();
    bool both = false, inner_all = true;
    for (int y = -90; y <= 90; ++y) {
      for (int x = -180; x < 180; ++x) {
        const LatLon p{double(y), double(x)};
        const bool in_a = a.contains(p), in_b = b.contains(p);
        both = both || (in_a && in_b);
        if (in_b && !in_a) inner_all = false;
      }
    }
    EXPECT_EQ(a.meets(b), both) << a.west << "," << a.south << "," << a.east << "," << a.north
                                << " and " << b.west << "," << b.south << "," << b.east << ","
                                << b.north;
    EXPECT_EQ(b.meets(a), both);
    EXPECT_EQ(a.holds(b), inner_all)
        << a.west << "," << a.south << "," << a.east << "," << a.north << " holding " << b.west
        << "," << b.south << "," << b.east << "," << b.north;
    met += both;
    held += inner_all;
  }
  // Off the lattice: a box ending on the outer one's east edge, where a sum of west and width
  // rounded past it.
  EXPECT_TRUE((LatLonBox{-179.9958333, -60, 24.9791667, 60}.holds(
      LatLonBox{-114.9458333, -10, 24.9791667, 10})));
  EXPECT_GT(met, 100);  // both outcomes are exercised
  EXPECT_LT(met, 390);
  EXPECT_GT(held, 10);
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
