#include "spherelet/core/error_bound.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "param_names.h"
#include "spherelet/core/patch_layout.h"

namespace spherelet {
namespace {

class ErrorBoundBases : public ::testing::TestWithParam<Basis> {};

// The bound holds for every subset of the dropped gammas, not only for dropping them all.
TEST_P(ErrorBoundBases, TruncationMagnitudeBoundsEveryPartialTruncation) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 5);
  const auto t = make_transform(forest, GetParam());
  const auto& vt = dynamic_cast<const VertexTransform&>(*t);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0, 1);
  const size_t n = forest.vertex_count(5);
  FlatVector<double> c(n);
  for (auto& x : c) x = g(rng);
  FlatVector<double> full = c;
  t->synthesise(full, 0, 5);
  for (int cut : {0, 2, 4}) {
    const FlatVector<double> u = truncation_magnitude(vt, c, cut);
    for (int trial = 0; trial < 3; ++trial) {
      FlatVector<double> part = c;
      for (size_t m = forest.vertex_count(cut); m < n; ++m) {
        if (rng() % 2) part[m] = 0;
      }
      t->synthesise(part, 0, 5);
      for (size_t v = 0; v < n; ++v) {
        ASSERT_LE(std::abs(part[v] - full[v]), u[v] * (1 + 1e-12) + 1e-12) << cut << " " << v;
      }
    }
  }
}

// Only the gammas new above the cut count: a wavelet of level 3 is dropped by a cut at 1, kept by
// a cut at 3.
TEST_P(ErrorBoundBases, TruncationMagnitudeCountsOnlyGammasAboveTheCut) {
  const GeodesicForest forest(ShapeKind::kOctahedron, 4);
  const auto t = make_transform(forest, GetParam());
  const auto& vt = dynamic_cast<const VertexTransform&>(*t);
  FlatVector<double> c(forest.vertex_count(4), 0.0);
  const uint32_t m = forest.vertex_count(2) + 5;  // new at level 3
  c[m] = 3;
  c[0] = 100;  // a scaling coefficient: never part of a truncation
  FlatVector<double> s = c;
  s[0] = 0;
  t->synthesise(s, 0, 4);
  const FlatVector<double> u = truncation_magnitude(vt, c, 1);
  EXPECT_GE(u[m], std::abs(s[m]) - 1e-12);
  EXPECT_GE(u[m], 3 - 1e-12);
  const FlatVector<double> none = truncation_magnitude(vt, c, 3);
  EXPECT_EQ(*std::max_element(none.begin(), none.end()), 0.0);
}

// One pass for several cuts gives what one pass per cut gives, to the bit.
TEST_P(ErrorBoundBases, StopBoundsOfSeveralCutsEqualOneCutAtATime) {
  const GeodesicForest forest(ShapeKind::kIcosahedron, 5);
  const auto t = make_transform(forest, GetParam());
  const auto& vt = dynamic_cast<const VertexTransform&>(*t);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1);
  FlatVector<double> c(forest.vertex_count(5));
  for (auto& x : c) x = g(rng);
  const std::vector<int> cuts = {0, 1, 3, 5};
  const auto bounds = stop_bounds(vt, c, cuts);
  ASSERT_EQ(bounds.size(), cuts.size());
  for (size_t k = 0; k < cuts.size(); ++k) {
    const FlatVector<double> u = truncation_magnitude(vt, c, cuts[k]);
    EXPECT_EQ(bounds[k], face_maxima(forest, u, cuts[k])) << cuts[k];
  }
  EXPECT_TRUE(stop_bounds(vt, c, {}).empty());
}

INSTANTIATE_TEST_SUITE_P(VertexBases, ErrorBoundBases,
                         ::testing::Values(Basis::kLinear, Basis::kLiftedLinear, Basis::kQuadratic,
                                           Basis::kLiftedQuadratic, Basis::kButterfly,
                                           Basis::kLiftedButterfly),
                         testing_names::basis_param_name);

TEST(FaceMaxima, TakesTheLargestVertexOfEachFaceAtEveryLevel) {
  const GeodesicForest forest(ShapeKind::kTetrahedron, 3);
  FlatVector<double> f(forest.vertex_count(3), 0.0);
  f[7] = 2.5;
  for (int j = 0; j <= 3; ++j) {
    const std::vector<float> m = face_maxima(forest, f, j);
    ASSERT_EQ(m.size(), forest.face_count(j));
    const auto faces = forest.faces(3);
    for (uint64_t k = 0; k < faces.size(); ++k) {
      const bool has = faces[k][0] == 7 || faces[k][1] == 7 || faces[k][2] == 7;
      if (has) {
        EXPECT_EQ(m[k >> (2 * (3 - j))], 2.5f);
      }
    }
    EXPECT_EQ(*std::max_element(m.begin(), m.end()), 2.5f);
  }
}

// Two faces of one colour are more than `separation` steps apart across edges, on every shape;
// with a separation well below the shape's width, colours are shared.
class SeparatedColours : public ::testing::TestWithParam<ShapeKind> {};

TEST_P(SeparatedColours, FacesOfOneColourAreFartherApartThanTheSeparation) {
  const GeodesicForest forest(GetParam(), 4);
  for (int separation : {0, 5, 17}) {
    const std::vector<uint32_t> colour = separated_colours(forest, 4, separation);
    ASSERT_EQ(colour.size(), forest.face_count(4));
    for (uint32_t f = 0; f < colour.size(); ++f) {
      std::map<uint64_t, int> steps = {{f, 0}};
      std::vector<uint64_t> ring = {f}, next;
      for (int d = 1; d <= separation; ++d) {
        next.clear();
        for (uint64_t g : ring) {
          for (int e = 0; e < 3; ++e) {
            const FaceEdge nb = forest.across(4, static_cast<uint32_t>(g), e);
            if (!nb.valid() || steps.contains(nb.face)) continue;
            steps[nb.face] = d;
            next.push_back(nb.face);
            ASSERT_NE(colour[nb.face], colour[f]) << f << " " << nb.face << " at " << d;
          }
        }
        ring.swap(next);
      }
    }
    const uint32_t colours = *std::max_element(colour.begin(), colour.end()) + 1;
    if (separation == 0) {
      EXPECT_EQ(colours, 1u);
    } else if (separation == 5) {
      EXPECT_LT(colours, colour.size() / 4);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, SeparatedColours,
                         ::testing::Values(ShapeKind::kTetrahedron, ShapeKind::kOctahedron,
                                           ShapeKind::kIcosahedron, ShapeKind::kHemisphere),
                         testing_names::shape_param_name);

// The forest-file bounds (patch_stop_bounds) on forests small enough to synthesise every patch
// alone: a level-7 forest with bands of 2 has patch levels 0, 1, 3 and 5 (level 3 holds enough
// faces for colours to be shared), a level-6 one 0, 2 and 4.
class PatchStopBoundsOn : public ::testing::TestWithParam<testing_names::BasisOnShape> {
 protected:
  void make(int level, uint64_t seed) {
    const auto [basis, shape] = GetParam();
    forest = std::make_unique<GeodesicForest>(shape, level);
    t = make_transform(*forest, basis, LiftingIntegrals::kLocal);
    layout = std::make_unique<PatchLayout>(*forest, 2);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0, 1);
    // Gammas halving with each level, as a smooth surface's do (the coarse ones then matter).
    c.resize(forest->vertex_count(level));
    double scale = 1;
    for (size_t m = 0; m < c.size(); ++m) {
      for (int l = 1; l <= level && m == forest->vertex_count(l - 1); ++l)
        scale = std::ldexp(1, -l);
      c[m] = scale * g(rng);
    }
  }
  const VertexTransform& vt() const { return dynamic_cast<const VertexTransform&>(*t); }
  int reach() const { return closure_rings(std::get<0>(GetParam()), std::get<1>(GetParam())); }
  // The synthesis to level `to` of the patch of face f of level a alone.
  FlatVector<double> patch_alone(int a, uint64_t f, int to) const {
    FlatVector<double> s(forest->vertex_count(to), 0.0);
    for (uint32_t v : layout->patch_vertices(TriangleId::from_index(a, f))) s[v] = c[v];
    t->synthesise(s, a, to);
    return s;
  }

  std::unique_ptr<GeodesicForest> forest;
  std::unique_ptr<WaveletTransform> t;
  std::unique_ptr<PatchLayout> layout;
  FlatVector<double> c;
};

// X_k is the sum over every patch of levels a_k .. a_{n-1} of |its own synthesis|, patch by
// patch: it fails if two patches of one colour touched the same vertex (the colouring too tight
// for the basis's reach), since |S_P + S_Q| < |S_P| + |S_Q| where their signs differ.
TEST_P(PatchStopBoundsOn, CoarseMagnitudesAreEachPatchsOwnSynthesisSummed) {
  make(7, 3);
  const std::vector<int>& levels = layout->patch_levels();
  ASSERT_EQ(levels, (std::vector<int>{0, 1, 3, 5}));
  const auto x = coarse_patch_magnitudes(vt(), *layout, c, reach());
  ASSERT_EQ(x.size(), 3u);
  const int an = levels.back();
  FlatVector<double> want(forest->vertex_count(an), 0.0);
  for (size_t k = x.size(); k-- > 0;) {
    for (uint64_t f = 0; f < forest->face_count(levels[k]); ++f) {
      const FlatVector<double> s = patch_alone(levels[k], f, an);
      for (size_t u = 0; u < s.size(); ++u) want[u] += std::abs(s[u]);
    }
    ASSERT_EQ(x[k].size(), want.size());
    for (size_t u = 0; u < want.size(); ++u) {
      ASSERT_NEAR(x[k][u], want[u], 1e-12 * (1 + want[u])) << "level " << levels[k] << " " << u;
    }
  }
}

// The bound of a face T of level a_k holds at every finest vertex of T whatever set of whole
// patches of levels >= a_k a client lacks (here: each left out with probability 1/2, and all of
// them).
TEST_P(PatchStopBoundsOn, HoldWhateverWholePatchesAClientLacks) {
  make(6, 7);
  const std::vector<int>& levels = layout->patch_levels();
  const int L = forest->level();
  const auto bounds =
      patch_stop_bounds(vt(), levels, c, coarse_patch_magnitudes(vt(), *layout, c, reach()));
  ASSERT_EQ(bounds.size(), levels.size());
  FlatVector<double> full = c;
  t->synthesise(full, 0, L);
  const auto faces = forest->faces(L);
  std::mt19937_64 rng(19);
  for (size_t k = 0; k < levels.size(); ++k) {
    for (int trial = 0; trial < 4; ++trial) {
      FlatVector<double> part = c;
      for (size_t q = k; q < levels.size(); ++q) {
        for (uint64_t f = 0; f < forest->face_count(levels[q]); ++f) {
          if (trial > 0 && rng() % 2) continue;
          for (uint32_t v : layout->patch_vertices(TriangleId::from_index(levels[q], f))) {
            part[v] = 0;
          }
        }
      }
      t->synthesise(part, 0, L);
      const int shift = 2 * (L - levels[k]);
      for (size_t g = 0; g < faces.size(); ++g) {
        for (uint32_t v : faces[g]) {
          ASSERT_LE(std::abs(part[v] - full[v]), bounds[k][g >> shift] * (1 + 1e-12) + 1e-12)
              << "level " << levels[k] << " trial " << trial << " vertex " << v;
        }
      }
    }
  }
}

// The finest patch level keeps the magnitude bound to the bit; the coarser ones are never above
// it (B_k <= U_{a_k} at every vertex) and, by the cancellation the signed syntheses keep, below
// it on the whole (Linear's weights are all positive, so there only the signs of the gammas
// inside a patch cancel).
TEST_P(PatchStopBoundsOn, AreTheMagnitudeBoundAtTheFinestPatchLevelAndTighterAbove) {
  make(7, 5);
  const std::vector<int>& levels = layout->patch_levels();
  const auto bounds =
      patch_stop_bounds(vt(), levels, c, coarse_patch_magnitudes(vt(), *layout, c, reach()));
  const auto magnitude = stop_bounds(vt(), c, levels);
  EXPECT_EQ(bounds.back(), magnitude.back());
  for (size_t k = 0; k + 1 < levels.size(); ++k) {
    double ours = 0, theirs = 0;
    for (size_t f = 0; f < bounds[k].size(); ++f) {
      ASSERT_LE(bounds[k][f], magnitude[k][f] * (1 + 1e-6)) << "level " << levels[k] << " " << f;
      ours += bounds[k][f];
      theirs += magnitude[k][f];
    }
    // The lifted bases' update steps put negative weights in every level's magnitude synthesis:
    // there the gain is largest.
    const bool lifted = is_lifted(std::get<0>(GetParam()));
    EXPECT_LT(ours, (lifted ? 0.9 : 1.0) * theirs) << "level " << levels[k];
  }
}

// The bounds at the vertices a client draws when it stops at a face T of level a_k (against the
// source, format version 3): at T's corners whatever whole patches of levels >= a_k it lacks, and
// at each vertex inside T's edges (found here as the vertices T shares with another face of its
// level) whatever it lacks from the first patch level at or above that vertex's own, as a client
// drawing it as a corner of a finer leaf does. Never above patch_stop_bounds, which also counts
// T's inside, and well below it on the whole at the coarse levels.
TEST_P(PatchStopBoundsOn, DrawnBoundsHoldAtTheVerticesAClientDrawsWhenItStops) {
  make(6, 7);
  const std::vector<int>& levels = layout->patch_levels();
  const int L = forest->level();
  const auto coarse = coarse_patch_magnitudes(vt(), *layout, c, reach());
  const auto drawn = patch_drawn_bounds(vt(), levels, c, coarse);
  const auto stop = patch_stop_bounds(vt(), levels, c, coarse);
  ASSERT_EQ(drawn.size(), levels.size());
  FlatVector<double> full = c;
  t->synthesise(full, 0, L);
  auto level_of = [&](uint32_t v) {
    int j = 0;
    while (v >= forest->vertex_count(j)) ++j;
    return j;
  };
  // part[q]: lacking every patch of levels >= levels[q] (each with probability 1/2 in trial 1).
  std::mt19937_64 rng(23);
  const auto faces = forest->faces(L);
  for (int trial = 0; trial < 2; ++trial) {
    std::vector<FlatVector<double>> part(levels.size(), c);
    for (size_t q = 0; q < levels.size(); ++q) {
      for (size_t r = q; r < levels.size(); ++r) {
        for (uint64_t f = 0; f < forest->face_count(levels[r]); ++f) {
          if (trial > 0 && rng() % 2) continue;
          for (uint32_t v : layout->patch_vertices(TriangleId::from_index(levels[r], f)))
            part[q][v] = 0;
        }
      }
      t->synthesise(part[q], 0, L);
    }
    for (size_t k = 0; k < levels.size(); ++k) {
      const int a = levels[k];
      const int shift = 2 * (L - a);
      // The faces of level a each finest vertex belongs to.
      std::vector<std::vector<uint64_t>> owners(full.size());
      for (size_t g = 0; g < faces.size(); ++g) {
        for (uint32_t v : faces[g]) {
          auto& o = owners[v];
          if (std::find(o.begin(), o.end(), g >> shift) == o.end()) o.push_back(g >> shift);
        }
      }
      for (uint32_t v = 0; v < full.size(); ++v) {
        const int j = level_of(v);
        if (owners[v].size() < 2 || (j > a && j > levels.back())) continue;  // inside, or finest
        size_t q = k;
        if (j > a) {
          q = 0;
          while (levels[q] < j) ++q;
        }
        const double err = std::abs(part[q][v] - full[v]);
        for (uint64_t f : owners[v]) {
          ASSERT_LE(err, drawn[k][f] * (1 + 1e-12) + 1e-12)
              << "level " << a << " face " << f << " vertex " << v << " of level " << j;
        }
      }
    }
  }
  for (size_t k = 0; k < levels.size(); ++k) {
    double ours = 0, theirs = 0;
    for (size_t f = 0; f < drawn[k].size(); ++f) {
      ASSERT_LE(drawn[k][f], stop[k][f]) << "level " << levels[k] << " " << f;
      ours += drawn[k][f];
      theirs += stop[k][f];
    }
    if (k + 1 < levels.size()) {
      EXPECT_LT(ours, 0.8 * theirs) << "level " << levels[k];
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Bases, PatchStopBoundsOn,
    ::testing::Combine(::testing::Values(Basis::kLinear, Basis::kLiftedLinear, Basis::kQuadratic,
                                         Basis::kLiftedQuadratic, Basis::kButterfly,
                                         Basis::kLiftedButterfly),
                       ::testing::Values(ShapeKind::kTetrahedron, ShapeKind::kOctahedron,
                                         ShapeKind::kIcosahedron, ShapeKind::kHemisphere)),
    testing_names::basis_on_shape_name);

}  // namespace
}  // namespace spherelet
