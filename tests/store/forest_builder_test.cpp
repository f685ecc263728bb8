#include "spherelet/store/forest_builder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "lat_lon_grid.h"
#include "spherelet/core/cascade.h"
#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/deep_patch.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/lifting_integrals.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/subdivision.h"
#include "spherelet/core/vertex_transform.h"
#include "spherelet/store/forest_store.h"

namespace spherelet {
namespace {

namespace fs = std::filesystem;

// The rule a default build records, read back from a file it wrote: what every server and client
// synthesises with (store_synthesis.h, web-client/wasm/client_core.cpp).
LiftingIntegrals served_rule(Basis basis) {
  BuildOptions o;
  o.basis = basis;
  o.level = 3;
  o.band = 1;
  const BuiltForest built = build_forest(o, [](const Vec3& p) { return 100 * p.x * p.y + p.z; });
  const std::string path =
      (fs::temp_directory_path() /
       ("spherelet-builder-rule-" + std::string(basis_name(basis)) + ".forest"))
          .string();
  std::string error;
  EXPECT_TRUE(write_forest(path, built.header, built.patches, &error)) << error;
  const auto store = ForestStore::open(path, &error);
  EXPECT_TRUE(store) << error;
  const LiftingIntegrals rule = store ? store->header().lifting : LiftingIntegrals::kLocal;
  fs::remove(path);
  return rule;
}

struct Share {
  double worst = 0;
  int level = -1;
  size_t vertex = 0;
};

// The largest |integral psi_{j,m}| / integral |psi_{j,m}| over every wavelet of levels 0..J of
// `lifted` on the icosahedron with the weights of `rule` (those of a forest of level J + 1: with
// the local rules a level's weights do not depend on the forest's depth, so they are the served
// ones, vertex_transform_test.cpp), measured by a quadrature independent of the one the weights
// came from (issue 16; section 3.5's vanishing moment). Integral psi: psi synthesised to level N
// and integrated there by the one-point rule, computed for all wavelets at once as I^N_{j+1,m} - s1
// I^N_{j,v1} - s2 I^N_{j,v2} with I^N the scaling functions' integrals at level N (cascade.h's
// scaling_integrals, the adjoint of that synthesis), N = `numerator`: at least 3 levels below j + 1
// and past every level the refined rule folds from (level 6 for the coarse levels,
// lifting_integrals.h) so that neither its one-point rule nor its Richardson steps are the
// measure's. Integral |psi|, which only scales the share: psi synthesised over its support at level
// j + 3, flat triangles with spherical areas (WaveletIntegrals).
Share worst_share(Basis lifted, Basis plain, LiftingIntegrals rule, int levels, int numerator) {
  const GeodesicForest fine(ShapeKind::kIcosahedron, numerator),
      coarse(ShapeKind::kIcosahedron, levels + 1);
  const VertexTransform stencils(fine, plain, LiftingIntegrals::kFinest, StencilLayout::kShared);
  const auto phi = scaling_integrals(stencils, numerator);
  const VertexTransform weights(coarse, lifted, rule);
  WaveletIntegrals mass(stencils, &weights);
  Share s;
  for (int j = 0; j <= levels; ++j) {
    const PredictionStencil& p = stencils.prediction(j);
    for (size_t i = 0; i < p.count; ++i) {
      const size_t m = p.first_vertex + i;
      const double integral = phi[j + 1][m] - weights.lift_v1(j)[i] * phi[j][p.site[0][i]] -
                              weights.lift_v2(j)[i] * phi[j][p.site[1][i]];
      const double share = std::abs(integral) / mass.of(j, m, j + 3).mass;
      if (share > s.worst) s = {share, j, m};
    }
  }
  return s;
}

// Issue 16, point 4: every lifted basis as served has |integral psi| / integral |psi| <= 1 % at
// every level, by an independent quadrature. The icosahedron (the served earth's shape), every
// wavelet of levels 0-4 of lifted Linear and Butterfly (integral psi at level 8) and 0-3 of lifted
// Quadratic (at level 9: its integrals converge slowly, 4x per level, docs/core.md); the deeper
// levels, which the test cannot afford, are measured in docs/core.md's table (levels 0-6). The
// local rule that forests recorded before fails the same measure for lifted Quadratic (its worst
// share is 65-79 % at every level), so the test tells the two apart.
TEST(BuildOptions, EveryLiftedBasisAsServedHasVanishingWaveletIntegrals) {
  EXPECT_EQ(BuildOptions{}.lifting, LiftingIntegrals::kLocalRefined);
  struct Case {
    Basis lifted, plain;
    int levels, numerator;
  };
  for (const Case& c : {Case{Basis::kLiftedLinear, Basis::kLinear, 4, 8},
                        Case{Basis::kLiftedButterfly, Basis::kButterfly, 4, 8},
                        Case{Basis::kLiftedQuadratic, Basis::kQuadratic, 3, 9}}) {
    const LiftingIntegrals rule = served_rule(c.lifted);
    EXPECT_EQ(rule, BuildOptions{}.lifting) << basis_name(c.lifted);
    const Share s = worst_share(c.lifted, c.plain, rule, c.levels, c.numerator);
    EXPECT_LE(s.worst, 0.01) << basis_name(c.lifted) << " level " << s.level << " vertex "
                             << s.vertex;
    EXPECT_GE(s.level, 0) << basis_name(c.lifted);  // some wavelet was measured
  }
  // kLocal on the same measure: lifted Quadratic's wavelets keep a large part of their mass.
  const Share local =
      worst_share(Basis::kLiftedQuadratic, Basis::kQuadratic, LiftingIntegrals::kLocal, 3, 9);
  EXPECT_GT(local.worst, 0.4);
}

// What a default build cannot record it refuses before any work: the refined rule in a version-2
// file (docs/format.md), and lifted Quadratic's refined integrals deeper than a temporary forest
// can give them (lifting_integrals.h), where the rule would run for hours; kLocal is built there.
TEST(BuildOptions, RefusesTheRefinedRuleWhereItCannotBeRecordedOrMade) {
  const auto f = [](const Vec3& p) { return p.x; };
  BuildOptions o;
  o.level = 3;
  o.format_version = 2;
  EXPECT_THROW(build_forest(o, f), std::invalid_argument);
  o.lifting = LiftingIntegrals::kLocal;
  EXPECT_EQ(build_forest(o, f).header.version, 2u);

  BuildOptions q;
  q.basis = Basis::kLiftedQuadratic;
  q.level = kRefinedLiftedQuadraticLevels + 1;
  EXPECT_THROW(build_forest(q, f), std::invalid_argument);
  q.shape = ShapeKind::kTetrahedron;  // small, so the kLocal build below is quick
  q.lifting = LiftingIntegrals::kLocal;
  EXPECT_EQ(build_forest(q, f).header.lifting, LiftingIntegrals::kLocal);
}

using testing_grid::cliff;
using testing_grid::Grid;
using testing_grid::kDegree;

// Whether v lies on the great-circle arc from a to b, strictly between them.
bool on_edge(const Vec3& v, const Vec3& a, const Vec3& b) {
  if (std::abs(triple(v, a, b)) > 1e-12) return false;
  const double ab = dot(a, b);
  return dot(v, a) > ab + 1e-12 && dot(v, b) > ab + 1e-12;
}

using Key = std::array<double, 3>;
Key key(const Vec3& p) {
  return {p.x, p.y, p.z};
}

// A vertex below L as a client gets it, and the subdivided faces whose midpoint it is.
struct DeepVertex {
  Vec3 at;
  double value = 0;
  std::vector<TriangleId> made_by;
};

// A tolerance build of the cliff, written and read back, and its deep vertices as a client gets
// them: every deep patch decoded (deep_patch.h), its midpoints' values walked from the base's
// full-resolution corners by the Linear rule, (v1 + v2) / 2 + gamma quantum.
struct DeepBuild {
  Grid grid{1.0, cliff};
  BuildOptions options;
  BuiltForest built, plain;  // plain: the same options without the tolerance
  std::unique_ptr<ForestStore> store;
  std::vector<DeepVertex> deep;
};

const DeepBuild& deep_build() {
  static const std::unique_ptr<DeepBuild> made = [] {
    auto d = std::make_unique<DeepBuild>();
    // Linear, whose vertex stop bounds are small, and a patch level at every level above L: the
    // bounds there are mostly the fans' terms, at the coarser levels too.
    BuildOptions& o = d->options;
    o.basis = Basis::kLinear;
    o.level = 5;
    o.band = 1;
    o.tolerance = 20;
    o.max_level = 10;
    o.deep_band = 2;
    const SphereFunction f = [&](const Vec3& p) { return d->grid.bilinear(to_lat_lon(p)); };
    d->built = build_forest(o, f, {}, &d->grid);
    BuildOptions p = o;
    p.tolerance = 0;
    d->plain = build_forest(p, f, {}, &d->grid);
    const std::string path = (fs::temp_directory_path() /
                              ("spherelet-builder-deep-" + std::to_string(::getpid()) + ".forest"))
                                 .string();
    std::string error;
    EXPECT_TRUE(write_forest(path, d->built.header, d->built.patches, &error)) << error;
    d->store = ForestStore::open(path, &error);
    EXPECT_TRUE(d->store) << error;
    fs::remove(path);  // mapped: the open store keeps its bytes
    if (!d->store) return d;

    const ForestHeader& h = d->store->header();
    const BaseShape& shape = base_shape(h.shape);
    const GeodesicForest& g = *d->built.forest;
    std::map<Key, double> value;
    std::map<Key, size_t> index;  // into d->deep
    const auto pos = g.positions();
    for (uint32_t v = 0; v < g.vertex_count(h.level); ++v)
      value[key(pos[v])] = d->built.representation[v];
    std::vector<DeepPatchView> patches;
    for (size_t i = 0; i < d->store->deep_patch_count(); ++i)
      patches.push_back(d->store->deep_patch_entry(i));
    std::stable_sort(patches.begin(), patches.end(),
                     [](const auto& x, const auto& y) { return x.id.level() < y.id.level(); });
    for (const DeepPatchView& v : patches) {
      std::vector<int64_t> q;
      EXPECT_TRUE(decode_coefficients(v.coefficients, v.coefficient_count, q, &error)) << error;
      const auto patch = decode_deep_patch(shape, v.id, h.deep_band, v.mask, q, &error);
      EXPECT_TRUE(patch) << error;
      if (!patch) continue;
      for (const TriangleId x : patch->subdivided) {  // preorder: a face's corners come first
        const auto c = *triangle_vertices(shape, x);
        for (int e = 0; e < 3; ++e) {
          const Vec3 &a = c[(e + 1) % 3], &b = c[(e + 2) % 3];
          const auto gamma = patch->gamma_of(edge_owner(shape, x, e));
          EXPECT_TRUE(gamma && value.contains(key(a)) && value.contains(key(b)));
          if (!gamma || !value.contains(key(a)) || !value.contains(key(b))) continue;
          const Vec3 m = edge_midpoint(a, b);
          const double at =
              (value[key(a)] + value[key(b)]) / 2 + static_cast<double>(*gamma) * h.quantum;
          const auto [it, fresh] = value.emplace(key(m), at);
          if (fresh) {
            index[key(m)] = d->deep.size();
            d->deep.push_back({m, at, {}});
          } else {
            EXPECT_NEAR(it->second, at, 1e-9);  // a midpoint two faces make
          }
          auto& makers = d->deep[index.at(key(m))].made_by;
          if (std::find(makers.begin(), makers.end(), x) == makers.end()) makers.push_back(x);
        }
      }
    }
    return d;
  }();
  return *made;
}

// The faces of level j whose closed triangle holds p (test's own containment, on the face point
// location gives and the faces across its edges), and whether p is strictly inside an edge.
struct Near {
  TriangleId id;
  bool on_an_edge = false;
};
std::vector<Near> faces_at(const GeodesicForest& g, const Vec3& p, int j) {
  const BaseShape& shape = g.shape();
  const auto at = locate(shape, p, j);
  std::vector<Near> out;
  if (!at) return out;
  std::vector<TriangleId> ids = {*at};
  for (int e = 0; e < 3; ++e) {
    if (const auto n = edge_neighbour(shape, *at, e)) ids.push_back(n->id);
  }
  const auto pos = g.positions();
  for (const TriangleId id : ids) {
    const Triangle& c = g.faces(j)[id.index()];
    const Vec3 &a = pos[c[0]], &b = pos[c[1]], &d = pos[c[2]];
    const bool edge = on_edge(p, a, b) || on_edge(p, b, d) || on_edge(p, d, a);
    const bool inside =
        triple(p, b, d) >= -1e-12 && triple(p, d, a) >= -1e-12 && triple(p, a, b) >= -1e-12;
    if (edge || inside) out.push_back({id, edge});
  }
  return out;
}

// Region streams send deep patches: a client holding those of a level-L face but not of its
// neighbour fans the neighbour (a level-L leaf) through the deep midpoints on their shared edge,
// and a coarser leaf F next to deep-refined faces through the deep vertices on its edges. The
// store's base bounds hold for that: for every face F of every patch level and of L, and every deep
// vertex c strictly inside F's edges that a subdivided face outside F makes (what finer neighbours
// put on F's edges; c made inside F alone is drawn only with F's own deep patches, and then F is no
// leaf), stop_bound(F) >= |value(c) - P_F(c)|, P_F the flat drawing of F from the full-resolution
// representation at its corners (what a client holding F's bands draws there); and, since F drawn
// fanned through c misses the samples near c by about as much as F drawn flat misses them plus
// that, stop_bound(F) >= the largest |P_F(s) - S(s)| over the samples s inside F (by brute force) +
// the largest |value(c) - P_F(c)| over its edges (source_bound.h's flat(F) with the deep vertices
// among the fans'; the vertex stop bound and the pieces' term come on top). Before the base bounds
// counted the deep vertices the first failed on 47 of 1,778 (face, vertex) pairs of level 4 and 212
// of 3,351 of level 5 = L, by up to 2.95x, and the second on 1 of 56 faces of level 3, 33 of 161 of
// level 4 and 251 of 507 of level 5.
TEST(BuildForest, BaseBoundsHoldForFansThroughDeepVertices) {
  const DeepBuild& d = deep_build();
  ASSERT_TRUE(d.store);
  const ForestHeader& h = d.store->header();
  ASSERT_TRUE(h.has_deep_levels());
  ASSERT_GT(d.deep.size(), 1000u);
  EXPECT_EQ(d.deep.size(), d.built.refinement->deep_vertices);
  const GeodesicForest& g = *d.built.forest;
  const auto pos = g.positions();
  const auto& full = d.built.representation;
  std::vector<int> levels = d.store->patch_levels();
  levels.push_back(h.level);
  auto flat = [&](int j, uint64_t f, const Vec3& q) {
    const Triangle& c = g.faces(j)[f];
    return interpolate_gnomonic(q, pos[c[0]], pos[c[1]], pos[c[2]], full[c[0]], full[c[1]],
                                full[c[2]]);
  };
  // Per face with a deep vertex on its edges: the largest miss there.
  std::map<std::pair<int, uint64_t>, double> edge;
  std::map<int, size_t> pairs, failed;
  double worst = 0;
  size_t inside_only = 0;
  for (const DeepVertex& v : d.deep) {
    for (int j : levels) {
      for (const Near& n : faces_at(g, v.at, j)) {
        if (!n.on_an_edge) continue;
        if (std::all_of(v.made_by.begin(), v.made_by.end(),
                        [&](TriangleId m) { return n.id.contains(m); })) {
          ++inside_only;  // only F's own deep patches draw it, and then F is not a leaf
          continue;
        }
        const double miss = std::abs(v.value - flat(j, n.id.index(), v.at));
        const double bound = d.store->stop_bound(n.id);
        ++pairs[j];
        failed[j] += bound < miss;
        worst = std::max(worst, miss / bound);
        double& e = edge[{j, n.id.index()}];
        e = std::max(e, miss);
      }
    }
  }
  EXPECT_GT(inside_only, 0u);
  for (int j : levels) {
    EXPECT_GT(pairs[j], 0u) << "no deep vertex on an edge of level " << j;
    EXPECT_EQ(failed[j], 0u) << "of " << pairs[j] << " pairs of level " << j
                             << ", worst miss / bound " << worst;
  }
  // The samples' term of each of those faces, by brute force over the samples near it.
  std::vector<std::pair<Vec3, double>> samples;
  for (const SourceSample& x : d.grid.all()) samples.emplace_back(to_unit_vector(x.at), x.value);
  std::map<int, size_t> faces, faces_failed;
  for (const auto& [face, miss] : edge) {
    const auto [j, f] = face;
    const Triangle& c = g.faces(j)[f];
    const Vec3 &a = pos[c[0]], &b = pos[c[1]], &e = pos[c[2]];
    const Vec3 centre = normalized(a + b + e);
    const double reach = std::min({dot(centre, a), dot(centre, b), dot(centre, e)}) - 1e-9;
    double sampled = 0;
    for (const auto& [q, value] : samples) {
      if (dot(q, centre) < reach) continue;
      if (triple(q, b, e) < 0 || triple(q, e, a) < 0 || triple(q, a, b) < 0) continue;
      sampled = std::max(sampled, std::abs(flat(j, f, q) - value));
    }
    const double bound = d.store->stop_bound(TriangleId::from_index(j, f));
    ++faces[j];
    faces_failed[j] += bound < sampled + miss;
    EXPECT_GE(bound, sampled + miss) << TriangleId::from_index(j, f).to_string();
  }
  for (int j : levels) {
    EXPECT_EQ(faces_failed[j], 0u) << "of " << faces[j] << " faces of level " << j;
  }
}

// The bounds only grow where the deep levels reach: against the same build without a tolerance,
// every base bound is at least the same, and the faces whose closed triangle holds no deep vertex
// keep theirs to the bit (the deep terms leave them alone; a build without a tolerance takes
// none).
TEST(BuildForest, DeepTermsLeaveTheFacesTheyDoNotReach) {
  const DeepBuild& d = deep_build();
  ASSERT_TRUE(d.store);
  const GeodesicForest& g = *d.built.forest;
  const auto& levels = d.built.patches.patch_levels;
  std::vector<std::vector<uint8_t>> touched(levels.size());
  for (size_t i = 0; i < levels.size(); ++i) touched[i].assign(g.face_count(levels[i]), 0);
  for (const DeepVertex& v : d.deep) {
    for (size_t i = 0; i < levels.size(); ++i) {
      for (const Near& n : faces_at(g, v.at, levels[i])) touched[i][n.id.index()] = 1;
    }
  }
  ASSERT_EQ(d.plain.patches.entries.size(), levels.size());
  EXPECT_EQ(d.plain.header.tolerance, d.built.header.base_tolerance);
  size_t grew = 0, kept = 0;
  for (size_t i = 0; i < levels.size(); ++i) {
    const auto& with = d.built.patches.entries[i];
    const auto& without = d.plain.patches.entries[i];
    ASSERT_EQ(with.size(), without.size());
    for (size_t f = 0; f < with.size(); ++f) {
      EXPECT_GE(with[f].stop_bound, without[f].stop_bound) << levels[i] << " " << f;
      EXPECT_GE(with[f].applied_bound, without[f].applied_bound) << levels[i] << " " << f;
      if (!touched[i][f]) {
        EXPECT_EQ(with[f].stop_bound, without[f].stop_bound) << levels[i] << " " << f;
        EXPECT_EQ(with[f].applied_bound, without[f].applied_bound) << levels[i] << " " << f;
        ++kept;
      }
      grew += with[f].stop_bound > without[f].stop_bound;
    }
  }
  EXPECT_GT(grew, 0u);
  EXPECT_GT(kept, 0u);
}

}  // namespace
}  // namespace spherelet
