#include "spherelet/service/forest_service.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <tuple>
#include <utility>

#include "etopo60_forest.h"
#include "param_names.h"
#include "spherelet/core/error_bound.h"
#include "spherelet/core/patch_layout.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/wavelet_transform.h"
#include "spherelet/store/forest_builder.h"

namespace spherelet {
namespace {

namespace fs = std::filesystem;

// Relief-like test data: a few sharp ridges and a rough band, metres.
double relief(const Vec3& p) {
  const double ridge = 3000 * std::exp(-200 * (p.x - 0.3) * (p.x - 0.3));
  const double rough = 500 * std::sin(40 * p.y) * std::cos(25 * p.z);
  return ridge + rough - 2000 * p.z * p.z;
}

struct Fixture {
  std::string path;
  std::unique_ptr<ForestService> service;
  std::unique_ptr<GeodesicForest> forest;
  std::unique_ptr<WaveletTransform> transform;
  FlatVector<double> full;  // the representation at every finest vertex
};

// The source's own samples: relief on a 1-degree longitude/latitude grid (cell centres), which the
// bounds of a version-3 forest hold at.
class GridSamples final : public SourceSamples {
 public:
  size_t row_count() const override { return 180; }
  void row(size_t r, std::vector<SourceSample>& out, double& weight) const override {
    const double lat = -89.5 + static_cast<double>(r);
    weight = std::cos(lat * std::numbers::pi / 180);
    out.clear();
    for (int k = 0; k < 360; ++k) {
      const LatLon at{lat, -179.5 + k};
      out.push_back({at, relief(to_unit_vector(at))});
    }
  }
};

// A forest of `basis` on `shape`, in format `version`: 3 (bounds against the source, here relief
// at the grid's samples and at the finest vertices) or 2 (as written before: bounds against the
// representation at its vertices).
Fixture& fixture(Basis basis, ShapeKind shape = ShapeKind::kIcosahedron,
                 uint32_t version = ForestHeader::kVersion) {
  static std::map<std::tuple<Basis, ShapeKind, uint32_t>, Fixture> all;
  Fixture& f = all[{basis, shape, version}];
  if (f.service) return f;
  BuildOptions o;
  o.shape = shape;
  o.basis = basis;
  o.level = 6;
  o.band = 2;
  o.quantum = 0.25;
  o.format_version = version;
  if (version < 3) o.lifting = LiftingIntegrals::kLocal;  // what version 2 files were built with
  const GridSamples samples;
  const BuiltForest built = build_forest(o, relief, {}, version >= 3 ? &samples : nullptr);
  f.path = (fs::temp_directory_path() /
            ("spherelet-service-" + std::string(basis_name(basis)) + "-" +
             std::string(shape_name(shape)) + "-v" + std::to_string(version) + ".forest"))
               .string();
  std::string error;
  EXPECT_TRUE(write_forest(f.path, built.header, built.patches, &error)) << error;
  f.service = ForestService::open(f.path, &error);
  EXPECT_TRUE(f.service) << error;
  f.forest = std::make_unique<GeodesicForest>(o.shape, o.level);
  f.transform = make_transform(*f.forest, basis, f.service->header().lifting);
  EXPECT_TRUE(load_coefficients(f.service->store(), *f.forest, f.full, &error)) << error;
  f.transform->synthesise(f.full, 0, o.level);
  return f;
}

// What a client holding `patches` synthesises: those patches' gammas, zero elsewhere.
FlatVector<double> client_synthesis(const Fixture& f, const std::vector<TriangleId>& patches) {
  const ForestHeader& h = f.service->header();
  const PatchLayout layout(*f.forest, h.band);
  FlatVector<double> c(f.forest->vertex_count(h.level), 0.0);
  std::copy(h.root_lambda.begin(), h.root_lambda.end(), c.begin());
  for (TriangleId t : patches) {
    const auto p = f.service->patch(t);
    EXPECT_TRUE(p);
    std::string error;
    EXPECT_TRUE(apply_patch(layout, t, p->coefficients, p->coefficient_count, h.quantum, c, &error))
        << error;
  }
  f.transform->synthesise(c, 0, h.level);
  return c;
}

double max_difference_in_box(const Fixture& f, const FlatVector<double>& client,
                             const LatLonBox& box) {
  double worst = 0;
  const auto pos = f.forest->positions();
  for (size_t v = 0; v < client.size(); ++v) {
    if (box.contains(to_lat_lon(pos[v]))) worst = std::max(worst, std::abs(client[v] - f.full[v]));
  }
  return worst;
}

const LatLonBox kBoxes[] = {
    {170, -20, -160, 15},  // across the antimeridian
    {-180, 70, 180, 90},   // the north pole
    {10, 44, 12, 46},      // small
    {-180, -90, 180, 90},  // the whole globe
};

// A file built before 2026-12-17 holds the magnitude stop bound U_a at every patch level (the same
// format, version 2): it is served by the same rule and meets the bound the same way; its coarse
// levels' bounds are the looser ones (error_bound.h, patch_stop_bounds), so it sends more there.
// Against the representation (format version 2, where both kinds of vertex stop bound were
// written).
TEST(ForestService, AFileWithTheEarlierMagnitudeBoundsMeetsTheBoundAndSendsMore) {
  const Fixture& now = fixture(Basis::kLiftedButterfly, ShapeKind::kIcosahedron, 2);
  BuildOptions o;
  o.basis = Basis::kLiftedButterfly;
  o.level = 6;
  o.band = 2;
  o.quantum = 0.25;
  o.format_version = 2;
  o.lifting = LiftingIntegrals::kLocal;  // version 2 records finest and local only
  BuiltForest built = build_forest(o, relief);
  FlatVector<double> c;
  std::string error;
  ASSERT_TRUE(load_coefficients(now.service->store(), *now.forest, c, &error)) << error;
  const auto& vt = dynamic_cast<const VertexTransform&>(*now.transform);
  const std::vector<int>& levels = built.patches.patch_levels;
  const auto magnitude = stop_bounds(vt, c, levels);
  for (size_t k = 0; k < levels.size(); ++k) {
    for (size_t f = 0; f < magnitude[k].size(); ++f) {
      built.patches.entries[k][f].stop_bound = magnitude[k][f];
    }
  }
  Fixture old;
  old.path = (fs::temp_directory_path() / "spherelet-service-magnitude-bounds.forest").string();
  ASSERT_TRUE(write_forest(old.path, built.header, built.patches, &error)) << error;
  old.service = ForestService::open(old.path, &error);
  ASSERT_TRUE(old.service) << error;
  EXPECT_EQ(old.service->header().version, 2u);
  old.forest = std::make_unique<GeodesicForest>(o.shape, o.level);
  old.transform = make_transform(*old.forest, o.basis, old.service->header().lifting);
  old.full = now.full;
  size_t more = 0;
  for (const LatLonBox& box : kBoxes) {
    for (double e : {10.0, 100.0, 1000.0, 3000.0, 10000.0}) {
      const auto patches = old.service->region(box, e);
      EXPECT_LE(max_difference_in_box(old, client_synthesis(old, patches), box), e);
      const auto ours = now.service->region(box, e);
      EXPECT_LE(max_difference_in_box(now, client_synthesis(now, ours), box), e);
      const size_t fewer = ours.size();
      EXPECT_LE(fewer, patches.size()) << "E " << e;
      more += patches.size() - std::min(fewer, patches.size());
    }
  }
  EXPECT_GT(more, 0u);
  // The finest patch level's bounds are the same; the coarser ones never tighter.
  for (size_t k = 0; k < levels.size(); ++k) {
    for (uint64_t f = 0; f < magnitude[k].size(); ++f) {
      const TriangleId t = TriangleId::from_index(levels[k], f);
      if (k + 1 == levels.size()) {
        EXPECT_EQ(old.service->store().stop_bound(t), now.service->store().stop_bound(t));
      } else {
        EXPECT_GE(old.service->store().stop_bound(t), now.service->store().stop_bound(t));
      }
    }
  }
}

class ForestServiceBases : public ::testing::TestWithParam<Basis> {};

// The promise of version-2 forests: the client's synthesis of what it holds, to the finest level,
// within E of the representation at every finest vertex in the box. From version 3 a client draws
// flat triangles and the promise is against the source at the samples and the vertices it draws
// (its stop bounds count only those: error_bound.h, patch_drawn_bounds), checked for every basis
// by SourcePromiseBases in tests/web-client/source_promise_test.cpp.
TEST_P(ForestServiceBases, RegionMeetsTheErrorBoundAtEveryVertexInTheBox) {
  const Fixture& f = fixture(GetParam(), ShapeKind::kIcosahedron, 2);
  for (const LatLonBox& box : kBoxes) {
    for (double e : {1.0, 10.0, 100.0, 1000.0}) {
      const auto patches = f.service->region(box, e);
      const double worst = max_difference_in_box(f, client_synthesis(f, patches), box);
      EXPECT_LE(worst, e) << "box " << box.west << "," << box.south << "," << box.east << ","
                          << box.north << " E " << e << " patches " << patches.size();
    }
  }
}

TEST_P(ForestServiceBases, RegionIsOrderedCoarseToFineWithoutRepeats) {
  const Fixture& f = fixture(GetParam());
  const auto patches = f.service->region(kBoxes[0], 1);
  ASSERT_FALSE(patches.empty());
  std::set<TriangleId> unique(patches.begin(), patches.end());
  EXPECT_EQ(unique.size(), patches.size());
  for (size_t i = 1; i < patches.size(); ++i) {
    EXPECT_LE(patches[i - 1].level(), patches[i].level());
  }
}

// Progressive: a smaller bound only adds patches, and `have` sends just the addition.
TEST_P(ForestServiceBases, HaveSendsOnlyWhatTheClientLacks) {
  const Fixture& f = fixture(GetParam());
  const LatLonBox& box = kBoxes[2];
  const auto coarse = f.service->region(box, 1000);
  const auto fine = f.service->region(box, 1);
  const std::set<TriangleId> fine_set(fine.begin(), fine.end());
  for (TriangleId t : coarse) EXPECT_TRUE(fine_set.contains(t)) << t.to_string();
  const auto rest = f.service->region(box, 1, 1000);
  EXPECT_EQ(rest.size() + coarse.size(), fine.size());
  std::vector<TriangleId> both = coarse;
  both.insert(both.end(), rest.begin(), rest.end());
  EXPECT_LE(max_difference_in_box(f, client_synthesis(f, both), box), 1.0);
}

TEST_P(ForestServiceBases, HaveAtOrBelowTheBoundLeavesNothingToSend) {
  const Fixture& f = fixture(GetParam());
  EXPECT_TRUE(f.service->region(kBoxes[3], 100, 100).empty());
  EXPECT_TRUE(f.service->region(kBoxes[3], 100, 10).empty());
}

TEST_P(ForestServiceBases, LargerBoundsNeedFewerPatches) {
  const Fixture& f = fixture(GetParam());
  const size_t all = f.service->region(kBoxes[3], 0).size();
  const size_t some = f.service->region(kBoxes[3], 1500).size();
  EXPECT_LT(some, all);
  EXPECT_EQ(f.service->region(kBoxes[3], 1e9).size(), 0u);
}

TEST_P(ForestServiceBases, ElevationIsTheRepresentationAtAVertex) {
  const Fixture& f = fixture(GetParam());
  const auto pos = f.forest->positions();
  for (uint32_t v : {0u, 17u, 999u, 30000u}) {
    const auto e = f.service->elevation(to_lat_lon(pos[v]), 0);
    ASSERT_TRUE(e);
    EXPECT_NEAR(e->value, f.full[v], 1e-6 * (1 + std::abs(f.full[v])));
    // Everything held: the finest level, with the bound against the source there.
    const int L = f.service->header().level;
    EXPECT_EQ(e->level, L);
    const auto t = locate(base_shape(f.service->header().shape), to_lat_lon(pos[v]), L);
    EXPECT_EQ(e->bound, f.service->store().stop_bound(*t));
    EXPECT_LE(e->bound, f.service->header().tolerance);
  }
}

// With a bound, the value is the truncated representation's, and within the bound of the full one.
// Against the representation (format version 2): at the finest vertices.
TEST_P(ForestServiceBases, ElevationMeetsItsBound) {
  const Fixture& f = fixture(GetParam(), ShapeKind::kIcosahedron, 2);
  const auto pos = f.forest->positions();
  for (double e : {10.0, 300.0, 3000.0}) {
    for (uint32_t v = 0; v < f.full.size(); v += 997) {
      const auto got = f.service->elevation(to_lat_lon(pos[v]), e);
      ASSERT_TRUE(got);
      EXPECT_LE(got->bound, e);
      EXPECT_LE(std::abs(got->value - f.full[v]), got->bound + 1e-6) << v << " E " << e;
      EXPECT_LE(got->level, f.service->header().level);
    }
  }
}

// Against the representation (format version 2): between vertices too, `bound` bounds the
// distance from the full-resolution surface (interpolated in its finest triangle) at any point,
// and at E = 0 the value is that surface's.
TEST_P(ForestServiceBases, ElevationMeetsItsBoundBetweenVertices) {
  const Fixture& f = fixture(GetParam(), ShapeKind::kIcosahedron, 2);
  double scale = 0;
  for (double v : f.full) scale = std::max(scale, std::abs(v));
  for (double e : {0.0, 1e-9, 10.0, 300.0, 3000.0}) {
    for (int i = 0; i < 400; ++i) {
      // A spiral of points over the whole sphere, off the vertices.
      const LatLon p{std::asin(1 - (2 * i + 1) / 400.0) * 180 / std::numbers::pi,
                     std::fmod(137.50776 * i, 360.0) - 180};
      const auto got = f.service->elevation(p, e);
      ASSERT_TRUE(got);
      const auto full = evaluate(*f.forest, GetParam(), f.full, p);
      ASSERT_TRUE(full);
      EXPECT_LE(got->bound, e);
      EXPECT_LE(std::abs(got->value - *full), got->bound + 1e-9 * scale)
          << p.lat << "," << p.lon << " E " << e;
    }
  }
}

// Against the source (format version 3): at every source sample, the value a client draws there
// is within its bound of the source, and the bound within max(E, the tolerance).
TEST_P(ForestServiceBases, ElevationMeetsItsBoundAgainstTheSourceAtItsSamples) {
  const Fixture& f = fixture(GetParam());
  const double tolerance = f.service->header().tolerance;
  EXPECT_GT(tolerance, 0);
  std::vector<SourceSample> row;
  double weight = 0;
  size_t checked = 0;
  for (double e : {0.0, 10.0, 300.0, 3000.0}) {
    for (size_t r = 0; r < GridSamples().row_count(); r += 7) {
      GridSamples().row(r, row, weight);
      for (size_t k = 0; k < row.size(); k += 11) {
        const auto got = f.service->elevation(row[k].at, e);
        ASSERT_TRUE(got);
        EXPECT_LE(std::abs(got->value - row[k].value), got->bound)
            << row[k].at.lat << "," << row[k].at.lon << " E " << e;
        EXPECT_LE(got->bound, std::max(e, tolerance));
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 3000u);
}

// elevations() in one walk is elevation() point by point, on every basis and format, at the
// source's samples (whose values bound it, above) and between them.
TEST_P(ForestServiceBases, ElevationsInOneWalkAreThePointsOneByOne) {
  const Fixture& f = fixture(GetParam());
  std::vector<LatLon> points;
  for (int k = 0; k < 400; ++k) points.push_back({-89.0 + 0.44 * k, -179.0 + 0.9 * k});
  points.push_back(points.front());  // a repeat reads the memo
  for (double e : {0.0, 10.0, 300.0}) {
    const auto all = f.service->elevations(points, e);
    ASSERT_EQ(all.size(), points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const auto one = f.service->elevation(points[i], e);
      ASSERT_EQ(all[i].has_value(), one.has_value());
      if (!one) continue;
      EXPECT_EQ(all[i]->value, one->value) << i;
      EXPECT_EQ(all[i]->bound, one->bound) << i;
      EXPECT_EQ(all[i]->level, one->level) << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Bases, ForestServiceBases,
                         ::testing::Values(Basis::kLinear, Basis::kLiftedLinear, Basis::kQuadratic,
                                           Basis::kLiftedQuadratic, Basis::kButterfly,
                                           Basis::kLiftedButterfly),
                         testing_names::basis_param_name);

// At E = 0 the region holds every gamma whose wavelet reaches into the box (a stop bound of 0
// means every dropped gamma is 0), so what a client synthesises is the full-resolution
// representation there, to rounding; a tiny E may drop nothing that is not 0 either. Catches a
// closure too small for a basis' reach, which a bound of a metre hides.
class ForestServiceExact : public ::testing::TestWithParam<testing_names::BasisOnShape> {};

TEST_P(ForestServiceExact, RegionAtZeroErrorIsTheFullResolutionInTheBox) {
  const auto [basis, shape] = GetParam();
  const Fixture& f = fixture(basis, shape);
  double scale = 0;
  for (double v : f.full) scale = std::max(scale, std::abs(v));
  for (const LatLonBox& box : kBoxes) {
    for (double e : {0.0, 1e-9}) {
      const auto patches = f.service->region(box, e);
      const double worst = max_difference_in_box(f, client_synthesis(f, patches), box);
      EXPECT_LE(worst, 1e-9 * scale) << "box " << box.west << "," << box.south << "," << box.east
                                     << "," << box.north << " E " << e;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Bases, ForestServiceExact,
    ::testing::Combine(::testing::Values(Basis::kLinear, Basis::kLiftedLinear, Basis::kQuadratic,
                                         Basis::kLiftedQuadratic, Basis::kButterfly,
                                         Basis::kLiftedButterfly),
                       ::testing::Values(ShapeKind::kIcosahedron, ShapeKind::kHemisphere)),
    testing_names::basis_on_shape_name);

// The region rule as first written: depth first from the roots, then each chosen triangle's own
// ring of closure_rings() steps across edges, walked from the root for every triangle.
std::vector<TriangleId> reference_region(const ForestService& s, const LatLonBox& box, double e,
                                         int depth) {
  const ForestStore& st = s.store();
  const BaseShape& shape = base_shape(s.header().shape);
  const int L = s.header().level;
  std::vector<TriangleId> chosen, stack;
  std::set<TriangleId> seen;
  for (uint32_t r = shape.root_count(); r-- > 0;) stack.push_back(TriangleId::root(r));
  while (!stack.empty()) {
    const TriangleId t = stack.back();
    stack.pop_back();
    const auto c = triangle_vertices(shape, t);
    if (!c || !box.may_intersect((*c)[0], (*c)[1], (*c)[2]) || st.stop_bound(t) <= e) continue;
    chosen.push_back(t);
    seen.insert(t);
    const int last = st.patch(t)->last_level;
    if (last >= L) continue;
    const uint64_t per = uint64_t{1} << (2 * (last - t.level()));
    for (uint64_t k = 0; k < per; ++k)
      stack.push_back(TriangleId::from_index(last, t.index() * per + k));
  }
  const size_t n = chosen.size();
  for (size_t i = 0; i < n; ++i) {
    std::vector<TriangleId> ring = {chosen[i]}, visited = ring, next;
    for (int d = 0; d < depth; ++d) {
      next.clear();
      for (TriangleId t : ring) {
        for (int k = 0; k < 3; ++k) {
          const auto nb = edge_neighbour(shape, t, k);
          if (!nb || std::find(visited.begin(), visited.end(), nb->id) != visited.end()) continue;
          visited.push_back(nb->id);
          next.push_back(nb->id);
          if (seen.insert(nb->id).second) chosen.push_back(nb->id);
        }
      }
      ring.swap(next);
    }
  }
  std::sort(chosen.begin(), chosen.end(), [](TriangleId x, TriangleId y) {
    return x.level() != y.level() ? x.level() < y.level() : x < y;
  });
  return chosen;
}

TEST_P(ForestServiceBases, RegionEqualsThePerSeedRule) {
  const Fixture& f = fixture(GetParam());
  for (const LatLonBox& box : kBoxes) {
    for (double e : {0.0, 10.0, 300.0}) {
      EXPECT_EQ(
          f.service->region(box, e),
          reference_region(*f.service, box, e, closure_rings(GetParam(), ShapeKind::kIcosahedron)))
          << box.west << "," << box.south << " E " << e;
    }
  }
}

// Before session 4 the closure walked 3 rings for Linear and 5 for Quadratic and Butterfly; their
// wavelets reach 1, 3 and 4 (ClosureReach), so the measured counts send fewer patches for the same
// promise (RegionMeetsTheErrorBoundAtEveryVertexInTheBox, ForestServiceExact).
TEST(ForestService, MeasuredClosureSendsFewerPatchesThanTheFixedRings) {
  const std::pair<Basis, int> old[] = {
      {Basis::kLinear, 3}, {Basis::kQuadratic, 5}, {Basis::kButterfly, 5}};
  for (const auto& [basis, rings] : old) {
    const Fixture& f = fixture(basis);
    for (double e : {0.0, 10.0, 100.0}) {
      const size_t now = f.service->region(kBoxes[2], e).size();
      const size_t before = reference_region(*f.service, kBoxes[2], e, rings).size();
      EXPECT_LT(now, before) << basis_name(basis) << " E " << e;
    }
  }
}

// RegionWalk hands out one patch level per step, coarse to fine, each sorted: region() cut there.
TEST_P(ForestServiceBases, RegionWalkGivesOneLevelPerStep) {
  const Fixture& f = fixture(GetParam());
  for (std::optional<double> have : {std::optional<double>(), std::optional<double>(300.0)}) {
    RegionWalk walk(*f.service, kBoxes[0], 1, have);
    std::vector<TriangleId> all;
    int last_level = -1;
    size_t steps = 0;
    while (true) {
      const size_t before = all.size();
      if (!walk.next(all)) break;
      ++steps;
      ASSERT_GT(all.size(), before);
      const int level = all[before].level();
      EXPECT_GT(level, last_level);
      for (size_t i = before; i < all.size(); ++i) EXPECT_EQ(all[i].level(), level);
      EXPECT_TRUE(std::is_sorted(all.begin() + static_cast<std::ptrdiff_t>(before), all.end()));
      last_level = level;
    }
    if (!have) {
      EXPECT_GT(steps, 1u);
    }
    EXPECT_EQ(all, f.service->region(kBoxes[0], 1, have));
    EXPECT_FALSE(walk.next(all));  // done stays done
  }
}

// The fixtures are built with the refined local lifting rule (BuildOptions' default), so every
// vertex basis, lifted or not, is synthesised from the store alone.
TEST_P(ForestServiceBases, ElevationNeedsNoDenseTablesWithTheLocalRule) {
  ASSERT_EQ(fixture(GetParam()).service->header().lifting, LiftingIntegrals::kLocalRefined);
  EXPECT_TRUE(fixture(GetParam()).service->sparse_elevation());
}

// The service synthesises with the rule its file records: its elevations are the synthesis with
// that rule, and not with the other one.
TEST(ForestService, ElevationUsesTheLiftingRuleTheFileRecords) {
  for (LiftingIntegrals rule : all_lifting_integrals()) {
    BuildOptions o;
    o.shape = ShapeKind::kOctahedron;
    o.basis = Basis::kLiftedButterfly;
    o.lifting = rule;
    o.level = 5;
    o.band = 2;
    o.quantum = 0.25;
    const BuiltForest built = build_forest(o, relief);
    const std::string path =
        (fs::temp_directory_path() /
         ("spherelet-service-rule-" + std::string(lifting_integrals_name(rule)) + ".forest"))
            .string();
    std::string error;
    ASSERT_TRUE(write_forest(path, built.header, built.patches, &error)) << error;
    const auto service = ForestService::open(path, &error);
    ASSERT_TRUE(service) << error;
    EXPECT_EQ(service->header().lifting, rule);
    // The paper's rule rests on integrals down to level L: dense tables (store_synthesis.h).
    EXPECT_EQ(service->sparse_elevation(), rule != LiftingIntegrals::kFinest);
    const GeodesicForest forest(o.shape, o.level);
    FlatVector<double> same, other;
    ASSERT_TRUE(load_coefficients(service->store(), forest, same, &error)) << error;
    other = same;
    make_transform(forest, o.basis, rule)->synthesise(same, 0, o.level);
    const LiftingIntegrals wrong = rule == LiftingIntegrals::kLocal
                                       ? LiftingIntegrals::kLocalRefined
                                       : LiftingIntegrals::kLocal;
    make_transform(forest, o.basis, wrong)->synthesise(other, 0, o.level);
    double differs = 0;
    const auto pos = forest.positions();
    for (uint32_t v = 0; v < same.size(); v += 101) {
      const auto e = service->elevation(to_lat_lon(pos[v]), 0);
      ASSERT_TRUE(e);
      EXPECT_NEAR(e->value, same[v], 1e-6 * (1 + std::abs(same[v])));
      EXPECT_EQ(same[v], built.representation[v]);
      differs = std::max(differs, std::abs(other[v] - same[v]));
    }
    EXPECT_GT(differs, 1e-3) << lifting_integrals_name(rule);
    fs::remove(path);
  }
}

// has_patch answers what patch() would, without cutting: at every level down to one past the
// finest, for the first and last face below every possible root (the hemisphere has fewer roots
// than a triangle id can name), and for an invalid id.
TEST(ForestService, HasPatchIsWhetherPatchFindsOne) {
  for (ShapeKind shape : {ShapeKind::kIcosahedron, ShapeKind::kHemisphere}) {
    const ForestService& s = *fixture(Basis::kLinear, shape).service;
    const int L = s.header().level;
    const uint32_t roots = base_shape(shape).root_count();
    size_t found = 0;
    for (int level = 0; level <= L + 1; ++level) {
      const uint64_t per_root = uint64_t{1} << (2 * level);
      for (uint32_t r = 0; r < TriangleId::kMaxRoots; ++r) {
        for (uint64_t i : {r * per_root, (r + 1) * per_root - 1}) {
          const TriangleId id = TriangleId::from_index(level, i);
          SCOPED_TRACE(id.to_string());
          EXPECT_EQ(s.has_patch(id), s.patch(id).has_value());
          found += s.has_patch(id) ? 1 : 0;
          const bool patch_level = std::find(s.patch_levels().begin(), s.patch_levels().end(),
                                             level) != s.patch_levels().end() &&
                                   level < L;
          EXPECT_EQ(s.has_patch(id), patch_level && r < roots);
        }
      }
    }
    EXPECT_GT(found, 0u);
    EXPECT_FALSE(s.has_patch(TriangleId()));
  }
}

// digest() and patch_levels() are the store's: the same file opened twice has one digest, another
// file another; the patch levels run coarse to fine from the roots.
TEST(ForestService, DigestAndPatchLevelsAreTheStores) {
  const Fixture& f = fixture(Basis::kLinear);
  const ForestService& s = *f.service;
  EXPECT_EQ(s.digest(), s.store().digest());
  EXPECT_FALSE(s.digest().empty());
  std::string error;
  const auto again = ForestService::open(f.path, &error);
  ASSERT_TRUE(again) << error;
  EXPECT_EQ(again->digest(), s.digest());
  EXPECT_NE(fixture(Basis::kButterfly).service->digest(), s.digest());
  EXPECT_EQ(s.patch_levels(), s.store().patch_levels());
  ASSERT_FALSE(s.patch_levels().empty());
  EXPECT_EQ(s.patch_levels().front(), 0);
  EXPECT_TRUE(std::is_sorted(s.patch_levels().begin(), s.patch_levels().end()));
  EXPECT_EQ(std::adjacent_find(s.patch_levels().begin(), s.patch_levels().end()),
            s.patch_levels().end());
}

TEST(ForestService, OpenFailsWithMissingFile) {
  std::string error;
  EXPECT_FALSE(ForestService::open("/nonexistent/x.forest", &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
}

// Below the base level (format version 4): etopo60 at level 5 refined to 30 m. A level-L face
// without a deep patch of its own whose stored bound exceeds E (it is fanned through its refined
// neighbours' deep midpoints) gets those neighbours' deep patches in a deep region over it, so
// that it is drawn as the full forest draws it; a region without deep gets none below L.
TEST(ForestServiceDeep, RegionSendsTheDeepNeighboursOfAFannedLeaf) {
  BuildOptions o;
  o.level = 5;
  o.band = 2;
  o.tolerance = 30;
  o.max_level = 12;
  o.deep_band = 2;
  const auto service =
      open_etopo60_forest(o, std::filesystem::temp_directory_path() /
                                 ("forest-service-deep-" + std::to_string(::getpid()) + ".forest"));
  const ForestStore& store = service->store();
  const int L = service->header().level;
  const BaseShape& shape = base_shape(service->header().shape);
  size_t checked = 0;
  for (uint64_t f = 0; f < shape.root_count() * (uint64_t{1} << (2 * L)) && checked < 20; ++f) {
    const TriangleId t = TriangleId::from_index(L, f);
    if (store.deep_patch(t)) continue;
    std::vector<TriangleId> neighbours;
    for (int e = 0; e < 3; ++e) {
      const auto n = edge_neighbour(shape, t, e);
      if (n && store.deep_patch(n->id)) neighbours.push_back(n->id);
    }
    const double bound = store.stop_bound(t);
    if (neighbours.empty() || bound <= 2 * service->header().tolerance) continue;
    // A box inside t (around its centre), at an error below t's bound: the walk reaches t.
    const auto c = *triangle_vertices(shape, t);
    const LatLon m = to_lat_lon(normalized(c[0] + c[1] + c[2]));
    const LatLonBox box{m.lon - 0.01, m.lat - 0.01, m.lon + 0.01, m.lat + 0.01};
    if (check_box(box)) continue;
    const double e = bound / 2;
    const auto deep = service->region(box, e, std::nullopt, true);
    const std::set<TriangleId> sent(deep.begin(), deep.end());
    for (TriangleId n : neighbours)
      EXPECT_TRUE(sent.contains(n)) << t.to_string() << " " << n.to_string();
    EXPECT_FALSE(sent.contains(t));
    for (TriangleId x : service->region(box, e)) EXPECT_LT(x.level(), L) << x.to_string();
    ++checked;
  }
  EXPECT_GT(checked, 0u);
}

}  // namespace
}  // namespace spherelet
