#include "spherelet/core/source_bound.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "spherelet/core/error_bound.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {
namespace {

// Samples at random points (never on an edge, in practice), a few per row.
class RandomSamples final : public SourceSamples {
 public:
  RandomSamples(int rows, int per_row, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> z(-1, 1), lon(-180, 180), value(-500, 500);
    rows_.resize(static_cast<size_t>(rows));
    for (auto& row : rows_) {
      for (int k = 0; k < per_row; ++k) {
        row.push_back({{std::asin(z(rng)) * 180 / std::numbers::pi, lon(rng)}, value(rng)});
      }
    }
  }
  size_t row_count() const override { return rows_.size(); }
  void row(size_t r, std::vector<SourceSample>& out, double& weight) const override {
    out = rows_[r];
    weight = 1.0 + static_cast<double>(r % 3);
  }
  const std::vector<std::vector<SourceSample>>& rows() const { return rows_; }

 private:
  std::vector<std::vector<SourceSample>> rows_;
};

// Whether the unit vector q lies in the spherical triangle (a, b, c), counter-clockwise, its
// edges included: the test's own containment, not point location's descent.
bool inside(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c, double slack) {
  return triple(q, b, c) >= -slack && triple(q, c, a) >= -slack && triple(q, a, b) >= -slack;
}

// Whether v lies on the great-circle arc from a to b, strictly between them.
bool on_edge(const Vec3& v, const Vec3& a, const Vec3& b) {
  if (std::abs(triple(v, a, b)) > 1e-12) return false;
  const double ab = dot(a, b);
  return dot(v, a) > ab + 1e-12 && dot(v, b) > ab + 1e-12;
}

struct Reference {
  std::vector<std::vector<double>> flat, vertex;
};

// source_bound.h's definitions, by brute force over every face, vertex and sample.
Reference reference(const GeodesicForest& g, const std::vector<double>& full,
                    const std::vector<double>& source, const RandomSamples* samples,
                    const std::vector<int>& levels) {
  const int L = g.level();
  const auto pos = g.positions();
  const uint32_t n = g.vertex_count(L);
  Reference r;
  for (int j : levels) {
    const auto faces = g.faces(j);
    std::vector<double> flat(faces.size(), 0), vertex(faces.size(), 0);
    for (size_t f = 0; f < faces.size(); ++f) {
      const Vec3 &a = pos[faces[f][0]], &b = pos[faces[f][1]], &c = pos[faces[f][2]];
      const double va = full[faces[f][0]], vb = full[faces[f][1]], vc = full[faces[f][2]];
      double sampled = 0;
      if (samples != nullptr) {
        for (const auto& row : samples->rows()) {
          for (const SourceSample& s : row) {
            const Vec3 q = to_unit_vector(s.at);
            if (!inside(q, a, b, c, 0)) continue;
            sampled =
                std::max(sampled, std::abs(interpolate_gnomonic(q, a, b, c, va, vb, vc) - s.value));
          }
        }
      }
      double edge = 0, in_vertex = 0;
      for (uint32_t v = 0; v < n; ++v) {
        if (inside(pos[v], a, b, c, 1e-13)) {
          in_vertex = std::max(in_vertex, std::abs(full[v] - source[v]));
        }
        if (j < L && (on_edge(pos[v], a, b) || on_edge(pos[v], b, c) || on_edge(pos[v], c, a))) {
          edge =
              std::max(edge, std::abs(full[v] - interpolate_gnomonic(pos[v], a, b, c, va, vb, vc)));
        }
      }
      double theta = 0;
      for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
        theta = std::max(theta, std::acos(std::clamp(dot(p, q), -1.0, 1.0)));
      }
      const double geometry =
          j < L ? 0.375 * theta * theta * (std::max({va, vb, vc}) - std::min({va, vb, vc})) : 0;
      flat[f] = sampled + edge + geometry;
      vertex[f] = in_vertex;
    }
    r.flat.push_back(flat);
    r.vertex.push_back(vertex);
  }
  // Drawing a face's descendants instead: their flat() counts too.
  for (size_t i = levels.size() - 1; i-- > 0;) {
    const int shift = 2 * (levels[i + 1] - levels[i]);
    for (size_t f = 0; f < r.flat[i].size(); ++f) {
      for (size_t c = f << shift; c < (f + 1) << shift; ++c) {
        r.flat[i][f] = std::max(r.flat[i][f], r.flat[i + 1][c]);
      }
    }
  }
  return r;
}

struct Relief {
  GeodesicForest forest{ShapeKind::kOctahedron, 4};
  std::vector<double> full, source;
  std::vector<int> levels{0, 2, 4};
};

Relief relief(unsigned seed) {
  Relief s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-20, 20);
  const auto pos = s.forest.positions();
  for (const Vec3& p : pos) {
    const double height = 3000 * std::sin(3 * p.x) * std::cos(2 * p.y) + 500 * p.z;
    s.full.push_back(height);
    s.source.push_back(height + noise(rng));
  }
  return s;
}

void expect_matches(const SourceErrors& got, const Reference& want) {
  for (size_t i = 0; i < want.flat.size(); ++i) {
    ASSERT_EQ(got.flat[i].size(), want.flat[i].size());
    for (size_t f = 0; f < want.flat[i].size(); ++f) {
      // Stored as floats rounded up: never below the definition, and within float rounding.
      EXPECT_GE(static_cast<double>(got.flat[i][f]), want.flat[i][f]) << i << " " << f;
      EXPECT_NEAR(got.flat[i][f], want.flat[i][f], 1e-6 * (1 + want.flat[i][f])) << i << " " << f;
      EXPECT_GE(static_cast<double>(got.vertex[i][f]), want.vertex[i][f]) << i << " " << f;
      EXPECT_NEAR(got.vertex[i][f], want.vertex[i][f], 1e-6 * (1 + want.vertex[i][f]));
    }
  }
}

TEST(SourceErrors, AreTheDefinitionsByBruteForce) {
  const Relief s = relief(1);
  const RandomSamples samples(40, 50, 2);
  const SourceErrors got = source_errors(s.forest, s.full, s.source, &samples, s.levels);
  EXPECT_EQ(got.levels, s.levels);
  EXPECT_EQ(got.samples, 2000u);
  expect_matches(got, reference(s.forest, s.full, s.source, &samples, s.levels));
}

TEST(SourceErrors, WithoutSamplesTheFlatTermsAreTheEdgesAndTheGeometryAlone) {
  const Relief s = relief(3);
  const SourceErrors got = source_errors(s.forest, s.full, s.source, nullptr, s.levels);
  EXPECT_EQ(got.samples, 0u);
  EXPECT_EQ(got.max, 0);
  const Reference want = reference(s.forest, s.full, s.source, nullptr, s.levels);
  expect_matches(got, want);
  for (float v : got.flat.back()) EXPECT_EQ(v, 0.0f);  // nothing finer to draw at L
}

// The summary is at the samples, drawn flat at the finest level, with the rows' weights; the
// tolerance is the largest bound at the finest level.
TEST(SourceErrors, SummaryAndToleranceAreTheFinestLevels) {
  const Relief s = relief(5);
  const RandomSamples samples(30, 40, 6);
  const SourceErrors got = source_errors(s.forest, s.full, s.source, &samples, s.levels);
  const auto pos = s.forest.positions();
  const auto faces = s.forest.faces(4);
  double max = 0, sq = 0, abs = 0, ref = 0, w = 0;
  for (size_t r = 0; r < samples.rows().size(); ++r) {
    const double weight = 1.0 + static_cast<double>(r % 3);
    for (const SourceSample& x : samples.rows()[r]) {
      const Vec3 q = to_unit_vector(x.at);
      for (const Triangle& f : faces) {
        if (!inside(q, pos[f[0]], pos[f[1]], pos[f[2]], 0)) continue;
        const double d = std::abs(interpolate_gnomonic(q, pos[f[0]], pos[f[1]], pos[f[2]],
                                                       s.full[f[0]], s.full[f[1]], s.full[f[2]]) -
                                  x.value);
        max = std::max(max, d);
        sq += weight * d * d;
        abs += weight * d;
        ref += weight * std::abs(x.value);
        w += weight;
        break;
      }
    }
  }
  EXPECT_NEAR(got.max, max, 1e-9 * max);
  EXPECT_NEAR(got.rms, std::sqrt(sq / w), 1e-9 * max);
  EXPECT_NEAR(got.relative_l1, abs / ref, 1e-9);
  double tolerance = 0;
  for (size_t f = 0; f < faces.size(); ++f) {
    tolerance = std::max({tolerance, static_cast<double>(got.flat.back()[f]),
                          static_cast<double>(got.vertex.back()[f])});
  }
  EXPECT_EQ(got.tolerance, tolerance);
  EXPECT_GE(got.tolerance, got.max);  // every sample is in a finest face
}

// A coarse face's bound covers drawing any of its descendants instead of it.
TEST(SourceErrors, CoarseFacesCoverTheirDescendants) {
  const Relief s = relief(7);
  const RandomSamples samples(20, 30, 8);
  const SourceErrors got = source_errors(s.forest, s.full, s.source, &samples, s.levels);
  for (size_t i = 0; i + 1 < s.levels.size(); ++i) {
    const int shift = 2 * (s.levels[i + 1] - s.levels[i]);
    for (size_t f = 0; f < got.flat[i].size(); ++f) {
      for (size_t c = f << shift; c < (f + 1) << shift; ++c) {
        EXPECT_GE(got.flat[i][f], got.flat[i + 1][c]);
        EXPECT_GE(got.vertex[i][f], got.vertex[i + 1][c]);
      }
    }
  }
}

// Points off the forest's vertices with values (a refinement's deep vertices), and where they lie
// strictly inside a face's edges.
struct DeepPoint {
  Vec3 at;
  double value = 0;
};

// The largest |value - P_F| over the points strictly inside F's edges, per face of level j; -1
// where there are none.
std::vector<double> deep_edge_reference(const GeodesicForest& g, const std::vector<double>& full,
                                        int j, const std::vector<DeepPoint>& deep) {
  const auto pos = g.positions();
  const auto faces = g.faces(j);
  std::vector<double> out(faces.size(), -1);
  for (size_t f = 0; f < faces.size(); ++f) {
    const Vec3 &a = pos[faces[f][0]], &b = pos[faces[f][1]], &c = pos[faces[f][2]];
    for (const DeepPoint& d : deep) {
      if (!on_edge(d.at, a, b) && !on_edge(d.at, b, c) && !on_edge(d.at, c, a)) continue;
      out[f] = std::max(
          out[f], std::abs(d.value - interpolate_gnomonic(d.at, a, b, c, full[faces[f][0]],
                                                          full[faces[f][1]], full[faces[f][2]])));
    }
  }
  return out;
}

// add_deep_terms against source_bound.h's definitions with the deep vertices among the fans' by
// brute force: each coarse face's own edge term is the larger of the finest vertices' and the
// deep points' on its edges (not their sum), each raised finest face's flat() is at least its
// bound, the maxima are folded again, and the tolerance stays the base's. Faces no deep point or
// raised face reaches keep their bits.
TEST(AddDeepTerms, TakeTheLargerEdgeTermAndTheDeepSubtrees) {
  const Relief s = relief(11);
  const RandomSamples samples(30, 40, 12);
  const int L = s.forest.level();
  SourceErrors got = source_errors(s.forest, s.full, s.source, &samples, s.levels);
  const SourceErrors before = got;
  // Deep points: the midpoints of the edges of every 5th face of level L, far off the flat at
  // some and on it at others, so that either edge term may be the larger.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> off(-4000, 4000);
  const auto pos = s.forest.positions();
  const auto finest = s.forest.faces(L);
  std::vector<DeepPoint> deep;
  for (size_t f = 0; f < finest.size(); f += 5) {
    for (int e = 0; e < 3; ++e) {
      const uint32_t u = finest[f][(e + 1) % 3], v = finest[f][(e + 2) % 3];
      const double mean = (s.full[u] + s.full[v]) / 2;
      deep.push_back({edge_midpoint(pos[u], pos[v]), f % 2 ? mean + off(rng) : mean});
    }
  }
  std::vector<std::vector<float>> edge;
  for (size_t i = 0; i + 1 < s.levels.size(); ++i) {
    const auto d = deep_edge_reference(s.forest, s.full, s.levels[i], deep);
    edge.emplace_back(d.size());
    for (size_t f = 0; f < d.size(); ++f) edge.back()[f] = bound_to_float(std::max(d[f], 0.0));
  }
  std::vector<std::pair<uint64_t, float>> below;
  for (uint64_t f = 3; f < finest.size(); f += 17)
    below.emplace_back(f, 700.0f + static_cast<float>(f % 7));
  add_deep_terms(got, edge, below);

  // The reference: source_bound.h's flat() with the deep points among the fans' vertices.
  Reference want = reference(s.forest, s.full, s.source, &samples, s.levels);
  {
    // The reference folded; unfold by recomputing each level's own terms (the brute force again,
    // with the deep points).
    const Reference own = reference(s.forest, s.full, s.source, &samples, {s.levels.back()});
    std::vector<std::vector<double>> flat(s.levels.size());
    flat.back() = own.flat[0];
    for (const auto& [f, b] : below) flat.back()[f] = std::max(flat.back()[f], double{b});
    for (size_t i = 0; i + 1 < s.levels.size(); ++i) {
      const int j = s.levels[i];
      const auto d = deep_edge_reference(s.forest, s.full, j, deep);
      const auto faces = s.forest.faces(j);
      flat[i].resize(faces.size());
      for (size_t f = 0; f < faces.size(); ++f) {
        const Vec3 &a = pos[faces[f][0]], &b = pos[faces[f][1]], &c = pos[faces[f][2]];
        const double va = s.full[faces[f][0]], vb = s.full[faces[f][1]], vc = s.full[faces[f][2]];
        double sampled = 0;
        for (const auto& row : samples.rows()) {
          for (const SourceSample& x : row) {
            const Vec3 q = to_unit_vector(x.at);
            if (inside(q, a, b, c, 0))
              sampled = std::max(sampled,
                                 std::abs(interpolate_gnomonic(q, a, b, c, va, vb, vc) - x.value));
          }
        }
        double fans = std::max(d[f], 0.0);
        for (uint32_t v = 0; v < s.forest.vertex_count(L); ++v) {
          if (on_edge(pos[v], a, b) || on_edge(pos[v], b, c) || on_edge(pos[v], c, a))
            fans = std::max(
                fans, std::abs(s.full[v] - interpolate_gnomonic(pos[v], a, b, c, va, vb, vc)));
        }
        double theta = 0;
        for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}})
          theta = std::max(theta, std::acos(std::clamp(dot(p, q), -1.0, 1.0)));
        flat[i][f] = sampled + fans +
                     0.375 * theta * theta * (std::max({va, vb, vc}) - std::min({va, vb, vc}));
      }
    }
    for (size_t i = s.levels.size() - 1; i-- > 0;) {
      const int shift = 2 * (s.levels[i + 1] - s.levels[i]);
      for (size_t f = 0; f < flat[i].size(); ++f)
        for (size_t c = f << shift; c < (f + 1) << shift; ++c)
          flat[i][f] = std::max(flat[i][f], flat[i + 1][c]);
    }
    want.flat = flat;
  }
  expect_matches(got, want);
  EXPECT_EQ(got.tolerance, before.tolerance);
  size_t grew = 0, kept = 0;
  for (size_t i = 0; i < s.levels.size(); ++i) {
    for (size_t f = 0; f < got.flat[i].size(); ++f) {
      EXPECT_GE(got.flat[i][f], before.flat[i][f]);
      grew += got.flat[i][f] > before.flat[i][f];
      kept += got.flat[i][f] == before.flat[i][f];
    }
  }
  EXPECT_GT(grew, 0u);
  EXPECT_GT(kept, 0u);
  // Untouched faces keep their bits: nothing deep in the forest gives every face its own bound.
  SourceErrors same = before;
  std::vector<std::vector<float>> none;
  for (size_t i = 0; i + 1 < s.levels.size(); ++i) none.emplace_back(edge[i].size(), 0.0f);
  add_deep_terms(same, none, {});
  EXPECT_EQ(same.flat, before.flat);
}

TEST(BoundToFloat, IsTheNearestFloatAtOrAbove) {
  for (double x : {0.0, 1.0, 0.1, 1e-30, 123456.789, 3.4e38}) {
    const float f = bound_to_float(x);
    EXPECT_GE(static_cast<double>(f), x);
    EXPECT_LT(static_cast<double>(std::nextafter(f, 0.0f)), x == 0 ? 1e-300 : x);
  }
}

}  // namespace
}  // namespace spherelet
