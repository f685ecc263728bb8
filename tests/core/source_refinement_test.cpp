#include "spherelet/core/source_refinement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "lat_lon_grid.h"
#include "param_names.h"
#include "spherelet/core/parallel.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {
namespace {

using testing_grid::cliff;
using testing_grid::Grid;
using testing_grid::kDegree;

// Angular distance in degrees from p to the cliff box's boundary region.
bool far_from_cliff(LatLon p) {
  return std::abs(p.lat) > 30 || p.lon < -10 || p.lon > 50;
}

struct CliffSource {
  Grid grid{1.0, cliff};
  GeodesicForest base;
  std::vector<double> base_values;
  SphereFunction source;
  explicit CliffSource(ShapeKind shape = ShapeKind::kIcosahedron) : base(shape, 4) {
    source = [this](const Vec3& p) { return grid.bilinear(to_lat_lon(p)); };
    const auto p = base.positions();
    for (uint32_t v = 0; v < base.vertex_count(4); ++v) base_values.push_back(source(p[v]));
  }
};

// The test's own drawing of a leaf: the pieces leaf_fan.h promises, listed case by case, and the
// gnomonic interpolation (projective barycentric weights) in the piece holding q.
double drawn_reference(const Vec3& q, const std::array<Vec3, 3>& v, const std::array<double, 3>& h,
                       const std::array<std::optional<std::pair<Vec3, double>>, 3>& mid) {
  struct Point {
    Vec3 p;
    double h;
  };
  std::vector<Point> pt = {{v[0], h[0]}, {v[1], h[1]}, {v[2], h[2]}};
  std::array<int, 3> m{-1, -1, -1};
  int count = 0;
  for (int e = 0; e < 3; ++e) {
    if (mid[e]) {
      m[e] = static_cast<int>(pt.size());
      pt.push_back({mid[e]->first, mid[e]->second});
      ++count;
    }
  }
  std::vector<std::array<int, 3>> pieces;
  if (count == 0) pieces = {{0, 1, 2}};
  if (count == 3) pieces = {{0, m[2], m[1]}, {m[2], 1, m[0]}, {m[1], m[0], 2}, {m[0], m[1], m[2]}};
  if (count == 1) {
    const int e = m[0] >= 0 ? 0 : m[1] >= 0 ? 1 : 2;
    pieces = {{e, (e + 1) % 3, m[e]}, {e, m[e], (e + 2) % 3}};
  }
  if (count == 2) {
    const int e = m[0] < 0 ? 0 : m[1] < 0 ? 1 : 2;
    const int a = m[(e + 2) % 3], b = m[(e + 1) % 3];
    pieces = {{e, a, b}, {a, (e + 1) % 3, (e + 2) % 3}, {a, (e + 2) % 3, b}};
  }
  for (const auto& k : pieces) {
    const Vec3 &a = pt[k[0]].p, &b = pt[k[1]].p, &c = pt[k[2]].p;
    const double wa = triple(q, b, c), wb = triple(q, c, a), wc = triple(q, a, b);
    if (wa < -1e-15 || wb < -1e-15 || wc < -1e-15) continue;
    return (wa * pt[k[0]].h + wb * pt[k[1]].h + wc * pt[k[2]].h) / (wa + wb + wc);
  }
  ADD_FAILURE() << "no piece holds the point";
  return 0;
}

// The surface at q as the test draws it from the refinement's forest and values: its own
// descent (point location level by level), corners and hanging midpoints.
double drawn_by_test(const CliffSource& s, const SourceRefinement& r, const Vec3& q) {
  const BaseShape& shape = s.base.shape();
  TriangleId id = *locate(shape, q, 4);
  while (r.subdivided(id)) {
    const auto child = locate(shape, q, id.level() + 1);
    if (!child || child->parent() != id) break;
    id = *child;
  }
  const SparseForest& f = r.forest();
  std::array<Vec3, 3> v;
  std::array<double, 3> h;
  const auto t = f.find(id);
  if (!t) {
    const Triangle& c = s.base.faces(4)[id.index()];
    for (int k = 0; k < 3; ++k) {
      v[k] = s.base.positions()[c[k]];
      h[k] = s.base_values[c[k]];
    }
  } else {
    for (int k = 0; k < 3; ++k) {
      v[k] = f.position(f.corners(*t)[k]);
      h[k] = r.value(f.corners(*t)[k]);
    }
  }
  std::array<std::optional<std::pair<Vec3, double>>, 3> mid;
  for (int e = 0; e < 3; ++e) {
    const Vec3 p = edge_midpoint(v[(e + 1) % 3], v[(e + 2) % 3]);
    if (const auto m = f.find_vertex(p)) {
      EXPECT_TRUE(t.has_value()) << "a base face outside the refined forest has a hanging vertex";
      mid[e] = std::make_pair(p, r.value(*m));
    }
  }
  return drawn_reference(q, v, h, mid);
}

class SourceRefinementBy : public testing::TestWithParam<Basis> {};

TEST_P(SourceRefinementBy, EverySampleWithinTheToleranceOfTheDrawnSurface) {
  const CliffSource s;
  const SourceRefinementOptions o{
      .tolerance = 5, .max_level = 16, .quantum = 1, .basis = GetParam()};
  const SourceRefinement r(s.base, s.base_values, s.source, s.grid, o);
  EXPECT_EQ(r.stats().over_tolerance, 0u);
  EXPECT_LE(r.stats().max_error, 5.0);
  EXPECT_GT(r.stats().passes, 3);
  std::vector<SourceSample> row;
  size_t checked = 0;
  double worst = 0;
  for (size_t i = 0; i < s.grid.row_count(); ++i) {
    double w = 0;
    s.grid.row(i, row, w);
    for (const SourceSample& x : row) {
      const Vec3 q = to_unit_vector(x.at);
      const double d = std::abs(drawn_by_test(s, r, q) - x.value);
      worst = std::max(worst, d);
      ++checked;
      ASSERT_LE(d, 5.0 + 1e-9) << x.at.lat << ", " << x.at.lon;
      ASSERT_NEAR(*r.drawn_at(q), drawn_by_test(s, r, q), 1e-9);
    }
  }
  EXPECT_EQ(checked, r.stats().samples);
  EXPECT_NEAR(worst, r.stats().max_error, 1e-9);
}

// Whether v lies on the great-circle arc from a to b, strictly between them.
bool on_edge(const Vec3& v, const Vec3& a, const Vec3& b) {
  if (std::abs(triple(v, a, b)) > 1e-12) return false;
  const double ab = dot(a, b);
  return dot(v, a) > ab + 1e-12 && dot(v, b) > ab + 1e-12;
}

// flat_bound against its definition by brute force, on every 61st face below the base level:
// the samples inside the face (the test's own containment) and every vertex on its edges.
TEST_P(SourceRefinementBy, FlatBoundsAreTheirDefinition) {
  const CliffSource s;
  const SourceRefinement r(s.base, s.base_values, s.source, s.grid,
                           {.tolerance = 20, .max_level = 12, .basis = GetParam()});
  const SparseForest& f = r.forest();
  const std::vector<SourceSample> all = s.grid.all();
  size_t checked = 0, with_edges = 0;
  for (uint32_t t = 0; t < f.triangle_count(); t += 61) {
    if (f.id(t).level() < 4) {
      EXPECT_EQ(r.flat_bound(t), 0.0);
      continue;
    }
    const auto& c = f.corners(t);
    const Vec3 &a = f.position(c[0]), &b = f.position(c[1]), &d = f.position(c[2]);
    auto flat = [&](const Vec3& q) {
      const double wa = triple(q, b, d), wb = triple(q, d, a), wc = triple(q, a, b);
      return (wa * r.value(c[0]) + wb * r.value(c[1]) + wc * r.value(c[2])) / (wa + wb + wc);
    };
    double sampled = 0, edge = 0;
    for (const SourceSample& x : all) {
      const Vec3 q = to_unit_vector(x.at);
      if (triple(q, b, d) >= -1e-13 && triple(q, d, a) >= -1e-13 && triple(q, a, b) >= -1e-13)
        sampled = std::max(sampled, std::abs(flat(q) - x.value));
    }
    for (uint32_t v = 0; v < f.vertex_count(); ++v) {
      const Vec3& p = f.position(v);
      if (on_edge(p, b, d) || on_edge(p, d, a) || on_edge(p, a, b))
        edge = std::max(edge, std::abs(r.value(v) - flat(p)));
    }
    with_edges += edge > 0;
    const double range = std::max({r.value(c[0]), r.value(c[1]), r.value(c[2])}) -
                         std::min({r.value(c[0]), r.value(c[1]), r.value(c[2])});
    double theta = 0;
    for (const Vec3& e : {a - b, b - d, d - a}) theta = std::max(theta, 2 * std::asin(norm(e) / 2));
    ASSERT_GE(r.flat_bound(t), sampled + edge - 1e-6) << f.id(t).to_string();
    ASSERT_LE(r.flat_bound(t), sampled + edge + 0.375 * theta * theta * range + 1e-3)
        << f.id(t).to_string();
    ++checked;
  }
  EXPECT_GT(checked, 100u);
  EXPECT_GT(with_edges, 10u);
}

// Samples on the icosahedron's edges (its edges from the poles lie on meridians, where the grid
// has a column): a cliff on the 0 meridian, and every face whose edge holds a sample credited with
// it, whichever side the walk down went: the bound of each face from the base level on is checked
// against every sample on its edges and inside it (those on its corners, and the grid's pole row,
// whose samples all sit on one vertex, are the vertex term's).
TEST_P(SourceRefinementBy, SamplesOnEdgesCountOnBothSides) {
  CliffSource s;
  s.grid = Grid(
      1.0, [](double lat, double lon) { return lat > 40 && lon > -5 && lon < 0 ? 900.0 : 0.0; });
  const auto p = s.base.positions();
  for (uint32_t v = 0; v < s.base.vertex_count(4); ++v) s.base_values[v] = s.source(p[v]);
  const SourceRefinement r(s.base, s.base_values, s.source, s.grid,
                           {.tolerance = 20, .max_level = 11, .basis = GetParam()});
  const SparseForest& f = r.forest();
  std::vector<SourceSample> all, row;
  for (size_t i = 0; i < s.grid.row_count(); ++i) {
    double w = 0;
    s.grid.row(i, row, w);
    for (const SourceSample& x : row)
      if (x.at.lat > 35 && x.at.lat < 90 && std::abs(x.at.lon) < 10) all.push_back(x);
  }
  size_t on_edges = 0;
  for (uint32_t t = 0; t < f.triangle_count(); ++t) {
    if (f.id(t).level() < 4) continue;
    const auto& c = f.corners(t);
    const Vec3 &a = f.position(c[0]), &b = f.position(c[1]), &d = f.position(c[2]);
    double sampled = 0;
    for (const SourceSample& x : all) {
      const Vec3 q = to_unit_vector(x.at);
      const double wa = triple(q, b, d), wb = triple(q, d, a), wc = triple(q, a, b);
      if (wa < -1e-13 || wb < -1e-13 || wc < -1e-13) continue;
      // A sample on a corner is the vertex term's (flat_bound's caller takes the larger).
      const int zeros = (std::abs(wa) < 1e-13) + (std::abs(wb) < 1e-13) + (std::abs(wc) < 1e-13);
      if (zeros >= 2) continue;
      on_edges += zeros == 1;
      const double h =
          (wa * r.value(c[0]) + wb * r.value(c[1]) + wc * r.value(c[2])) / (wa + wb + wc);
      sampled = std::max(sampled, std::abs(h - x.value));
    }
    ASSERT_GE(r.flat_bound(t), sampled - 1e-6) << f.id(t).to_string();
  }
  EXPECT_GT(on_edges, 50u);
}

// The faces of level j - 1 whose edge vertex v of level j halves and that are subdivided (those
// that made it), found by position: point location's face at v and the faces across its edges.
std::vector<TriangleId> made_by(const SourceRefinement& r, const BaseShape& shape, const Vec3& p,
                                int j) {
  std::vector<TriangleId> out;
  const auto at = locate(shape, p, j - 1);
  if (!at) return out;
  std::vector<TriangleId> near = {*at};
  for (int e = 0; e < 3; ++e) {
    if (const auto n = edge_neighbour(shape, *at, e)) near.push_back(n->id);
  }
  for (const TriangleId id : near) {
    const auto c = *triangle_vertices(shape, id);
    if ((on_edge(p, c[0], c[1]) || on_edge(p, c[1], c[2]) || on_edge(p, c[2], c[0])) &&
        r.subdivided(id))
      out.push_back(id);
  }
  return out;
}

// edge_errors against its definition found by position: for every vertex below the base level and
// every face F of levels 0..4 whose edge holds it (the test's own on_edge, tried on the face point
// location gives at the vertex and on the faces across its edges) and that a face outside F made
// (a client drawing F as a leaf draws no other), |value - P_F| with P_F from the base values at F's
// corners; 0 on the faces whose edges hold none. On the icosahedron and on the hemisphere, whose
// rim (the equator) crosses the cliff: vertices on it have no face across, and count for none.
TEST_P(SourceRefinementBy, EdgeErrorsAreTheirDefinitionByPosition) {
  for (ShapeKind kind : {ShapeKind::kIcosahedron, ShapeKind::kHemisphere}) {
    const Grid grid(1.0, cliff);
    const GeodesicForest base(kind, 4);
    const SphereFunction source = [&](const Vec3& p) { return grid.bilinear(to_lat_lon(p)); };
    const auto pos = base.positions();
    std::vector<double> values;
    for (uint32_t v = 0; v < base.vertex_count(4); ++v) values.push_back(source(pos[v]));
    const SourceRefinement r(base, values, source, grid,
                             {.tolerance = 20, .max_level = 10, .basis = GetParam()});
    const std::vector<int> levels = {0, 1, 2, 3, 4};
    const auto got = r.edge_errors(levels);
    ASSERT_EQ(got.size(), levels.size());
    std::vector<std::vector<double>> want(levels.size());
    for (size_t i = 0; i < levels.size(); ++i) want[i].assign(base.face_count(levels[i]), -1);
    const SparseForest& f = r.forest();
    const BaseShape& shape = base.shape();
    size_t on_rim = 0, inside_only = 0;
    for (uint32_t v = 0; v < f.vertex_count(); ++v) {
      if (f.vertex_level(v) <= 4) continue;
      const Vec3& p = f.position(v);
      on_rim += kind == ShapeKind::kHemisphere && p.z == 0;
      const std::vector<TriangleId> makers = made_by(r, shape, p, f.vertex_level(v));
      ASSERT_FALSE(makers.empty());
      for (size_t i = 0; i < levels.size(); ++i) {
        const auto at = locate(shape, p, levels[i]);
        ASSERT_TRUE(at.has_value());
        std::vector<TriangleId> near = {*at};
        for (int e = 0; e < 3; ++e) {
          if (const auto n = edge_neighbour(shape, *at, e)) near.push_back(n->id);
        }
        for (const TriangleId id : near) {
          const Triangle& c = base.faces(levels[i])[id.index()];
          const Vec3 &a = pos[c[0]], &b = pos[c[1]], &d = pos[c[2]];
          if (!on_edge(p, a, b) && !on_edge(p, b, d) && !on_edge(p, d, a)) continue;
          if (std::all_of(makers.begin(), makers.end(),
                          [&](TriangleId m) { return id.contains(m); })) {
            ++inside_only;
            continue;
          }
          const double wa = triple(p, b, d), wb = triple(p, d, a), wc = triple(p, a, b);
          const double flat =
              (wa * values[c[0]] + wb * values[c[1]] + wc * values[c[2]]) / (wa + wb + wc);
          double& w = want[i][id.index()];
          w = std::max(w, std::abs(r.value(v) - flat));
        }
      }
    }
    for (size_t i = 0; i < levels.size(); ++i) {
      ASSERT_EQ(got[i].size(), want[i].size());
      size_t with = 0;
      for (size_t k = 0; k < want[i].size(); ++k) {
        const double w = std::max(want[i][k], 0.0);
        with += want[i][k] >= 0;
        // To rounding: the test's interpolation is its own.
        EXPECT_GE(static_cast<double>(got[i][k]), w - 1e-9) << shape_name(kind) << " " << levels[i];
        EXPECT_NEAR(got[i][k], w, 1e-6 * (1 + w)) << shape_name(kind) << " " << levels[i];
      }
      EXPECT_GT(with, 0u) << shape_name(kind) << " level " << levels[i];
    }
    EXPECT_GT(inside_only, 0u) << shape_name(kind);  // the rule is exercised
    if (kind == ShapeKind::kHemisphere) {
      EXPECT_GT(on_rim, 0u);
    }
  }
}

// leaf_bound against its definition by brute force, on every 37th face from the base level: as
// flat_bound, with only the vertices on the face's edges that a face outside it made; and
// has_hanging_vertex, whether there is one.
TEST_P(SourceRefinementBy, LeafBoundsCountTheVerticesOfFinerNeighboursAlone) {
  const CliffSource s;
  const SourceRefinement r(s.base, s.base_values, s.source, s.grid,
                           {.tolerance = 20, .max_level = 12, .basis = GetParam()});
  const SparseForest& f = r.forest();
  const std::vector<SourceSample> all = s.grid.all();
  size_t checked = 0, tighter = 0, hanging = 0;
  for (uint32_t t = 0; t < f.triangle_count(); t += 37) {
    const TriangleId id = f.id(t);
    if (id.level() < 4) continue;
    const auto& c = f.corners(t);
    const Vec3 &a = f.position(c[0]), &b = f.position(c[1]), &d = f.position(c[2]);
    auto flat = [&](const Vec3& q) {
      const double wa = triple(q, b, d), wb = triple(q, d, a), wc = triple(q, a, b);
      return (wa * r.value(c[0]) + wb * r.value(c[1]) + wc * r.value(c[2])) / (wa + wb + wc);
    };
    double edge = 0;
    bool hangs = false;
    for (uint32_t v = 0; v < f.vertex_count(); ++v) {
      const Vec3& p = f.position(v);
      if (!on_edge(p, b, d) && !on_edge(p, d, a) && !on_edge(p, a, b)) continue;
      const auto makers = made_by(r, f.shape(), p, f.vertex_level(v));
      if (std::any_of(makers.begin(), makers.end(),
                      [&](TriangleId m) { return !id.contains(m); })) {
        edge = std::max(edge, std::abs(r.value(v) - flat(p)));
        hangs = true;
      }
    }
    EXPECT_EQ(r.has_hanging_vertex(t), hangs) << id.to_string();
    hanging += hangs;
    EXPECT_LE(r.leaf_bound(t), r.flat_bound(t));
    if (!f.subdivided(t)) {
      EXPECT_EQ(r.leaf_bound(t), r.flat_bound(t)) << id.to_string();
      continue;
    }
    double sampled = 0;
    for (const SourceSample& x : all) {
      const Vec3 q = to_unit_vector(x.at);
      if (triple(q, b, d) >= -1e-13 && triple(q, d, a) >= -1e-13 && triple(q, a, b) >= -1e-13)
        sampled = std::max(sampled, std::abs(flat(q) - x.value));
    }
    const double range = std::max({r.value(c[0]), r.value(c[1]), r.value(c[2])}) -
                         std::min({r.value(c[0]), r.value(c[1]), r.value(c[2])});
    double theta = 0;
    for (const Vec3& e : {a - b, b - d, d - a}) theta = std::max(theta, 2 * std::asin(norm(e) / 2));
    ASSERT_GE(r.leaf_bound(t), sampled + edge - 1e-6) << id.to_string();
    ASSERT_LE(r.leaf_bound(t), sampled + edge + 0.375 * theta * theta * range + 1e-3)
        << id.to_string();
    tighter += r.leaf_bound(t) < r.flat_bound(t);
    ++checked;
  }
  EXPECT_GT(checked, 50u);
  EXPECT_GT(tighter, 10u);
  EXPECT_GT(hanging, 50u);
}

TEST_P(SourceRefinementBy, DeepVerticesAreTheSourceWithinHalfAQuantum) {
  const CliffSource s;
  const SourceRefinementOptions o{
      .tolerance = 4, .max_level = 14, .quantum = 0.5, .basis = GetParam()};
  const SourceRefinement r(s.base, s.base_values, s.source, s.grid, o);
  const SparseForest& f = r.forest();
  size_t deep = 0;
  for (uint32_t v = 0; v < f.vertex_count(); ++v) {
    if (f.vertex_level(v) <= 4) continue;
    ++deep;
    const double source = s.grid.bilinear(to_lat_lon(f.position(v)));
    ASSERT_LE(std::abs(r.value(v) - source), 0.25 + 1e-9);
  }
  EXPECT_EQ(deep, r.stats().deep_vertices);
  EXPECT_GT(deep, 1000u);
}

TEST_P(SourceRefinementBy, RestrictedNeighboursAtMostOneLevelApart) {
  const CliffSource s;
  const SourceRefinement r(s.base, s.base_values, s.source, s.grid,
                           {.tolerance = 5, .basis = GetParam()});
  const SparseForest& f = r.forest();
  size_t checked = 0;
  for (uint32_t t = 0; t < f.triangle_count(); ++t) {
    const TriangleId id = f.id(t);
    if (id.level() < 4 || !f.subdivided(t)) continue;
    for (int e = 0; e < 3; ++e) {
      const auto n = edge_neighbour(f.shape(), id, e);
      ASSERT_TRUE(n.has_value());
      ASSERT_TRUE(f.contains(n->id)) << id.to_string() << " edge " << e;
      ++checked;
    }
  }
  EXPECT_GT(checked, 0u);
}

TEST_P(SourceRefinementBy, RefinementStopsWhereTheSourceIsSmooth) {
  const CliffSource s;
  const SourceRefinement r(s.base, s.base_values, s.source, s.grid,
                           {.tolerance = 5, .basis = GetParam()});
  const SparseForest& f = r.forest();
  size_t near = 0, far = 0;
  int deepest = 0;
  for (uint32_t t = 0; t < f.triangle_count(); ++t) {
    const TriangleId id = f.id(t);
    if (id.level() < 4 || !f.subdivided(t)) continue;
    bool all_far = true;
    for (uint32_t v : f.corners(t)) all_far = all_far && far_from_cliff(to_lat_lon(f.position(v)));
    (all_far ? far : near) += 1;
    deepest = std::max(deepest, id.level() + 1);
  }
  EXPECT_EQ(far, 0u) << "smooth relief was refined";
  EXPECT_GT(near, 100u);
  EXPECT_GE(deepest, 9);
  EXPECT_EQ(r.level(), deepest);
  // The subdivided faces per level, as the stats count them, add up to the forest's.
  size_t counted = 0;
  for (size_t n : r.stats().subdivided) counted += n;
  EXPECT_EQ(counted, near + far);
}

// The progress rises after every batch of pieces and every pass of the join (one call each, and
// the end), stays in (0, 1), and ends at 1; it is never told before anything was measured.
TEST(SourceRefinement, ProgressRisesOncePerBatchAndPassToOne) {
  const CliffSource s;
  std::vector<double> told;
  const SourceRefinementOptions o{
      .tolerance = 5, .max_level = 16, .quantum = 1, .basis = Basis::kLinear};
  const SourceRefinement r(s.base, s.base_values, s.source, s.grid, o,
                           [&](double share) { told.push_back(share); });
  const size_t pieces = SourceRefinement::piece_count(s.base.shape(), 4, o);
  const size_t batch = 4 * static_cast<size_t>(worker_count());
  const size_t batches = (pieces + batch - 1) / batch;
  // Then the join: a pass per subdivision, the pass or two that asked for nothing, and the end.
  ASSERT_GE(told.size(), batches + 2);
  ASSERT_LE(told.size(), batches + static_cast<size_t>(r.stats().passes) + 3);
  EXPECT_EQ(told.back(), 1.0);
  for (size_t k = 0; k + 1 < told.size(); ++k) {
    EXPECT_GT(told[k], 0.0);
    EXPECT_LT(told[k], 1.0);
    EXPECT_LE(told[k], told[k + 1]);
  }
  EXPECT_LT(told.front(), 0.5);  // the first batch is not most of the work
  EXPECT_GT(told[told.size() - 2], told.front());
}

// Everything a refinement gives, compared value for value.
void expect_same_refinement(const SourceRefinement& a, const SourceRefinement& b) {
  const SparseForest &f = a.forest(), &g = b.forest();
  ASSERT_EQ(f.triangle_count(), g.triangle_count());
  ASSERT_EQ(f.vertex_count(), g.vertex_count());
  size_t differ = 0;
  for (uint32_t t = 0; t < f.triangle_count(); ++t) {
    differ += f.id(t) != g.id(t) || f.subdivided(t) != g.subdivided(t) ||
              a.flat_bound(t) != b.flat_bound(t) || a.leaf_bound(t) != b.leaf_bound(t) ||
              a.has_hanging_vertex(t) != b.has_hanging_vertex(t);
  }
  for (uint32_t v = 0; v < f.vertex_count(); ++v) {
    differ +=
        f.position(v) != g.position(v) || a.value(v) != b.value(v) || a.gamma(v) != b.gamma(v);
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(a.stats().max_error, b.stats().max_error);
  EXPECT_EQ(a.stats().rms, b.stats().rms);
  EXPECT_EQ(a.stats().relative_l1, b.stats().relative_l1);
  EXPECT_EQ(a.stats().asked, b.stats().asked);
  EXPECT_EQ(a.stats().subdivided, b.stats().subdivided);
}

void expect_split_is_single(ShapeKind shape) {
  const CliffSource s(shape);
  const SourceRefinementOptions o{
      .tolerance = 4, .max_level = 14, .quantum = 1, .basis = Basis::kLinear};
  const SourceRefinement single(s.base, s.base_values, s.source, s.grid, o);
  ASSERT_GT(single.level(), 8);  // the cliff refines deep, across many pieces' seams
  const uint32_t n = SourceRefinement::piece_count(s.base.shape(), 4, o);
  ASSERT_EQ(n, s.base.shape().root_count() * 16);
  std::vector<RefinedPiece> all;
  for (uint32_t k = 0; k < 4; ++k) {
    std::vector<uint32_t> share;
    for (uint32_t p = k; p < n; p += 4) share.push_back(p);
    if (k == 3) std::reverse(share.begin(), share.end());
    auto part = SourceRefinement::refine_pieces(s.base, s.base_values, s.source, s.grid, o, share);
    ASSERT_EQ(part.size(), share.size());
    for (auto& piece : part) all.push_back(std::move(piece));
  }
  std::reverse(all.begin(), all.end());
  const SourceRefinement joined(s.base, s.base_values, s.source, s.grid, o, all);
  expect_same_refinement(single, joined);
  // The piece that subdivided most, alone, refines as in its share.
  const auto busiest = std::max_element(all.begin(), all.end(), [](const auto& x, const auto& y) {
    return x.subdivided.size() < y.subdivided.size();
  });
  ASSERT_GT(busiest->subdivided.size(), 10u);
  const std::vector<uint32_t> one = {busiest->piece};
  const auto alone =
      SourceRefinement::refine_pieces(s.base, s.base_values, s.source, s.grid, o, one);
  EXPECT_EQ(alone[0], *busiest);
}

// A split build's core: the pieces refined in four shares, separately and in no order (each
// share's pieces interleaved, the last share's reversed), and then joined, are the single
// refinement, bit for bit, on the icosahedron, the octahedron and the hemisphere (whose rim has
// no face across); and a piece refined alone is the same as within any share.
TEST(SourceRefinement, PiecesRefinedInSharesAndJoinedAreTheSingleRefinement) {
  for (const ShapeKind shape :
       {ShapeKind::kIcosahedron, ShapeKind::kOctahedron, ShapeKind::kHemisphere}) {
    SCOPED_TRACE(std::string(shape_name(shape)));
    expect_split_is_single(shape);
  }
}

// Every share of every N covers the items once, in contiguous runs rising with K, each within
// one item's weight of total / N; K out of range gives none.
TEST(ShareByWeight, SharesCoverTheItemsOnceInBalancedRuns) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<uint64_t> w(1 + rng() % 400);
    for (auto& x : w) x = 1 + (rng() % 4 == 0 ? rng() % 100000 : rng() % 10);  // heavy few
    const uint64_t total = std::accumulate(w.begin(), w.end(), uint64_t{0});
    const uint64_t heaviest = *std::max_element(w.begin(), w.end());
    for (uint32_t parts : {1u, 2u, 3u, 4u, 7u, 16u}) {
      std::vector<uint32_t> all;
      for (uint32_t k = 1; k <= parts; ++k) {
        const auto share = share_by_weight(w, k, parts);
        uint64_t mine = 0;
        for (size_t i = 0; i < share.size(); ++i) {
          if (i > 0) {
            ASSERT_EQ(share[i], share[i - 1] + 1);
          }
          mine += w[share[i]];
        }
        if (!all.empty() && !share.empty()) {
          ASSERT_EQ(share.front(), all.back() + 1);
        }
        all.insert(all.end(), share.begin(), share.end());
        EXPECT_LE(mine * parts, total + heaviest * parts);
      }
      ASSERT_EQ(all.size(), w.size());
      for (uint32_t i = 0; i < all.size(); ++i) ASSERT_EQ(all[i], i);
    }
  }
  const std::vector<uint64_t> w = {5, 5, 5, 5};
  EXPECT_EQ(share_by_weight(w, 2, 2), (std::vector<uint32_t>{2, 3}));
  EXPECT_TRUE(share_by_weight(w, 0, 2).empty());
  EXPECT_TRUE(share_by_weight(w, 3, 2).empty());
}

// refine_part's shares are share_by_weight's over the pieces' samples (plus one), counted here
// by the test's own point location; each share refined is refine_pieces of those pieces.
TEST(SourceRefinement, APartIsItsShareOfThePiecesBySamples) {
  const CliffSource s;
  const SourceRefinementOptions o{
      .tolerance = 10, .max_level = 10, .quantum = 1, .basis = Basis::kLinear};
  std::vector<uint64_t> weight(SourceRefinement::piece_count(s.base.shape(), 4, o), 1);
  std::vector<SourceSample> row;
  for (size_t r = 0; r < s.grid.row_count(); ++r) {
    double w = 0;
    s.grid.row(r, row, w);
    for (const auto& x : row) ++weight[locate(s.base.shape(), to_unit_vector(x.at), 2)->index()];
  }
  size_t pieces = 0;
  for (uint32_t k = 1; k <= 3; ++k) {
    const auto part =
        SourceRefinement::refine_part(s.base, s.base_values, s.source, s.grid, o, k, 3);
    const auto share = share_by_weight(weight, k, 3);
    const auto same =
        SourceRefinement::refine_pieces(s.base, s.base_values, s.source, s.grid, o, share);
    EXPECT_EQ(part, same) << "part " << k;
    pieces += part.size();
  }
  EXPECT_EQ(pieces, weight.size());
  EXPECT_THROW(SourceRefinement::refine_part(s.base, s.base_values, s.source, s.grid, o, 0, 3),
               std::invalid_argument);
  EXPECT_THROW(SourceRefinement::refine_part(s.base, s.base_values, s.source, s.grid, o, 4, 3),
               std::invalid_argument);
  EXPECT_THROW(SourceRefinement::refine_part(s.base, s.base_values, s.source, s.grid, o, 1, 321),
               std::invalid_argument);
}

// The join refuses a piece missing, given twice or out of range, and a face outside L..M-1;
// refine_pieces refuses a share out of range or with a piece twice. Each message names the piece.
TEST(SourceRefinement, TheJoinRefusesPiecesMissingTwiceOrCorrupt) {
  const CliffSource s;
  const SourceRefinementOptions o{
      .tolerance = 20, .max_level = 8, .quantum = 1, .basis = Basis::kLinear};
  const uint32_t n = SourceRefinement::piece_count(s.base.shape(), 4, o);
  std::vector<uint32_t> every(n);
  for (uint32_t p = 0; p < n; ++p) every[p] = p;
  const auto all =
      SourceRefinement::refine_pieces(s.base, s.base_values, s.source, s.grid, o, every);
  auto refused = [&](std::vector<RefinedPiece> pieces) -> std::string {
    try {
      const SourceRefinement r(s.base, s.base_values, s.source, s.grid, o, pieces);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  auto without_7 = all;
  without_7.erase(without_7.begin() + 7);
  EXPECT_EQ(refused(without_7), "piece 7 is missing (319 of 320 given)");
  auto twice = all;
  twice.push_back(all[12]);
  EXPECT_EQ(refused(twice), "piece 12 is given twice");
  auto beyond = all;
  beyond[3].piece = 320;
  EXPECT_EQ(refused(beyond), "piece 320 is out of range (there are 320)");
  auto shallow = all;
  shallow[5].subdivided.push_back(TriangleId::from_index(3, 0));
  EXPECT_EQ(refused(shallow), "piece 5 holds a face not of a level in 4..7");
  auto deep = all;
  deep[6].subdivided.push_back(TriangleId::from_index(8, 0));
  EXPECT_EQ(refused(deep), "piece 6 holds a face not of a level in 4..7");
  EXPECT_EQ(refused(all), "");
  const std::vector<uint32_t> out_of_range = {0, 400}, repeated = {2, 2};
  EXPECT_THROW(
      SourceRefinement::refine_pieces(s.base, s.base_values, s.source, s.grid, o, out_of_range),
      std::invalid_argument);
  EXPECT_THROW(
      SourceRefinement::refine_pieces(s.base, s.base_values, s.source, s.grid, o, repeated),
      std::invalid_argument);
}

TEST(SourceRefinement, RefusesOptionsOutOfRange) {
  const CliffSource s;
  auto build = [&](SourceRefinementOptions o) {
    return SourceRefinement(s.base, s.base_values, s.source, s.grid, o);
  };
  EXPECT_THROW(build({.tolerance = -1}), std::invalid_argument);
  EXPECT_THROW(build({.tolerance = std::nan("")}), std::invalid_argument);
  EXPECT_THROW(build({.tolerance = 0.9, .quantum = 1}), std::invalid_argument);
  EXPECT_NO_THROW(build({.tolerance = 1000, .quantum = 1}));
  EXPECT_THROW(build({.tolerance = 5, .max_level = 4}), std::invalid_argument);
  EXPECT_THROW(build({.tolerance = 5, .max_level = 30}), std::invalid_argument);
  EXPECT_THROW(build({.tolerance = 5, .quantum = 0}), std::invalid_argument);
  EXPECT_THROW(build({.tolerance = 5, .basis = Basis::kBioHaar}), std::invalid_argument);
  EXPECT_THROW(build({.tolerance = 5, .piece_level = -1}), std::invalid_argument);
  EXPECT_NO_THROW(build({.tolerance = 1000, .piece_level = 9}));  // min(P, L): one piece a face
}

INSTANTIATE_TEST_SUITE_P(Predictions, SourceRefinementBy,
                         testing::Values(Basis::kLinear, Basis::kLiftedButterfly),
                         testing_names::basis_param_name);

}  // namespace
}  // namespace spherelet
