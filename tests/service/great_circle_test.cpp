#include "spherelet/service/great_circle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace spherelet {
namespace {

TEST(GreatCircle, SamplesAlongTheEquatorAreEvenlySpaced) {
  const auto s = great_circle_samples({{0, 0}, {0, 90}}, 4);
  ASSERT_EQ(s.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(s[k].at.lat, 0, 1e-12);
    EXPECT_NEAR(s[k].at.lon, 30.0 * k, 1e-9);
    EXPECT_NEAR(s[k].distance, 30 * k * kDegree, 1e-12);
  }
}

// Two legs of unequal length: the samples keep one spacing across the bend, along a meridian
// over the pole and then down another.
TEST(GreatCircle, SpacingIsKeptAcrossTheVertices) {
  const auto s = great_circle_samples({{60, 0}, {90, 0}, {30, 90}}, 4);
  ASSERT_EQ(s.size(), 4u);
  // 30 + 60 = 90 degrees of arc: one sample every 30.
  EXPECT_NEAR(s[1].at.lat, 90, 1e-9);
  EXPECT_NEAR(s[2].at.lat, 60, 1e-9);
  EXPECT_NEAR(s[2].at.lon, 90, 1e-9);
  EXPECT_NEAR(s[3].at.lat, 30, 1e-12);
  EXPECT_NEAR(s[3].distance, 90 * kDegree, 1e-12);
}

// The shorter way round: from 170 E to 170 W crosses the antimeridian, 20 degrees long.
TEST(GreatCircle, ArcsTakeTheShorterWay) {
  const auto s = great_circle_samples({{0, 170}, {0, -170}}, 3);
  EXPECT_NEAR(std::abs(s[1].at.lon), 180, 1e-9);
  EXPECT_NEAR(s[2].distance, 20 * kDegree, 1e-12);
}

TEST(GreatCircle, CheckPathRefusesWhatNoGreatCircleJoins) {
  EXPECT_FALSE(check_path({{10, 20}, {11, 21}}));
  EXPECT_TRUE(check_path({{10, 20}}));
  const auto why = check_path({{0, 0}, {1, 1}, {-1, -179}});
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("1 and 2"), std::string::npos) << *why;
}

}  // namespace
}  // namespace spherelet
