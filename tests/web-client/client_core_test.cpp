#include "client_core.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "etopo60_forest.h"
#include "param_names.h"
#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/patch_layout.h"
#include "spherelet/core/vertex_transform.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"

namespace spherelet::client {
namespace {

constexpr int kLevel = 5;

// A smooth relief with detail at every level, so every patch carries non-zero gammas.
double relief(const Vec3& p) {
  return 3000 * std::sin(3 * p.x + 1) * std::cos(5 * p.y) + 800 * std::sin(17 * p.z * p.x) +
         120 * std::cos(40 * p.y + 7 * p.z);
}

struct Built {
  BuiltForest forest;
  ClientInfo info;
};

Built build(ShapeKind shape, Basis basis) {
  BuildOptions o;
  o.shape = shape;
  o.basis = basis;
  o.level = kLevel;
  o.band = 2;
  o.quantum = 0.25;
  Built b{build_forest(o, relief), {}};
  b.info = {shape,
            basis,
            kLevel,
            o.band,
            o.quantum,
            b.forest.header.root_lambda,
            LiftingIntegrals::kFinest};
  return b;
}

// The same by hand for a lifting rule of our choice: sample, analyse with the dense transform
// under that rule, quantize, cut into patches in the canonical order (patch_layout.h).
Built build_lifted(ShapeKind shape, Basis basis, LiftingIntegrals lifting) {
  constexpr int kBand = 2;
  constexpr double kQuantum = 0.25;
  Built b;
  b.forest.forest = std::make_unique<GeodesicForest>(shape, kLevel);
  const GeodesicForest& dense = *b.forest.forest;
  FlatVector<double> c = sample_vertices(dense, kLevel, relief);
  VertexTransform(dense, basis, lifting).analyse(c, kLevel);
  const PatchLayout layout(dense, kBand);
  for (int a : layout.patch_levels()) {
    b.forest.patches.patch_levels.push_back(a);
    auto& entries = b.forest.patches.entries.emplace_back(dense.face_count(a));
    for (uint64_t f = 0; f < entries.size(); ++f) {
      std::vector<int64_t> q;
      for (uint32_t v : layout.patch_vertices(TriangleId::from_index(a, f))) {
        q.push_back(static_cast<int64_t>(std::llround(c[v] / kQuantum)));
      }
      encode_coefficients(q, entries[f].coefficients);
      entries[f].coefficient_count = static_cast<uint32_t>(q.size());
    }
  }
  b.info = {shape,  basis,    kLevel,
            kBand,  kQuantum, std::vector<double>(c.begin(), c.begin() + dense.vertex_count(0)),
            lifting};
  return b;
}

PatchInput input(const Built& b, size_t level_index, uint64_t face) {
  const ForestPatches::Entry& e = b.forest.patches.entries[level_index][face];
  const int a = b.forest.patches.patch_levels[level_index];
  const auto& levels = b.forest.patches.patch_levels;
  const int end = level_index + 1 < levels.size() ? levels[level_index + 1] : kLevel;
  return {TriangleId::from_index(a, face),
          a + 1,
          end,
          e.coefficient_count,
          b.info.quantum,
          e.coefficients,
          {}};
}

// The patches of every level over root face `root`, and all of the coarsest level: what a
// region stream over part of the sphere looks like.
std::vector<PatchInput> region_over(const Built& b, uint32_t root) {
  std::vector<PatchInput> out;
  const auto& levels = b.forest.patches.patch_levels;
  for (size_t i = 0; i < levels.size(); ++i) {
    for (uint64_t f = 0; f < b.forest.patches.entries[i].size(); ++f) {
      const TriangleId t = TriangleId::from_index(levels[i], f);
      if (i == 0 || t.root_index() == root) out.push_back(input(b, i, f));
    }
  }
  return out;
}

// The dense synthesis of the same coefficients with every absent one zero.
FlatVector<double> dense_truth(const Built& b, const std::vector<PatchInput>& applied) {
  const GeodesicForest& dense = *b.forest.forest;
  const PatchLayout layout(dense, b.info.band);
  FlatVector<double> c(dense.vertex_count(kLevel), 0.0);
  std::copy(b.info.root_lambda.begin(), b.info.root_lambda.end(), c.begin());
  for (const PatchInput& p : applied) {
    std::string error;
    EXPECT_TRUE(
        apply_patch(layout, p.id, p.coefficients, p.coefficient_count, p.quantum, c, &error))
        << error;
  }
  VertexTransform(dense, b.info.basis, b.info.lifting).synthesise(c, 0, kLevel);
  return c;
}

// A sparse vertex's number in the dense forest: a midpoint is corner e of its owner's central
// child (geodesic_forest.cpp), as synthesise_on_dense numbers them.
uint32_t dense_index(const SparseForest& f, const GeodesicForest& dense, uint32_t v) {
  if (f.vertex_level(v) == 0) return v;
  const IdEdge o = f.origin(v);
  return dense.faces(o.id.level() + 1)[4 * o.id.index()][o.edge];
}

void expect_dense_synthesis(const Built& b) {
  ClientCore core(b.info);
  const std::vector<PatchInput> region = region_over(b, 1);
  std::string error;
  for (const PatchInput& p : region) ASSERT_TRUE(core.apply_patch(p, &error)) << error;
  const Mesh& mesh = core.synthesise();
  const FlatVector<double> truth = dense_truth(b, region);
  ASSERT_EQ(mesh.values.size(), core.forest().vertex_count());
  const auto pos = b.forest.forest->positions();
  for (uint32_t v = 0; v < mesh.values.size(); ++v) {
    const uint32_t d = dense_index(core.forest(), *b.forest.forest, v);
    ASSERT_EQ(core.forest().position(v), pos[d]);
    ASSERT_NEAR(mesh.values[v], truth[d], 1e-9 * (1 + std::abs(truth[d]))) << v;
  }
  EXPECT_EQ(mesh.deepest_level, kLevel);
  EXPECT_GT(core.stats().coefficients, 0u);
  EXPECT_EQ(core.stats().patches, region.size());
}

class ClientCoreBases : public ::testing::TestWithParam<testing_names::BasisOnShape> {};

TEST_P(ClientCoreBases, SynthesisIsTheDenseSynthesisOfWhatIsHeld) {
  const auto [basis, shape] = GetParam();
  expect_dense_synthesis(build(shape, basis));
}

// Every edge of the mesh is used once in each direction (the triangles agree in orientation
// and leave no T-junction), except on the hemisphere's rim, used once.
TEST_P(ClientCoreBases, MeshHasNoCracks) {
  const auto [basis, shape] = GetParam();
  const Built b = build(shape, basis);
  ClientCore core(b.info);
  std::string error;
  for (const PatchInput& p : region_over(b, 2)) ASSERT_TRUE(core.apply_patch(p, &error)) << error;
  const Mesh& mesh = core.synthesise();
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t i = 0; i < mesh.indices.size(); i += 3) {
    for (int k = 0; k < 3; ++k) {
      ++directed[{mesh.indices[i + k], mesh.indices[i + (k + 1) % 3]}];
    }
  }
  size_t rim = 0;
  for (const auto& [edge, count] : directed) {
    ASSERT_EQ(count, 1);
    if (directed.count({edge.second, edge.first})) continue;
    const Vec3 &a = core.forest().position(edge.first), &c = core.forest().position(edge.second);
    ASSERT_TRUE(shape == ShapeKind::kHemisphere && a.z == 0 && c.z == 0)
        << "an edge with one triangle off the rim";
    ++rim;
  }
  if (shape == ShapeKind::kHemisphere) {
    EXPECT_GT(rim, 0u);
  }
  // Hanging vertices were fanned: more triangles than drawn leaves, and fewer leaves drawn than
  // the forest holds (the triangles the restriction alone refined are drawn whole).
  size_t leaves = 0;
  for (uint32_t t = 0; t < core.forest().triangle_count(); ++t)
    leaves += !core.forest().subdivided(t);
  EXPECT_GT(mesh.indices.size() / 3, core.stats().drawn_leaves);
  if (restriction_for(basis) == Restriction::kNone) {
    EXPECT_EQ(core.stats().drawn_leaves, leaves);
  } else {
    EXPECT_LT(core.stats().drawn_leaves, leaves);
  }
}

INSTANTIATE_TEST_SUITE_P(
    ServedBases, ClientCoreBases,
    ::testing::Combine(::testing::Values(Basis::kLinear, Basis::kQuadratic, Basis::kButterfly),
                       ::testing::Values(ShapeKind::kTetrahedron, ShapeKind::kOctahedron,
                                         ShapeKind::kIcosahedron, ShapeKind::kHemisphere)),
    testing_names::basis_on_shape_name);

// The lifted bases with the local rule: the weights a sparse client computes from triangle ids
// are the dense forest's, so what it synthesises is the dense synthesis of what it holds.
class ClientCoreLifted : public ::testing::TestWithParam<testing_names::BasisOnShape> {};

TEST_P(ClientCoreLifted, LocalRuleSynthesisIsTheDenseSynthesisOfWhatIsHeld) {
  const auto [basis, shape] = GetParam();
  expect_dense_synthesis(build_lifted(shape, basis, LiftingIntegrals::kLocal));
}

// The refined local rule, the one spherelet build writes: its weights from ids
// (lifting_integrals.h) are the dense transform's to the bit, so again the dense synthesis.
TEST_P(ClientCoreLifted, RefinedLocalRuleSynthesisIsTheDenseSynthesisOfWhatIsHeld) {
  const auto [basis, shape] = GetParam();
  expect_dense_synthesis(build_lifted(shape, basis, LiftingIntegrals::kLocalRefined));
}

INSTANTIATE_TEST_SUITE_P(
    LiftedBases, ClientCoreLifted,
    ::testing::Combine(::testing::Values(Basis::kLiftedLinear, Basis::kLiftedQuadratic,
                                         Basis::kLiftedButterfly),
                       ::testing::Values(ShapeKind::kTetrahedron, ShapeKind::kOctahedron,
                                         ShapeKind::kIcosahedron, ShapeKind::kHemisphere)),
    testing_names::basis_on_shape_name);

class ClientCoreErrors : public ::testing::Test {
 protected:
  ClientCoreErrors() : b_(build(ShapeKind::kIcosahedron, Basis::kButterfly)), core_(b_.info) {
    std::string error;
    EXPECT_TRUE(core_.apply_patch(input(b_, 0, 3), &error)) << error;
    before_ = core_.synthesise().values;
  }
  // The patch is refused with a reason, and nothing held changes.
  void expect_refused(const PatchInput& p) {
    std::string error;
    EXPECT_FALSE(core_.apply_patch(p, &error));
    EXPECT_FALSE(error.empty());
    EXPECT_EQ(core_.stats().patches, 1u);
    EXPECT_EQ(core_.synthesise().values, before_);
  }
  Built b_;
  ClientCore core_;
  std::vector<double> before_;
};

TEST_F(ClientCoreErrors, ApplyFailsWithWrongCount) {
  PatchInput p = input(b_, 1, 7);
  p.coefficient_count += 1;
  expect_refused(p);
}

TEST_F(ClientCoreErrors, ApplyFailsWithTruncatedBytes) {
  PatchInput p = input(b_, 1, 7);
  ASSERT_GT(p.coefficients.size(), 2u);
  p.coefficients = p.coefficients.first(p.coefficients.size() - 1);
  expect_refused(p);
}

TEST_F(ClientCoreErrors, ApplyFailsWithWrongLevels) {
  PatchInput p = input(b_, 1, 7);
  p.last_level += 1;
  expect_refused(p);
}

TEST_F(ClientCoreErrors, ApplyFailsOffThePatchLevels) {
  PatchInput p = input(b_, 1, 7);
  p.id = p.id.child(2);
  expect_refused(p);
}

TEST_F(ClientCoreErrors, ApplyFailsForATriangleTheShapeLacks) {
  const Built tetra = build(ShapeKind::kTetrahedron, Basis::kButterfly);
  ClientCore core(tetra.info);
  PatchInput p = input(b_, 0, 19);  // root 19 of the icosahedron
  std::string error;
  EXPECT_FALSE(core.apply_patch(p, &error));
  EXPECT_FALSE(error.empty());
  p.id = TriangleId();
  EXPECT_FALSE(core.apply_patch(p, &error));
}

TEST_F(ClientCoreErrors, ApplyFailsWithABadQuantum) {
  PatchInput p = input(b_, 1, 7);
  p.quantum = std::nan("");
  expect_refused(p);
}

TEST(ClientCore, RemovingAPatchEqualsNeverHavingIt) {
  const Built b = build(ShapeKind::kOctahedron, Basis::kButterfly);
  std::vector<PatchInput> all = region_over(b, 5);
  const TriangleId dropped = TriangleId::from_index(1, 4 * 5 + 2);  // a level-1 face of root 5
  std::vector<PatchInput> kept;
  for (const PatchInput& p : all) {
    if (!dropped.contains(p.id)) kept.push_back(p);
  }
  ASSERT_LT(kept.size(), all.size());
  ClientCore a(b.info), c(b.info);
  std::string error;
  for (const PatchInput& p : all) ASSERT_TRUE(a.apply_patch(p, &error)) << error;
  for (const PatchInput& p : kept) ASSERT_TRUE(c.apply_patch(p, &error)) << error;
  EXPECT_EQ(a.remove_patch(dropped), all.size() - kept.size());
  EXPECT_EQ(a.stats().patches, kept.size());
  EXPECT_EQ(a.stats().coefficients, c.stats().coefficients);
  EXPECT_EQ(a.synthesise().values, c.synthesise().values);
  EXPECT_EQ(a.synthesise().indices, c.synthesise().indices);
  EXPECT_EQ(a.remove_patch(dropped), 0u);
}

TEST(ClientCore, ElevationAtAVertexIsItsSynthesisedValue) {
  const Built b = build(ShapeKind::kHemisphere, Basis::kButterfly);
  ClientCore core(b.info);
  std::string error;
  for (const PatchInput& p : region_over(b, 0)) ASSERT_TRUE(core.apply_patch(p, &error)) << error;
  const Mesh& mesh = core.synthesise();
  // The vertices drawn (a vertex the restriction alone made is synthesised, not drawn).
  std::vector<uint32_t> drawn(mesh.indices.begin(), mesh.indices.end());
  std::sort(drawn.begin(), drawn.end());
  drawn.erase(std::unique(drawn.begin(), drawn.end()), drawn.end());
  ASSERT_LT(drawn.size(), mesh.values.size());
  for (size_t i = 0; i < drawn.size(); i += 3) {
    const uint32_t v = drawn[i];
    const Vec3& p = core.forest().position(v);
    if (p.z < 1e-9) continue;  // the rim: the southern side is outside
    EXPECT_NEAR(core.elevation(to_lat_lon(p)), mesh.values[v], 1e-6) << v;
  }
  EXPECT_TRUE(std::isnan(core.elevation({-45, 10})));
  EXPECT_TRUE(std::isnan(core.elevation({std::nan(""), 10})));
}

// The elevation a click reads is the surface the mesh draws: at random points of a partly refined
// forest (finer patches over one root only, so leaves are fanned along its rim), the flat-triangle
// interpolation of the mesh's own values over the mesh triangle that holds the point, found here
// by brute force over the index list.
void expect_elevation_is_the_drawn_mesh(const Built& b) {
  ClientCore core(b.info);
  std::string error;
  for (const PatchInput& p : region_over(b, 1)) ASSERT_TRUE(core.apply_patch(p, &error)) << error;
  const Mesh mesh = core.synthesise();
  const auto at = [&](uint32_t v) {
    return Vec3{mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
  };
  const auto exact = [&](uint32_t v) { return core.forest().position(v); };
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> z(b.info.shape == ShapeKind::kHemisphere ? 0.05 : -1, 1);
  std::uniform_real_distribution<double> lon(-180, 180);
  int checked = 0;
  for (int k = 0; k < 300; ++k) {
    const LatLon p{std::asin(z(rng)) * 180 / std::numbers::pi, lon(rng)};
    const Vec3 u = to_unit_vector(p);
    double expected = std::nan("");
    for (size_t i = 0; i < mesh.indices.size() && std::isnan(expected); i += 3) {
      const uint32_t a = mesh.indices[i], c = mesh.indices[i + 1], d = mesh.indices[i + 2];
      if (dot(u, at(a)) < 0) continue;  // far side
      const double wa = triple(u, exact(c), exact(d)), wc = triple(u, exact(d), exact(a)),
                   wd = triple(u, exact(a), exact(c));
      const double sum = wa + wc + wd;
      if (!(sum > 0) || wa < -1e-12 * sum || wc < -1e-12 * sum || wd < -1e-12 * sum) continue;
      expected = (wa * mesh.values[a] + wc * mesh.values[c] + wd * mesh.values[d]) / (wa + wc + wd);
    }
    ASSERT_FALSE(std::isnan(expected)) << p.lat << " " << p.lon;
    EXPECT_NEAR(core.elevation(p), expected, 1e-6 * (1 + std::abs(expected)))
        << p.lat << " " << p.lon;
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST(ClientCore, ElevationIsTheDrawnMeshBetweenVertices) {
  expect_elevation_is_the_drawn_mesh(build(ShapeKind::kIcosahedron, Basis::kLinear));
  expect_elevation_is_the_drawn_mesh(build(ShapeKind::kOctahedron, Basis::kButterfly));
  expect_elevation_is_the_drawn_mesh(build(ShapeKind::kHemisphere, Basis::kQuadratic));
  expect_elevation_is_the_drawn_mesh(
      build_lifted(ShapeKind::kIcosahedron, Basis::kLiftedButterfly, LiftingIntegrals::kLocal));
  expect_elevation_is_the_drawn_mesh(build_lifted(ShapeKind::kOctahedron, Basis::kLiftedButterfly,
                                                  LiftingIntegrals::kLocalRefined));
  expect_elevation_is_the_drawn_mesh(
      build_lifted(ShapeKind::kTetrahedron, Basis::kLiftedQuadratic, LiftingIntegrals::kFinest));
}

TEST(ClientCore, CheckInfoRefusesWhatItCannotSynthesise) {
  ClientInfo info{ShapeKind::kIcosahedron,     Basis::kButterfly, 10, 3, 1.0,
                  std::vector<double>(12, 0.0)};
  EXPECT_FALSE(check_info(info).has_value());
  ClientInfo bad = info;
  bad.basis = Basis::kBioHaar;
  EXPECT_TRUE(check_info(bad).has_value());
  bad = info;
  bad.root_lambda.pop_back();
  EXPECT_TRUE(check_info(bad).has_value());
  bad = info;
  bad.band = 0;
  EXPECT_TRUE(check_info(bad).has_value());
  bad = info;
  bad.quantum = -1;
  EXPECT_TRUE(check_info(bad).has_value());
  bad = info;
  bad.level = 30;
  EXPECT_TRUE(check_info(bad).has_value());
}

// Below the base level (format version 4): etopo60 at level 4 refined to 50 m in deep patches of
// two levels, served, so that the client's deep mesh can be checked against the service's own
// walk down the deep patches (service/deep_surface.h), a different code path.
class ClientCoreDeep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    BuildOptions o;
    o.level = 4;
    o.band = 2;
    o.tolerance = 50;
    o.max_level = 10;
    o.deep_band = 2;
    service_ = open_etopo60_forest(
                   o, std::filesystem::temp_directory_path() / "spherelet-client-deep.forest")
                   .release();
  }
  static void TearDownTestSuite() { delete service_; }

  static ClientInfo info(int deep_band) {
    const ForestHeader& h = service_->header();
    return {h.shape, h.basis, h.level, h.band, h.quantum, h.root_lambda, h.lifting, deep_band};
  }
  static PatchInput input(TriangleId t) {
    const ForestHeader& h = service_->header();
    if (t.level() >= h.level) {
      const auto d = *service_->deep_patch(t);
      return {t,
              t.level() + 1,
              t.level() + h.deep_band,
              d.coefficient_count,
              h.quantum,
              d.coefficients,
              d.mask};
    }
    const auto p = *service_->patch(t);
    return {t, p.first_level, p.last_level, p.coefficient_count, h.quantum, p.coefficients, {}};
  }
  // Everything of the region (base and deep patches) applied to `core`.
  static void apply_region(ClientCore& core, const LatLonBox& box, double e) {
    std::string error;
    for (TriangleId t : service_->region(box, e, std::nullopt, true))
      ASSERT_TRUE(core.apply_patch(input(t), &error)) << t.to_string() << ": " << error;
  }
  static TriangleId some_deep_patch(int level) {
    for (size_t i = 0; i < service_->store().deep_patch_count(); ++i) {
      const TriangleId id = service_->store().deep_patch_entry(i).id;
      if (id.level() == level) return id;
    }
    return {};
  }

  static inline const ForestService* service_ = nullptr;
};

TEST_F(ClientCoreDeep, DeepVerticesAreTheServicesWalkDownTheDeepPatches) {
  ClientCore core(info(service_->header().deep_band));
  apply_region(core, {-180, -90, 180, 90}, 0);
  const Mesh& mesh = core.synthesise();
  EXPECT_EQ(mesh.deepest_level, service_->header().deep_level);
  const uint32_t first = core.forest().vertex_count();
  ASSERT_GT(mesh.values.size(), first + 1000u);
  // At max_error 0 the service draws the full forest; at a vertex every piece gives its value.
  double worst = 0;
  for (uint32_t v = first; v < mesh.values.size(); v += 17) {
    const auto e = service_->elevation(to_lat_lon(core.position(v)), 0);
    ASSERT_TRUE(e);
    worst = std::max(worst, std::abs(e->value - mesh.values[v]));
    EXPECT_NEAR(core.elevation(to_lat_lon(core.position(v))), mesh.values[v], 1e-6);
  }
  EXPECT_LT(worst, 1e-6);
  for (size_t k = 0; k < mesh.indices.size(); ++k) ASSERT_LT(mesh.indices[k], mesh.values.size());
}

TEST_F(ClientCoreDeep, DeepPatchesDrawOnlyBelowHeldBandsAndGoWithTheirAncestor) {
  ClientCore core(info(service_->header().deep_band));
  const TriangleId deep = some_deep_patch(service_->header().level);
  ASSERT_TRUE(deep.valid());
  std::string error;
  // Held without the bands above it: kept, not drawn (its face's corners are not synthesised).
  ASSERT_TRUE(core.apply_patch(input(deep), &error)) << error;
  EXPECT_EQ(core.synthesise().deepest_level, 0);
  for (TriangleId t : service_->region({-180, -90, 180, 90}, 0))
    ASSERT_TRUE(core.apply_patch(input(t), &error)) << error;
  EXPECT_GT(core.synthesise().deepest_level, service_->header().level);
  // Removing the base patch above it drops it too.
  const TriangleId above = deep.parent(service_->header().level - service_->header().band);
  EXPECT_GE(core.remove_patch(above), 2u);
  EXPECT_LE(core.synthesise().deepest_level, service_->header().level);
}

TEST_F(ClientCoreDeep, MalformedDeepPatchesAreRefusedAndChangeNothing) {
  const ForestHeader& h = service_->header();
  const TriangleId deep = some_deep_patch(h.level);
  ASSERT_TRUE(deep.valid());
  std::string error;
  ClientCore without(info(0));
  EXPECT_FALSE(without.apply_patch(input(deep), &error));
  EXPECT_NE(error.find("deep_band"), std::string::npos) << error;
  ClientCore core(info(h.deep_band));
  const Stats before = core.stats();
  auto refused = [&](PatchInput p, const std::string& says) {
    error.clear();
    EXPECT_FALSE(core.apply_patch(p, &error)) << says;
    EXPECT_NE(error.find(says), std::string::npos) << error;
    EXPECT_EQ(core.stats().patches, before.patches);
  };
  PatchInput p = input(deep);
  p.last_level += 1;
  refused(p, "levels");
  p = input(deep);
  p.quantum *= 2;
  refused(p, "quantum");
  p = input(deep.child(1));  // level L + 1: between two deep patch levels
  p.first_level = deep.level() + 2;
  p.last_level = deep.level() + 1 + h.deep_band;
  refused(p, "deep level");
  p = input(deep);
  const std::vector<uint8_t> no_mask;
  p.mask = no_mask;
  if (h.deep_band > 1) refused(p, deep.to_string());
  std::vector<uint8_t> extra(input(deep).mask.begin(), input(deep).mask.end());
  extra.push_back(0xff);
  p = input(deep);
  p.mask = extra;
  refused(p, deep.to_string());
  p = input(deep);
  p.coefficient_count += 1;
  refused(p, deep.to_string());
  EXPECT_TRUE(core.apply_patch(input(deep), &error)) << error;
}

}  // namespace
}  // namespace spherelet::client
