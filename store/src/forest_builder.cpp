#include "spherelet/store/forest_builder.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/deep_patch.h"
#include "spherelet/core/error_bound.h"
#include "spherelet/core/parallel.h"
#include "spherelet/core/patch_layout.h"
#include "spherelet/core/source_bound.h"
#include "spherelet/core/source_refinement.h"
#include "spherelet/core/subdivision.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {
namespace {

void tell(const BuildProgressFn& progress, const char* stage) {
  if (progress) progress(stage, 0);
}

// Quantizes the gammas in place (prefix layout: entries at and above vertex_count(0)) and
// returns the integers.
std::vector<int64_t> quantize(FlatVector<double>& c, size_t first, double quantum) {
  std::vector<int64_t> q(c.size(), 0);
  for (size_t m = first; m < c.size(); ++m) {
    const double r = std::nearbyint(c[m] / quantum);
    if (!(std::abs(r) < 9e15))
      throw std::invalid_argument("a coefficient does not fit the quantum");
    q[m] = static_cast<int64_t>(r);
    c[m] = r * quantum;
  }
  return q;
}

// The patches' packed gammas, the patches independent of each other and split over the cores;
// their stop bounds come later (fill_stop_bounds), so that the integers can go first.
ForestPatches cut_patches(const PatchLayout& layout, const std::vector<int64_t>& q) {
  const GeodesicForest& forest = layout.forest();
  ForestPatches out;
  const uint32_t roots = forest.shape().root_count();
  for (int a : layout.patch_levels()) {
    out.patch_levels.push_back(a);
    auto& entries = out.entries.emplace_back(roots * PatchLayout::faces_per_root(a));
    parallel_for(
        entries.size(),
        [&](size_t begin, size_t end) {
          std::vector<int64_t> values;
          for (size_t f = begin; f < end; ++f) {
            const std::vector<uint32_t> vertices =
                layout.patch_vertices(TriangleId::from_index(a, f));
            values.resize(vertices.size());
            for (size_t k = 0; k < vertices.size(); ++k) values[k] = q[vertices[k]];
            encode_coefficients(values, entries[f].coefficients);
            entries[f].coefficient_count = static_cast<uint32_t>(vertices.size());
          }
        },
        1);
  }
  return out;
}

// The stop bounds against the source (source_bound.h): the vertex stop bound B of each patch
// triangle plus the larger of its flat and vertex errors, and each patch's bound once applied,
// the largest stop bound of the faces it refines to (at the finest level, max(flat, vertex)).
void fill_stop_bounds(ForestPatches& patches, const std::vector<std::vector<float>>& stop,
                      const SourceErrors& source) {
  const size_t n = patches.entries.size();
  assert(source.levels.size() == n + 1);
  std::vector<std::vector<float>> bound(n + 1);
  for (size_t i = 0; i <= n; ++i) {
    const auto& flat = source.flat[i];
    const auto& vertex = source.vertex[i];
    bound[i].resize(flat.size());
    for (size_t f = 0; f < flat.size(); ++f) {
      const double b = (i < n ? static_cast<double>(stop[i][f]) : 0.0) +
                       std::max(static_cast<double>(flat[f]), static_cast<double>(vertex[f]));
      bound[i][f] = bound_to_float(b);
    }
  }
  // A client holding some of a face's finer patches draws its descendants instead, whose drawn
  // vertices (inside the face) its own vertex term does not see: a face's bound is the largest of
  // its own and its descendants' at the next patch level, folded from the finest up.
  for (size_t i = n; i-- > 0;) {
    const int shift = 2 * (source.levels[i + 1] - source.levels[i]);
    for (size_t f = 0; f < bound[i].size(); ++f) {
      for (size_t c = f << shift; c < (f + 1) << shift; ++c)
        bound[i][f] = std::max(bound[i][f], bound[i + 1][c]);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    auto& entries = patches.entries[i];
    const int shift = 2 * (source.levels[i + 1] - source.levels[i]);
    for (size_t f = 0; f < entries.size(); ++f) {
      entries[f].stop_bound = bound[i][f];
      float applied = 0;
      for (size_t c = f << shift; c < (f + 1) << shift; ++c)
        applied = std::max(applied, bound[i + 1][c]);
      entries[f].applied_bound = applied;
    }
  }
}

// lambda_{L,k} = f at the finest vertices (quadrature.h's sample_vertices), split over the cores.
FlatVector<double> sample_concurrently(const GeodesicForest& forest, const SphereFunction& f) {
  const auto p = forest.positions();
  FlatVector<double> out(forest.vertex_count(forest.level()));
  parallel_for(out.size(), [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) out[k] = f(p[k]);
  });
  return out;
}

// What part of a split build (forest_builder.h) build() makes: a part's pieces, or the whole
// from every part's.
struct Split {
  uint32_t part = 0, parts = 0;                       // build_part: the share to refine, then stop
  std::vector<RefinedPiece>* refined = nullptr;       // ... and where its pieces go
  std::optional<std::span<const RefinedPiece>> join;  // merging: every part's pieces
};

// The refinement below L (source_refinement.h) cut into deep patches (deep_patch.h) with their
// bounds: a face's bound is the larger of its flat bound and the vertex error it can see (the
// deep vertices' rounding, its base corners' error), folded over its subtree, since a client that
// holds some of its deep patches draws those instead. A patch's stop bound is its face's; once
// applied, the largest of the faces its band refines to. The base's bounds against the source
// (`against`, before fill_stop_bounds) take in what the deep patches do to the base faces a client
// draws (add_deep_terms): the fans of the coarser faces through the deep vertices their refined
// neighbours put on their edges, and at level L each face drawn otherwise than flat.
// With the pieces of a split build (Split::join), the refinement joins them instead of refining
// its own.

SourceRefinementOptions refinement_options(const BuildOptions& o) {
  return {.tolerance = o.tolerance,
          .max_level = o.max_level,
          .quantum = o.quantum,
          .basis = Basis::kLinear};
}

std::function<void(double)> refining(const BuildProgressFn& progress) {
  return [&progress](double share) {
    if (progress) progress(build_stage::kRefining, share);
  };
}

void refine_below(const BuildOptions& o, const SphereFunction& f, const SourceSamples& samples,
                  SourceErrors& against, BuiltForest& b, const BuildProgressFn& progress,
                  const Split& split) {
  const auto r = split.join
                     ? SourceRefinement(*b.forest, b.representation, f, samples,
                                        refinement_options(o), *split.join, refining(progress))
                     : SourceRefinement(*b.forest, b.representation, f, samples,
                                        refinement_options(o), refining(progress));
  const SparseForest& g = r.forest();
  const int L = o.level;
  const uint32_t n = g.triangle_count();
  const std::vector<float>& base_vertex = against.vertex.back();
  // Children are numbered after their parents: one sweep from the end folds every subtree.
  std::vector<float> below(n, 0);
  for (uint32_t t = n; t-- > 0;) {
    const TriangleId id = g.id(t);
    if (id.level() < L) continue;
    const double vertex = std::max(r.stats().max_vertex_error,
                                   static_cast<double>(base_vertex[id.parent(L).index()]));
    below[t] = bound_to_float(std::max(r.flat_bound(t), vertex));
    if (!g.subdivided(t)) continue;
    for (int c = 0; c < 4; ++c) below[t] = std::max(below[t], below[g.child(t, c)]);
  }
  {
    tell(progress, build_stage::kBoundingDeep);
    // The level-L faces a client may draw otherwise than flat: fanned, those on whose edges a
    // finer neighbour puts vertices, with their leaf bound and the deep vertices' own error; from
    // their deep patches, the subdivided ones, with their children's subtrees. The others are
    // drawn as before.
    std::vector<std::pair<uint64_t, float>> finest;
    for (uint32_t t = 0; t < n; ++t) {
      const TriangleId id = g.id(t);
      if (id.level() != L) continue;
      const bool fanned = r.has_hanging_vertex(t), subdivided = g.subdivided(t);
      if (!fanned && !subdivided) continue;
      float bound = 0;
      if (fanned) {
        const double vertex =
            std::max(r.stats().max_vertex_error, static_cast<double>(base_vertex[id.index()]));
        bound = bound_to_float(std::max(r.leaf_bound(t), vertex));
      }
      if (subdivided) {
        for (int c = 0; c < 4; ++c) bound = std::max(bound, below[g.child(t, c)]);
      }
      finest.emplace_back(id.index(), bound);
    }
    const std::span<const int> coarser(against.levels.data(), against.levels.size() - 1);
    add_deep_terms(against, r.edge_errors(coarser), finest);
  }
  // What a client holding everything draws is fixed, so its error is measured, not bounded: the
  // last pass's largest at every sample, and at every vertex (the deep ones' rounding, the base's).
  double tolerance = std::max(r.stats().max_error, r.stats().max_vertex_error);
  for (float v : base_vertex) tolerance = std::max(tolerance, static_cast<double>(v));
  auto gamma = [&](IdEdge e) {
    const auto t = g.find(e.id);
    if (!t) throw std::logic_error("a deep midpoint's owner is missing");
    const auto& c = g.corners(*t);
    const auto v = g.find_vertex(
        edge_midpoint(g.position(c[(e.edge + 1) % 3]), g.position(c[(e.edge + 2) % 3])));
    if (!v) throw std::logic_error("a deep midpoint is missing");
    return r.gamma(*v);
  };
  auto applied = [&](auto& self, uint32_t t, int last) -> float {
    float worst = 0;
    for (int c = 0; c < 4; ++c) {
      const uint32_t k = g.child(t, c);
      const bool inside = g.id(k).level() < last && g.subdivided(k);
      worst = std::max(worst, inside ? self(self, k, last) : below[k]);
    }
    return worst;
  };
  tell(progress, build_stage::kCuttingDeepPatches);
  std::vector<int64_t> q;
  for (uint32_t t = 0; t < n; ++t) {
    const TriangleId id = g.id(t);
    if (id.level() < L || (id.level() - L) % o.deep_band != 0 || !g.subdivided(t)) continue;
    ForestPatches::DeepEntry& e = b.patches.deep.emplace_back();
    e.id = id;
    encode_deep_patch(
        g.shape(), id, o.deep_band, [&](TriangleId x) { return r.subdivided(x); }, gamma, e.mask,
        q);
    encode_coefficients(q, e.coefficients);
    e.coefficient_count = static_cast<uint32_t>(q.size());
    e.stop_bound = below[t];
    e.applied_bound = applied(applied, t, id.level() + o.deep_band);
  }
  std::sort(b.patches.deep.begin(), b.patches.deep.end(),
            [](const auto& x, const auto& y) { return x.id.raw() < y.id.raw(); });
  ForestHeader& h = b.header;
  h.deep_level = r.level();
  h.tolerance = tolerance;
  h.representation_error = {r.stats().max_error, r.stats().rms, r.stats().relative_l1};
  b.refinement = r.stats();
}

BuiltForest build(const BuildOptions& o, const SphereFunction& f, const BuildProgressFn& progress,
                  const SourceSamples* samples, const Split& split) {
  if (!is_vertex_basis(o.basis) || o.basis == Basis::kLazy) {
    throw std::invalid_argument("serving supports the vertex bases other than lazy for now");
  }
  if (o.level < 1 || o.level > GeodesicForest::kMaxLevel) {
    throw std::invalid_argument("level must lie in 1.." +
                                std::to_string(GeodesicForest::kMaxLevel));
  }
  if (o.band < 1 || o.band > 6) throw std::invalid_argument("band must lie in 1..6");
  if (!(o.quantum > 0) || !std::isfinite(o.quantum)) {
    throw std::invalid_argument("quantum must be a positive number");
  }
  if (o.format_version < 2 || o.format_version > ForestHeader::kVersion) {
    throw std::invalid_argument("format version must lie in 2.." +
                                std::to_string(ForestHeader::kVersion));
  }
  if (o.tolerance != 0) {
    // Deep values are the source within half a quantum and base vertices within a few quanta.
    if (!std::isfinite(o.tolerance) || !(o.tolerance >= o.quantum))
      throw std::invalid_argument("tolerance must be a number of at least the quantum");
    if (o.max_level <= o.level || o.max_level > TriangleId::kMaxLevel)
      throw std::invalid_argument("max level must lie in " + std::to_string(o.level + 1) + ".." +
                                  std::to_string(TriangleId::kMaxLevel));
    if (o.deep_band < 1 || o.deep_band > 6)
      throw std::invalid_argument("deep band must lie in 1..6");
    if (samples == nullptr)
      throw std::invalid_argument("a tolerance needs the source's samples (a raster)");
    if (o.format_version < 4) throw std::invalid_argument("a tolerance needs format version 4");
  } else if (split.refined || split.join) {
    throw std::invalid_argument("a split build needs a tolerance (only the refinement is split)");
  }
  if (o.format_version < 3 && o.lifting == LiftingIntegrals::kLocalRefined) {
    throw std::invalid_argument("format version 2 records the finest and local lifting rules only");
  }
  // The refined rule folds lifted Quadratic's integrals from 3 levels below each level
  // (lifting_integrals.h); past a level-9 temporary forest that runs on ids: minutes at level 7,
  // hours at 10 (docs/core.md). Refused rather than left to run.
  if (o.basis == Basis::kLiftedQuadratic && o.lifting == LiftingIntegrals::kLocalRefined &&
      o.level > kRefinedLiftedQuadraticLevels) {
    throw std::invalid_argument(
        "lifted Quadratic with the local-refined lifting rule is built to level " +
        std::to_string(kRefinedLiftedQuadraticLevels) +
        " at most (its integrals need 3 levels more); use --lifting local, or a lower level");
  }
  BuiltForest b;
  tell(progress, build_stage::kSubdividing);
  b.forest = std::make_unique<GeodesicForest>(o.shape, o.level);
  const GeodesicForest& forest = *b.forest;
  tell(progress, build_stage::kSampling);
  FlatVector<double> c = sample_concurrently(forest, f);
  // The source at the finest vertices, for the bounds against it (from format version 3).
  FlatVector<double> source;
  if (o.format_version >= 3 && !split.refined) source = c;
  tell(progress, build_stage::kAnalysing);
  // One analysis and one synthesis: the forest's own stencil arrays, not the packed copy, keep the
  // build's peak memory under 2 GB at icosahedron level 10.
  const VertexTransform t(forest, o.basis, o.lifting, StencilLayout::kShared);
  t.analyse(c, o.level);
  if (split.refined) {
    // A part needs only the base's values, the synthesis of the quantized coefficients, to refine
    // its pieces against: no patches, no bounds (the merge makes them).
    quantize(c, forest.vertex_count(0), o.quantum);
    tell(progress, build_stage::kSynthesising);
    t.synthesise(c, 0, o.level);
    tell(progress, build_stage::kRefining);
    *split.refined = SourceRefinement::refine_part(forest, c, f, *samples, refinement_options(o),
                                                   split.part, split.parts, refining(progress));
    return b;
  }
  std::vector<int> patch_levels;
  std::vector<FlatVector<double>> coarse;
  std::vector<std::vector<float>> stop;
  {
    tell(progress, build_stage::kCuttingPatches);
    const PatchLayout layout(forest, o.band);
    patch_levels = layout.patch_levels();
    {
      const std::vector<int64_t> q = quantize(c, forest.vertex_count(0), o.quantum);
      b.patches = cut_patches(layout, q);
      b.header.nonzero_count = static_cast<uint64_t>(std::count_if(
          q.begin() + forest.vertex_count(0), q.end(), [](int64_t v) { return v != 0; }));
    }
    tell(progress, build_stage::kBounding);
    // The coarse patches' signed syntheses (error_bound.h), while the layout is at hand.
    coarse = coarse_patch_magnitudes(t, layout, c, closure_rings(o.basis, o.shape));
  }  // the integers and the layout's tables go before the bounds' channels come
  // Against the source a client stopping at a face draws it flat: only the vertices it draws
  // there count (error_bound.h, patch_drawn_bounds); against the representation, all of them.
  stop = o.format_version >= 3 ? patch_drawn_bounds(t, patch_levels, c, coarse)
                               : patch_stop_bounds(t, patch_levels, c, coarse);
  coarse.clear();

  ForestHeader& h = b.header;
  h.shape = o.shape;
  h.basis = o.basis;
  h.lifting = o.lifting;
  h.level = o.level;
  h.band = o.band;
  h.quantum = o.quantum;
  h.units = o.units;
  h.source = o.source;
  h.body = o.body;
  h.radius = o.radius;
  h.footprint = o.footprint;
  h.holes = o.holes;
  h.root_lambda.assign(c.begin(), c.begin() + forest.vertex_count(0));
  h.coefficient_count = c.size() - forest.vertex_count(0);

  tell(progress, build_stage::kSynthesising);
  t.synthesise(c, 0, o.level);
  h.min_value = *std::min_element(c.begin(), c.end());
  h.max_value = *std::max_element(c.begin(), c.end());

  h.version = o.format_version;
  if (!h.bounds_against_source()) {
    // As before version 3: the vertex stop bounds alone, against the representation.
    for (size_t i = 0; i < stop.size(); ++i) {
      for (size_t k = 0; k < stop[i].size(); ++k) b.patches.entries[i][k].stop_bound = stop[i][k];
    }
    b.representation = std::move(c);
    return b;
  }
  tell(progress, build_stage::kMeasuring);
  std::vector<int> levels = patch_levels;
  levels.push_back(o.level);
  SourceErrors against = source_errors(forest, c, source, samples, levels);
  source = {};
  h.tolerance = against.tolerance;
  h.base_tolerance = against.tolerance;
  h.deep_band = o.deep_band;
  h.deep_level = o.level;
  h.source_samples = against.samples;
  if (samples != nullptr) {
    h.representation_error = {against.max, against.rms, against.relative_l1};
  } else {
    // Known at the finest vertices alone: the largest difference there.
    double worst = 0;
    for (float v : against.vertex.back()) worst = std::max(worst, static_cast<double>(v));
    h.representation_error = {worst, 0, 0};
  }
  b.representation = std::move(c);
  if (o.tolerance != 0) {
    tell(progress, build_stage::kRefining);
    refine_below(o, f, *samples, against, b, progress, split);
  }
  fill_stop_bounds(b.patches, stop, against);
  return b;
}

}  // namespace

BuiltForest build_forest(const BuildOptions& o, const SphereFunction& f,
                         const BuildProgressFn& progress, const SourceSamples* samples) {
  return build(o, f, progress, samples, {});
}

uint32_t piece_count(const BuildOptions& o) {
  return SourceRefinement::piece_count(base_shape(o.shape), o.level, refinement_options(o));
}

std::vector<RefinedPiece> build_part(const BuildOptions& o, const SphereFunction& f,
                                     const SourceSamples& samples, uint32_t part, uint32_t parts,
                                     const BuildProgressFn& progress) {
  std::vector<RefinedPiece> refined;
  build(o, f, progress, &samples,
        {.part = part, .parts = parts, .refined = &refined, .join = std::nullopt});
  return refined;
}

BuiltForest build_forest(const BuildOptions& o, const SphereFunction& f,
                         std::span<const RefinedPiece> pieces, const BuildProgressFn& progress,
                         const SourceSamples& samples) {
  return build(o, f, progress, &samples,
               {.part = 0, .parts = 0, .refined = nullptr, .join = pieces});
}

}  // namespace spherelet
