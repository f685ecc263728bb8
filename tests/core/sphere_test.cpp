#include "spherelet/core/sphere.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "spherelet/core/base_shape.h"

namespace spherelet {
namespace {

constexpr double kPi = std::numbers::pi;

void expect_near(const Vec3& a, const Vec3& b, double tol = 1e-15) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(SphereTest, UnitVectorAxesFollowVec3Convention) {
  expect_near(to_unit_vector({0, 0}), {1, 0, 0});
  expect_near(to_unit_vector({0, 90}), {0, 1, 0});
  expect_near(to_unit_vector({90, 0}), {0, 0, 1});
  expect_near(to_unit_vector({-90, 123}), {0, 0, -1});
}

TEST(SphereTest, LatLonRoundTripsForRandomPoints) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> lat(-89.9, 89.9), lon(-180, 180);
  for (int n = 0; n < 2000; ++n) {
    const LatLon p{lat(rng), lon(rng)};
    const Vec3 v = to_unit_vector(p);
    EXPECT_NEAR(norm(v), 1, 1e-15);
    const LatLon q = to_lat_lon(v);
    EXPECT_NEAR(q.lat, p.lat, 1e-12);
    // lon = -180 exactly maps to +180, which the uniform draw cannot produce.
    EXPECT_NEAR(q.lon, p.lon, 1e-12);
  }
}

TEST(SphereTest, PolesHaveLatitudeNinety) {
  EXPECT_EQ(to_lat_lon({0, 0, 1}).lat, 90);
  EXPECT_EQ(to_lat_lon({0, 0, -1}).lat, -90);
  EXPECT_NEAR(to_lat_lon(to_unit_vector({90, 45})).lat, 90, 1e-12);
  EXPECT_NEAR(to_lat_lon(to_unit_vector({-90, -45})).lat, -90, 1e-12);
  // Longitude is meaningless at a pole but must still be in range.
  const double lon = to_lat_lon({0, 0, 1}).lon;
  EXPECT_TRUE(lon > -180 && lon <= 180);
}

TEST(SphereTest, LongitudeIsInHalfOpenRangeAtTheAntimeridian) {
  EXPECT_EQ(to_lat_lon({-1, 0, 0}).lon, 180);
  EXPECT_EQ(to_lat_lon({-1, -0.0, 0}).lon, 180);  // atan2 gives -180 here
  EXPECT_NEAR(to_lat_lon(to_unit_vector({10, 180})).lon, 180, 1e-12);
  const double west = to_lat_lon(to_unit_vector({10, -180})).lon;
  // sin(-pi) is not quite 0, so this may land a hair east of -180 rather than on 180.
  EXPECT_TRUE(std::fabs(west - 180) < 1e-12 || std::fabs(west + 180) < 1e-12) << west;
  EXPECT_TRUE(west > -180 && west <= 180) << west;
  EXPECT_NEAR(to_lat_lon(to_unit_vector({0, -179.999})).lon, -179.999, 1e-9);
  EXPECT_NEAR(to_lat_lon(to_unit_vector({0, 179.999})).lon, 179.999, 1e-9);
}

TEST(SphereTest, LongitudeWrapsAroundTheCircle) {
  expect_near(to_unit_vector({20, 540}), to_unit_vector({20, 180}), 1e-14);
  expect_near(to_unit_vector({20, -190}), to_unit_vector({20, 170}), 1e-14);
  EXPECT_NEAR(to_lat_lon(to_unit_vector({0, 190})).lon, -170, 1e-12);
}

TEST(SphereTest, OctantAreaIsHalfPi) {
  EXPECT_NEAR(spherical_triangle_area({1, 0, 0}, {0, 1, 0}, {0, 0, 1}), kPi / 2, 1e-15);
  // Orientation does not change the area.
  EXPECT_NEAR(spherical_triangle_area({1, 0, 0}, {0, 0, 1}, {0, 1, 0}), kPi / 2, 1e-15);
}

TEST(SphereTest, IcosahedronRootAreasSumToFourPi) {
  const BaseShape& ico = base_shape(ShapeKind::kIcosahedron);
  double sum = 0;
  for (const Triangle& f : ico.faces) {
    const double a =
        spherical_triangle_area(ico.vertices[f[0]], ico.vertices[f[1]], ico.vertices[f[2]]);
    EXPECT_NEAR(a, 4 * kPi / 20, 1e-14);  // all twenty faces are congruent
    sum += a;
  }
  EXPECT_NEAR(sum, 4 * kPi, 1e-13);
}

TEST(SphereTest, EveryShapesRootAreasSumToItsTotalArea) {
  for (ShapeKind kind : all_shapes()) {
    const BaseShape& s = base_shape(kind);
    double sum = 0;
    for (const Triangle& f : s.faces) {
      sum += spherical_triangle_area(s.vertices[f[0]], s.vertices[f[1]], s.vertices[f[2]]);
    }
    EXPECT_NEAR(sum, s.total_area(), 1e-13) << shape_name(kind);
  }
}

TEST(SphereTest, TinyTriangleAreaMatchesPlanarArea) {
  const double h = 1e-6;
  const Vec3 a{1, 0, 0}, b = normalized({1, h, 0}), c = normalized({1, 0, h});
  EXPECT_NEAR(spherical_triangle_area(a, b, c), h * h / 2, 1e-6 * h * h);
}

TEST(SphereTest, DegenerateTriangleHasZeroArea) {
  const Vec3 a{1, 0, 0}, b{0, 1, 0};
  EXPECT_EQ(spherical_triangle_area(a, a, b), 0);
  EXPECT_NEAR(spherical_triangle_area(a, normalized(a + b), b), 0, 1e-15);
}

TEST(SphereTest, InSphericalTriangleHoldsCentroidAndClosedBoundary) {
  const Vec3 a{1, 0, 0}, b{0, 1, 0}, c{0, 0, 1};
  EXPECT_TRUE(in_spherical_triangle(normalized({1, 1, 1}), a, b, c));
  // Closed: corners and edge points are inside with no slack.
  EXPECT_TRUE(in_spherical_triangle(a, a, b, c));
  EXPECT_TRUE(in_spherical_triangle(normalized(a + b), a, b, c));
  EXPECT_TRUE(in_spherical_triangle(normalized({1, 1, 1}), b, c, a));  // any starting corner
}

TEST(SphereTest, InSphericalTriangleRejectsOutsideAndAntipode) {
  const Vec3 a{1, 0, 0}, b{0, 1, 0}, c{0, 0, 1};
  EXPECT_FALSE(in_spherical_triangle(normalized({-1, -1, -1}), a, b, c));
  EXPECT_FALSE(in_spherical_triangle(normalized({1, 1, -1}), a, b, c));
  EXPECT_FALSE(in_spherical_triangle(normalized({-1, 1, 1}), a, b, c));
  // Clockwise corners: the interior is on the wrong side of every edge.
  EXPECT_FALSE(in_spherical_triangle(normalized({1, 1, 1}), a, c, b));
}

TEST(SphereTest, InSphericalTriangleSlackWidensTheEdges) {
  const Vec3 a{1, 0, 0}, b{0, 1, 0}, c{0, 0, 1};
  const Vec3 below = normalized({1, 1, -1e-10});  // just south of edge a -> b
  EXPECT_FALSE(in_spherical_triangle(below, a, b, c));
  EXPECT_TRUE(in_spherical_triangle(below, a, b, c, 1e-9));
  EXPECT_FALSE(in_spherical_triangle(below, a, b, c, 1e-11));
}

}  // namespace
}  // namespace spherelet
