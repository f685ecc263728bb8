#include "spherelet/core/point_location.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace spherelet {
namespace {

using Corners = std::array<Vec3, 3>;

// Tolerance of containment checks at the levels brute force can enumerate (edges >= 1/64 rad),
// in units of the triple product.
constexpr double kSlack = 1e-12;

uint64_t face_count(const BaseShape& shape, int level) {
  return uint64_t{shape.root_count()} << (2 * level);
}

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return normalized({g(rng), g(rng), g(rng)});
}

bool holds(const Corners& t, const Vec3& p, double slack = kSlack) {
  return in_spherical_triangle(p, t[0], t[1], t[2], slack);
}

// The orientation test written so that it keeps its precision for triangles of any size: the
// triple product a . (b x p) as (a x (b - a)) . (p - a), divided by |b - a| to measure the
// distance of p beyond the great circle a -> b in radians (negative outside).
double distance_inside(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 n = cross(a, b - a);
  return dot(n, p - a) / norm(n);
}

// True when p is inside t up to 1e-4 of its shortest edge, at any level. sphere.h's
// in_spherical_triangle cannot judge level-29 triangles (its triple product drowns in round-off
// there). The margin covers test points that are off by their own lat/lon round-off (~1e-16 rad,
// 5e-8 of a level-29 edge) or sit 2e-14 rad south of the equator (1e-5 of an edge).
bool holds_relative(const Corners& t, const Vec3& p) {
  double shortest = 4;
  for (int e = 0; e < 3; ++e) shortest = std::fmin(shortest, norm(t[(e + 1) % 3] - t[(e + 2) % 3]));
  for (int e = 0; e < 3; ++e) {
    if (distance_inside(t[(e + 1) % 3], t[(e + 2) % 3], p) < -1e-4 * shortest) return false;
  }
  return true;
}

bool near(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  return norm(a - b) <= tol;
}

// All faces of a level with their corners, enumerated independently of locate().
struct Level {
  std::vector<TriangleId> ids;
  std::vector<Corners> corners;
};

Level enumerate(const BaseShape& shape, int level) {
  Level out;
  for (uint64_t i = 0; i < face_count(shape, level); ++i) {
    out.ids.push_back(TriangleId::from_index(level, i));
    out.corners.push_back(*triangle_vertices(shape, out.ids.back()));
  }
  return out;
}

class PointLocationTest : public ::testing::TestWithParam<ShapeKind> {
 protected:
  const BaseShape& shape() const { return base_shape(GetParam()); }
  bool hemisphere() const { return GetParam() == ShapeKind::kHemisphere; }

  // Checks locate(p) at `level` against the enumerated faces: the face it names holds p, and p is
  // outside the shape exactly when no face holds it.
  void expect_located(const Level& faces, const Vec3& p, int level) const {
    const std::optional<TriangleId> id = locate(shape(), p, level);
    bool any = false;
    for (const Corners& t : faces.corners) any = any || holds(t, p);
    ASSERT_EQ(id.has_value(), any) << "level " << level << " p " << p.x << " " << p.y << " " << p.z;
    if (!id) return;
    EXPECT_EQ(id->level(), level);
    ASSERT_TRUE(belongs_to(shape(), *id));
    EXPECT_TRUE(holds(faces.corners[id->index()], p)) << id->to_string();
  }

  // Points where faces meet, or where coordinates are special.
  std::vector<Vec3> special_points() const {
    std::vector<Vec3> points = {{0, 0, 1},  {0, 0, -1}, {1, 0, 0},
                                {-1, 0, 0}, {0, 1, 0},  {0, -1, 0}};
    const double eps = 1e-9;
    for (double lat : {-90.0, -60.0, -1e-12, 0.0, 1e-12, 30.0, 89.999999, 90.0}) {
      for (double lon : {180.0, -180.0, 180 - eps, -180 + eps, 180 + eps, 540.0, 0.0, 45.0}) {
        points.push_back(to_unit_vector({lat, lon}));
      }
    }
    // Every corner of the level-2 faces: root vertices and the midpoints of two generations.
    for (const Corners& t : enumerate(shape(), 2).corners)
      points.insert(points.end(), t.begin(), t.end());
    return points;
  }
};

TEST_P(PointLocationTest, LocateAgreesWithBruteForceOnRandomPoints) {
  std::mt19937_64 rng(11);
  std::vector<Vec3> points;
  for (int n = 0; n < 2000; ++n) points.push_back(random_unit(rng));
  for (int level = 0; level <= 5; ++level) {
    const Level faces = enumerate(shape(), level);
    // Fewer points where enumeration is dearest keeps the suite fast.
    const size_t count = level < 4 ? points.size() : points.size() / 4;
    for (size_t n = 0; n < count; ++n) expect_located(faces, points[n], level);
  }
}

TEST_P(PointLocationTest, LocateAgreesWithBruteForceAtPolesAntimeridianAndVertices) {
  const std::vector<Vec3> points = special_points();
  for (int level = 0; level <= 5; ++level) {
    const Level faces = enumerate(shape(), level);
    for (const Vec3& p : points) expect_located(faces, p, level);
  }
}

// Stopped on the way down: the ancestor of locate's answer at the first level the predicate
// accepts (here, every id whose index is a multiple of three, somewhere between the root and
// level 7), with triangle_vertices' corners of it; never stopped, locate itself.
TEST_P(PointLocationTest, LocateUntilStopsAtTheFirstAncestorAccepted) {
  std::mt19937_64 rng(13);
  int stopped = 0;
  for (int n = 0; n < 500; ++n) {
    const Vec3 p = random_unit(rng);
    const auto leaf = locate(shape(), p, 7);
    std::array<Vec3, 3> corners;
    const auto t = locate_until(
        shape(), p, 7, [](TriangleId id) { return id.level() > 0 && id.index() % 3 == 0; },
        &corners);
    ASSERT_EQ(t.has_value(), leaf.has_value());
    if (!leaf) continue;
    int expected = 7;
    for (int k = 1; k < 7; ++k) {
      if (leaf->parent(k).index() % 3 == 0) {
        expected = k;
        break;
      }
    }
    stopped += expected < 7;
    EXPECT_EQ(*t, leaf->parent(expected));
    EXPECT_EQ(corners, *triangle_vertices(shape(), *t));
    EXPECT_EQ(locate_until(shape(), p, 7, [](TriangleId) { return false; }), leaf);
  }
  EXPECT_GT(stopped, 100);
}

TEST_P(PointLocationTest, LocateFindsTheFaceWhoseInteriorHoldsThePoint) {
  // Face centroids are well inside exactly one face, so locate has no choice to make.
  for (int level = 0; level <= 4; ++level) {
    const Level faces = enumerate(shape(), level);
    for (size_t i = 0; i < faces.ids.size(); ++i) {
      const Corners& t = faces.corners[i];
      EXPECT_EQ(locate(shape(), normalized(t[0] + t[1] + t[2]), level), faces.ids[i]);
    }
  }
}

TEST_P(PointLocationTest, HemisphereRefusesTheSouthOnly) {
  std::mt19937_64 rng(12);
  for (int n = 0; n < 1000; ++n) {
    const Vec3 p = random_unit(rng);
    const bool outside = hemisphere() && p.z < 0;
    EXPECT_EQ(locate(shape(), p, 6).has_value(), !outside) << p.z;
  }
  // The equator itself belongs to the hemisphere; just below it by more than round-off does not.
  for (double lon = -180; lon <= 180; lon += 7.5) {
    EXPECT_TRUE(locate(shape(), LatLon{0, lon}, 8).has_value()) << lon;
    EXPECT_EQ(locate(shape(), LatLon{-1e-6, lon}, 8).has_value(), !hemisphere()) << lon;
  }
  EXPECT_EQ(locate(shape(), Vec3{0, 0, -1}, 3).has_value(), !hemisphere());
}

TEST_P(PointLocationTest, LatLonOverloadAgreesWithVectorOverload) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> lat(-90, 90), lon(-360, 360);
  for (int n = 0; n < 500; ++n) {
    const LatLon p{lat(rng), lon(rng)};
    for (int level : {0, 3, 12, 29}) {
      EXPECT_EQ(locate(shape(), p, level), locate(shape(), to_unit_vector(p), level));
    }
  }
  EXPECT_EQ(locate(shape(), LatLon{90, 0}, 7), locate(shape(), Vec3{0, 0, 1}, 7));
}

TEST_P(PointLocationTest, LocateIgnoresLengthOfTheInput) {
  std::mt19937_64 rng(14);
  for (int n = 0; n < 200; ++n) {
    const Vec3 p = random_unit(rng);
    const auto id = locate(shape(), p, 10);
    EXPECT_EQ(locate(shape(), p * 1e300, 10), id);
    EXPECT_EQ(locate(shape(), p * 1e-300, 10), id);
    EXPECT_EQ(locate(shape(), p * 3.5, 10), id);
  }
  EXPECT_EQ(locate(shape(), Vec3{0, 0, 4.9e-324}, 5), locate(shape(), Vec3{0, 0, 1}, 5));
}

TEST_P(PointLocationTest, LocateRefusesZeroAndNonFiniteInput) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int level : {0, 5, 29}) {
    EXPECT_FALSE(locate(shape(), Vec3{0, 0, 0}, level).has_value());
    EXPECT_FALSE(locate(shape(), Vec3{-0.0, 0, -0.0}, level).has_value());
    EXPECT_FALSE(locate(shape(), Vec3{nan, 0, 1}, level).has_value());
    EXPECT_FALSE(locate(shape(), Vec3{0, inf, 0}, level).has_value());
    EXPECT_FALSE(locate(shape(), Vec3{-inf, inf, 1}, level).has_value());
    EXPECT_FALSE(locate(shape(), LatLon{nan, 0}, level).has_value());
    EXPECT_FALSE(locate(shape(), LatLon{10, inf}, level).has_value());
  }
}

TEST_P(PointLocationTest, LocateAtLevel29HoldsThePoint) {
  std::mt19937_64 rng(15);
  std::vector<Vec3> points = special_points();
  for (int n = 0; n < 300; ++n) points.push_back(random_unit(rng));
  for (const Vec3& p : points) {
    const auto deep = locate(shape(), p, TriangleId::kMaxLevel);
    if (!deep) {
      EXPECT_TRUE(hemisphere() && p.z < 0);
      continue;
    }
    EXPECT_EQ(deep->level(), TriangleId::kMaxLevel);
    EXPECT_TRUE(holds_relative(*triangle_vertices(shape(), *deep), p)) << deep->to_string();
    // Locating is a descent, so every coarser answer is an ancestor of the deepest one.
    for (int k : {0, 1, 7, 15, 28}) EXPECT_EQ(locate(shape(), p, k), deep->parent(k));
  }
}

TEST_P(PointLocationTest, TriangleVerticesOfChildrenAreCornersAndMidpoints) {
  std::mt19937_64 rng(16);
  for (int n = 0; n < 50; ++n) {
    const TriangleId id = TriangleId::from_index(3, rng() % face_count(shape(), 3));
    const Corners a = *triangle_vertices(shape(), id);
    const Vec3 m0 = normalized(a[1] + a[2]), m1 = normalized(a[2] + a[0]),
               m2 = normalized(a[0] + a[1]);
    const Corners expected[4] = {{m0, m1, m2}, {a[0], m2, m1}, {m2, a[1], m0}, {m1, m0, a[2]}};
    for (int c = 0; c < 4; ++c) EXPECT_EQ(*triangle_vertices(shape(), id.child(c)), expected[c]);
  }
  // Roots are the shape's faces, counter-clockwise from outside.
  for (uint32_t r = 0; r < shape().root_count(); ++r) {
    const Corners t = *triangle_vertices(shape(), TriangleId::root(r));
    for (int k = 0; k < 3; ++k) EXPECT_EQ(t[k], shape().vertices[shape().faces[r][k]]);
    EXPECT_GT(triple(t[0], t[1], t[2]), 0);
  }
}

TEST_P(PointLocationTest, BelongsToChecksRootAgainstShape) {
  const uint32_t roots = shape().root_count();
  EXPECT_TRUE(belongs_to(shape(), TriangleId::root(roots - 1)));
  if (roots < TriangleId::kMaxRoots) {
    EXPECT_FALSE(belongs_to(shape(), TriangleId::root(roots)));
  }
  EXPECT_FALSE(belongs_to(shape(), TriangleId()));
}

// Checks the neighbour of `id` across `edge` and returns it; counts boundary edges.
std::optional<IdEdge> check_neighbour(const BaseShape& shape, TriangleId id, int edge, double tol) {
  const auto nb = edge_neighbour(shape, id, edge);
  if (!nb) return nb;
  EXPECT_TRUE(belongs_to(shape, nb->id));
  EXPECT_EQ(nb->id.level(), id.level());
  EXPECT_NE(nb->id, id);
  // Symmetric: the neighbour's neighbour across the returned edge is where we came from.
  const auto back = edge_neighbour(shape, nb->id, nb->edge);
  EXPECT_TRUE(back.has_value());
  if (back) {
    EXPECT_EQ(back->id, id) << id.to_string() << " edge " << edge;
    EXPECT_EQ(back->edge, edge) << id.to_string();
  }
  // The shared edge runs the other way in the neighbour, and the opposite corners differ.
  const Corners t = *triangle_vertices(shape, id), u = *triangle_vertices(shape, nb->id);
  const int k = nb->edge;
  EXPECT_TRUE(near(t[(edge + 1) % 3], u[(k + 2) % 3], tol)) << id.to_string() << " " << edge;
  EXPECT_TRUE(near(t[(edge + 2) % 3], u[(k + 1) % 3], tol)) << id.to_string() << " " << edge;
  for (const Vec3& v : t) EXPECT_FALSE(near(v, u[k], tol)) << id.to_string() << " " << edge;
  EXPECT_FALSE(near(t[edge], u[k], tol));
  return nb;
}

TEST_P(PointLocationTest, EdgeNeighboursAreSymmetricAndShareTheEdge) {
  for (int level = 0; level <= 4; ++level) {
    uint64_t boundary = 0;
    for (uint64_t i = 0; i < face_count(shape(), level); ++i) {
      const TriangleId id = TriangleId::from_index(level, i);
      std::optional<IdEdge> nb[3];
      for (int e = 0; e < 3; ++e) {
        nb[e] = check_neighbour(shape(), id, e, 1e-12);
        if (!nb[e]) ++boundary;
      }
      for (int e = 0; e < 3; ++e) {
        const auto& other = nb[(e + 1) % 3];
        if (nb[e] && other) {
          EXPECT_NE(nb[e]->id, other->id) << id.to_string();
        }
      }
    }
    // The hemisphere's boundary is the equator: the four root edges, halved at each level.
    EXPECT_EQ(boundary, hemisphere() ? uint64_t{4} << level : 0) << "level " << level;
  }
}

TEST_P(PointLocationTest, EdgeNeighboursAreSymmetricAtLevel29) {
  std::mt19937_64 rng(17);
  const int deepest = TriangleId::kMaxLevel;
  for (int n = 0; n < 300; ++n) {
    const TriangleId id = TriangleId::from_index(deepest, rng() % face_count(shape(), deepest));
    std::optional<IdEdge> nb[3];
    for (int e = 0; e < 3; ++e) nb[e] = check_neighbour(shape(), id, e, 1e-15);
    for (int e = 0; e < 3; ++e) {
      const auto& other = nb[(e + 1) % 3];
      if (nb[e] && other) {
        EXPECT_NE(nb[e]->id, other->id);
      }
    }
  }
}

TEST_P(PointLocationTest, EdgeNeighbourAcrossTheEquatorAtLevel29) {
  // Faces along the equator have one edge on it; the hemisphere has nothing beyond.
  for (double lon : {-170.3, -10.1, 33.3, 100.7}) {
    const auto id = locate(shape(), LatLon{0, lon}, TriangleId::kMaxLevel);
    ASSERT_TRUE(id.has_value());
    int boundary = 0;
    for (int e = 0; e < 3; ++e) {
      if (!check_neighbour(shape(), *id, e, 1e-15)) ++boundary;
    }
    const bool on_equator = GetParam() == ShapeKind::kOctahedron || hemisphere();
    if (!on_equator) continue;
    EXPECT_EQ(boundary, hemisphere() ? 1 : 0) << id->to_string();
  }
}

std::string test_name(const ::testing::TestParamInfo<ShapeKind>& param) {
  return std::string(shape_name(param.param));
}

INSTANTIATE_TEST_SUITE_P(AllShapes, PointLocationTest,
                         ::testing::ValuesIn(all_shapes().begin(), all_shapes().end()), test_name);

TEST(PointLocation, IdsOfRootsTheShapeLacksAreRefused) {
  // "19-0" is a well-formed name, but the tetrahedron has four roots.
  const auto id = TriangleId::parse("19-0");
  ASSERT_TRUE(id);
  const BaseShape& tetrahedron = base_shape(ShapeKind::kTetrahedron);
  EXPECT_FALSE(belongs_to(tetrahedron, *id));
  EXPECT_FALSE(triangle_vertices(tetrahedron, *id));
  EXPECT_FALSE(edge_neighbour(tetrahedron, *id, 0));
  EXPECT_FALSE(edge_neighbour(base_shape(ShapeKind::kIcosahedron), *id, 3));
  EXPECT_FALSE(triangle_vertices(tetrahedron, TriangleId()));
  EXPECT_TRUE(triangle_vertices(base_shape(ShapeKind::kIcosahedron), *id));
}

}  // namespace
}  // namespace spherelet
