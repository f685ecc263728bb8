#include "spherelet/store/forest_builder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "spherelet/core/cascade.h"
#include "spherelet/core/lifting_integrals.h"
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

}  // namespace
}  // namespace spherelet
