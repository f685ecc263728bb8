#pragma once

// SourceRefinement: a forest refined below its base level L, where the source needs it, until the
// surface drawn at full resolution is within a tolerance T of the source at every source sample
// and at every vertex (docs/design.md, "The error bound"; the paper's adaptive subdivision,
// section 4.3, with its restricted quadtrees, section 4.1).
//
// - The base: a dense forest of level L and the representation's values at its vertices (the
//   synthesis of the quantized coefficients, whatever the basis and lifting above L).
// - Below L the basis' prediction alone refines (the interpolating scheme of section 3.4, no
//   primal lifting): the value of a vertex new at level j+1 is its prediction from the level-j
//   values of Figure 5's sites plus its gamma, quantized to the quantum, and gamma is the
//   source's value there minus the prediction. So a deep vertex is the source within half a
//   quantum, the values above L do not move, and every gamma is computed once, coarse to fine,
//   from what is already there. Lifting below L would make every coarser lambda depend on the
//   deep gammas and the whole forest would have to be analysed again for each refinement.
// - The oracle: a leaf (a face of level >= L that is not subdivided) is subdivided while the
//   surface drawn from it misses the source by more than T at a sample inside it, and its level
//   is below M. The drawn surface is the leaf drawn flat (gnomonic interpolation of its corners,
//   point_evaluation.h), fanned through the midpoints its subdivided neighbours put on its edges
//   (leaf_fan.h): what a client holding everything draws. Subdividing follows the basis'
//   restriction (sparse_forest.h), so the prediction's sites are present and neighbouring leaves
//   differ by at most one level: each fan has at most one vertex per edge and no crack.
// - Passes: the first measures every sample, the next ones those whose leaf or drawn surface
//   changed (their base face was subdivided in, or a vertex below L appeared inside it or on its
//   edges), each subdividing the leaves that miss; they end with a pass over every sample in
//   which none misses but at M, whose figures are the forest's.
// - Pieces, then a join (docs/design.md, "Split builds"). The passes run first on each piece (a
//   face of the piece level P <= L) alone: its own samples, its own sparse forest, until a pass
//   asks for nothing. A piece's forest may subdivide faces outside it (the restriction), but it
//   never sees what the others ask. The join then holds the union of the pieces' subdivided faces
//   (closed under the restriction, as each piece's is) and passes on from there, first over the
//   base faces whose drawing differs from their own piece's (the seams), as above. So the forest
//   depends only on P, never on which pieces were refined together, in what order or on how many
//   cores: a build split into parts (refine_pieces, one share each) and joined (the constructor
//   taking pieces) is the single build, byte for byte.
//
// Memory is the refined part alone: the sparse forest holds the subdivided faces of levels >= L and
// their ancestors (with what the restriction adds), one value and gamma per vertex, and one face
// number per sample (the base face it lies in).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "spherelet/core/basis.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/source_bound.h"
#include "spherelet/core/sparse_forest.h"

namespace spherelet {

struct SourceRefinementOptions {
  double tolerance = 5;  // T, in the source's units: at least the quantum
  int max_level = 20;    // M: base level < M <= TriangleId::kMaxLevel
  double quantum = 1;    // the deep gammas' quantum, > 0
  // The basis whose prediction refines (a vertex basis other than lazy; lifting is not used below
  // the base level) and so whose restriction the forest keeps, at least the neighbours. Linear by
  // default: on etopo60 from level 7 to T = 5 it needs 0.97 M deep vertices and 1.8 MB of packed
  // gammas where Butterfly, whose restriction is the two-neighbourhood, needs 1.48 M and 2.8 MB
  // (bench/source_refinement_bench.cpp; docs/benchmarks.md, "Refined to a tolerance").
  Basis basis = Basis::kLinear;
  // P: the pieces are the faces of level min(P, L), refined alone before the join (see above).
  // 2 gives the icosahedron 320 pieces, so up to 320 parts.
  int piece_level = 2;
};

// What refining one piece alone gave (SourceRefinement::refine_pieces): the faces of level >= L
// its forest subdivided (its own and those the restriction added outside it), sorted; the faces it
// asked for per level from L; its passes.
struct RefinedPiece {
  uint32_t piece = 0;  // the piece's index at the piece level (TriangleId::index)
  std::vector<TriangleId> subdivided;
  std::vector<uint64_t> asked;
  int passes = 0;
  bool operator==(const RefinedPiece&) const = default;
};

struct SourceRefinementStats {
  // Per level j from L: the faces of level j the oracle asked to subdivide, and all the faces of
  // level j subdivided in the end (with those the restriction added).
  std::vector<size_t> asked, subdivided;
  size_t deep_vertices = 0;  // vertices below L
  int passes = 0;
  // At the samples, of the surface drawn at full resolution, after the last pass.
  size_t samples = 0;           // inside the shape
  size_t over_tolerance = 0;    // samples still more than T off (only where M stopped the oracle)
  double max_error = 0;         // the largest |drawn - source| at the samples
  double max_vertex_error = 0;  // the largest |value - source| at the deep vertices
  size_t memory_bytes = 0;      // the sparse forest, values and gammas, the samples' faces
  double rms = 0, relative_l1 = 0;  // at the samples, area-weighted (SourceSamples' weights)
  // Wall seconds: locating the samples, the passes' measures, subdividing, the new vertices'
  // values, the flat bounds.
  double seconds_locate = 0, seconds_measure = 0, seconds_refine = 0, seconds_values = 0,
         seconds_flat = 0;
};

// Share `part` of `parts` (1-based) of items of the weights given, in order: item i goes to the
// part whose slice of the total weight holds the middle of i's own, so the shares are contiguous
// runs in order, together every item once, each within one item's weight of total / parts. None
// for a part out of 1..parts.
std::vector<uint32_t> share_by_weight(std::span<const uint64_t> weights, uint32_t part,
                                      uint32_t parts);

class SourceRefinement {
 public:
  // `base`: the dense forest of level L; `base_values`: the representation at its vertices;
  // `source`: the source's continuous surface (the raster's bilinear one); `samples`: the source's
  // own samples. `base` and `base_values` must outlive the refinement (drawn_at reads them); the
  // others need not. Throws std::invalid_argument for options out of range (messages name the
  // option) or base_values shorter than the base's vertices. `progress`, if given, is told after
  // each pass and at the end (1) an estimate of the share of the refinement done, rising: the
  // samples measured so far over those and what the passes still to come are expected to measure
  // (each pass deepens the forest by at most a level); from the constructor's thread.
  SourceRefinement(const GeodesicForest& base, std::span<const double> base_values,
                   const SphereFunction& source, const SourceSamples& samples,
                   const SourceRefinementOptions& options,
                   const std::function<void(double)>& progress = {});
  // The join alone, from every piece refined (refine_pieces, in any calls): the same forest as
  // the constructor above. Throws std::invalid_argument as above, and when a piece is missing,
  // given twice or out of range, or holds a face of a level outside L..M-1 (the message names the
  // piece).
  SourceRefinement(const GeodesicForest& base, std::span<const double> base_values,
                   const SphereFunction& source, const SourceSamples& samples,
                   const SourceRefinementOptions& options, std::span<const RefinedPiece> pieces,
                   const std::function<void(double)>& progress = {});
  ~SourceRefinement();

  // The pieces `pieces` (indices at the piece level, each below base.face_count(piece level))
  // refined alone, in that order, on the cores at once: one part's share of a split build.
  // Throws as the constructor, and for a piece out of range or given twice. `progress` as the
  // constructor's.
  static std::vector<RefinedPiece> refine_pieces(
      const GeodesicForest& base, std::span<const double> base_values, const SphereFunction& source,
      const SourceSamples& samples, const SourceRefinementOptions& options,
      std::span<const uint32_t> pieces, const std::function<void(double)>& progress = {});
  // Part `part` of `parts` of a split build (1 <= part <= parts <= piece_count): the pieces of
  // share_by_weight over the pieces' samples (plus one each, so the empty ones spread too),
  // refined as refine_pieces does. Throws as it does, and for a part out of range.
  static std::vector<RefinedPiece> refine_part(
      const GeodesicForest& base, std::span<const double> base_values, const SphereFunction& source,
      const SourceSamples& samples, const SourceRefinementOptions& options, uint32_t part,
      uint32_t parts, const std::function<void(double)>& progress = {});
  // The number of pieces: the faces of the piece level for a base of level `base_level`.
  static uint32_t piece_count(const BaseShape& shape, int base_level,
                              const SourceRefinementOptions& options);

  int base_level() const { return base_->level(); }
  // The deepest level present: L when nothing was refined.
  int level() const;
  // The refined part: every subdivided face of level >= L, with its ancestors.
  const SparseForest& forest() const { return *forest_; }
  // The value of vertex v of forest() (a base vertex's from base_values) and, for a vertex below
  // L, its gamma as an integer multiple of the quantum (0 for the others). REQUIRES: v <
  // forest().vertex_count().
  double value(uint32_t v) const { return value_[v]; }
  int64_t gamma(uint32_t v) const { return gamma_[v]; }
  // Whether face id (of any level) is subdivided in the refined forest: every face below L is.
  bool subdivided(TriangleId id) const;
  // The surface drawn at full resolution at the unit vector q (see above); nullopt outside the
  // shape. REQUIRES: |q| = 1.
  std::optional<double> drawn_at(const Vec3& q) const;
  // source_bound.h's flat(F) for face t of forest() of level >= L drawn as a leaf, fanned through
  // any of the forest's vertices on its edges: the largest |P_t(s) - S(s)| over the samples inside
  // t, plus the largest |value(c) - P_t(c)| over the forest's vertices c strictly inside t's edges,
  // plus (3/8) theta^2 (the corners' range) for the pieces' own gnomonic weights. 0 above L.
  // REQUIRES: t < forest().triangle_count().
  double flat_bound(uint32_t t) const { return flat_[t]; }
  // flat_bound(t) for t drawn as a leaf of a client's mesh, fanned through the vertices that its
  // finer neighbours put on its edges alone (leaf_fan.h): a vertex c strictly inside t's edges
  // counts when the face outside t of the two whose shared edge c halves is subdivided (a client
  // holding no deep patch of t draws no other). At most flat_bound(t), and equal to it for a face
  // not subdivided. REQUIRES: as flat_bound.
  double leaf_bound(uint32_t t) const { return leaf_[t]; }
  // Whether a finer neighbour puts a vertex on t's edges (one that leaf_bound counts), so that a
  // client may draw t fanned. REQUIRES: as flat_bound.
  bool has_hanging_vertex(uint32_t t) const { return hanging_[t] != 0; }
  // What the vertices below L add to the base's faces drawn as leaves (source_bound.h's
  // add_deep_terms): per level of `levels`, per face F of that level in quadtree order, the largest
  // |value(c) - P_F(c)| over the vertices c below L strictly inside F's edges that a finer
  // neighbour puts there (as leaf_bound: the face outside F whose edge c halves is subdivided), P_F
  // the gnomonic interpolation of base_values at F's corners; 0 where there are none. Only a vertex
  // on the boundary of its level-L ancestor can be on a coarser face's edge: each is found from its
  // origin (the edge it halves), walking up the faces on either side whose edge still holds it,
  // never by position. Rounded up to float. REQUIRES: levels each in 0..L.
  std::vector<std::vector<float>> edge_errors(std::span<const int> levels) const;

  const SourceRefinementStats& stats() const { return stats_; }

 private:
  struct Pass;
  struct Located;
  // An empty refinement of `base` (roots only), for a piece or the join.
  SourceRefinement(const GeodesicForest& base, std::span<const double> base_values,
                   const SourceRefinementOptions& options);
  static std::vector<RefinedPiece> refine_located(
      const GeodesicForest& base, std::span<const double> base_values, const SphereFunction& source,
      const SourceSamples& samples, const SourceRefinementOptions& options, const Located& located,
      std::span<const uint32_t> pieces, const std::function<void(double)>& progress);
  RefinedPiece refine_piece(const SphereFunction& source, const SourceSamples& samples,
                            const Located& located, uint32_t piece);
  void join(const SphereFunction& source, const SourceSamples& samples, const Located& located,
            std::span<const RefinedPiece> pieces, const std::function<void(double)>& progress);
  void finish(const SourceSamples& samples, const Located& located, const Pass& last);
  void subdivide(std::span<const TriangleId> ask, const std::function<void(TriangleId)>& mark);
  void assign_values(const SphereFunction& source);
  double predicted_from_sites(IdEdge o) const;
  void measure_sample(const SourceSample& s, double weight, uint32_t face, Pass& p) const;
  Pass measure(const SourceSamples& samples, const std::vector<std::vector<uint32_t>>& faces,
               const std::vector<uint8_t>* dirty) const;
  void measure_flat(const SourceSamples& samples, const std::vector<std::vector<uint32_t>>& faces);
  double drawn_in(const Vec3& q, uint32_t base_face) const;
  uint32_t leaf_below(uint32_t t, const Vec3& q) const;
  uint32_t leaf_child(uint32_t t, const Vec3& q) const;
  double fanned_at(const Vec3& q, uint32_t leaf) const;

  const GeodesicForest* base_;
  std::span<const double> base_values_;
  SourceRefinementOptions options_;
  std::unique_ptr<SparseForest> forest_;
  std::vector<double> value_;
  std::vector<int64_t> gamma_;
  std::vector<float> flat_, leaf_;  // per triangle of forest_
  std::vector<uint8_t> hanging_;    // per triangle of forest_
  SourceRefinementStats stats_;
};

}  // namespace spherelet
