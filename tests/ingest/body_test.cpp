#include "spherelet/ingest/body.h"

#include <gtest/gtest.h>

namespace spherelet::ingest {
namespace {

TEST(KnownBody, NamesAreCaseInsensitiveAndOthersUnknown) {
  ASSERT_TRUE(known_body("MARS"));
  EXPECT_EQ(known_body("mars")->name, "Mars");
  EXPECT_DOUBLE_EQ(known_body("Moon")->radius, 1737400);
  EXPECT_DOUBLE_EQ(known_body("earth")->radius, 6371008.8);
  EXPECT_FALSE(known_body("pluto"));
  EXPECT_FALSE(known_body(""));
  EXPECT_FALSE(known_body("marsx"));
  EXPECT_EQ(known_body_names(), "earth, moon, mars, venus, mercury");
}

// The mean radius (2a + b) / 3, and the body whose mean radius it is within 1 % of.
TEST(BodyOfEllipsoid, IsTheMeanRadiusAndTheNearestKnownBody) {
  const Body wgs84 = body_of_ellipsoid(6378137.0, 6356752.314245, "WGS 84");
  EXPECT_EQ(wgs84.name, "Earth");
  EXPECT_NEAR(wgs84.radius, 6371008.771, 1e-3);
  const Body mola = body_of_ellipsoid(3396190, 3396190, "Mars_2000_Sphere_IAU_IAG");
  EXPECT_EQ(mola.name, "Mars");
  EXPECT_DOUBLE_EQ(mola.radius, 3396190);
  EXPECT_EQ(body_of_ellipsoid(1737400, 1737400, "").name, "Moon");
  const Body ceres = body_of_ellipsoid(482000, 446000, "Ceres_2015");
  EXPECT_EQ(ceres.name, "Ceres_2015");
  EXPECT_DOUBLE_EQ(ceres.radius, (2 * 482000.0 + 446000) / 3);
  EXPECT_EQ(body_of_ellipsoid(100, 100, "").name, "unnamed");
}

}  // namespace
}  // namespace spherelet::ingest
