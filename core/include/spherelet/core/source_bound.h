#pragma once

// Bounds against the source (docs/design.md, "The error bound"; docs/http.md, "Why the bound
// holds"): how far the surface a client draws can be from the source raster, at the raster's own
// samples and at the forest's finest vertices.
//
// A client draws flat triangles: in a leaf F of its mesh (a triangle of a patch level whose
// coarser band it holds, docs/http.md), the gnomonic interpolation (point_evaluation.h) of its
// synthesised values at F's corners, fanned through the hanging vertices that finer neighbours
// put on F's edges. At a source sample s in F,
//   drawn(s) - S(s) = [drawn(s) - drawn_full(s)] + [drawn_full(s) - S(s)],
// where drawn_full is the same pieces with the full-resolution values at their corners. The
// first term is a convex combination of the pieces' corners' errors against the full
// representation (F's corners and the hanging vertices on its edges), bounded by the vertex stop
// bound at those vertices (error_bound.h, patch_drawn_bounds). The second is measured here, per
// face:
//   flat(F) = max over samples s in F of |P_F(s) - S(s)|              (P_F: F drawn flat)
//           + max over finest vertices c on F's edges of |full(c) - P_F(c)|  (any fan)
//           + (3/8) theta_F^2 (max - min of full at F's corners)       (the pieces' own gnomonic
//             weights against F's: second order in F's edge angle theta_F, docs/http.md),
// and, since a client holding some of F's finer patches draws F's descendants instead, the
// bound of F takes the largest flat() of F and of its descendants at the finer levels. At a
// synthesised vertex v the second term is |full(v) - source(v)|: vertex(F) is its largest value
// over F's finest vertices. The stop bound against the source of F is then
//   vertex stop bound(F) + max(flat(F), vertex(F)),
// and at the finest level, where a client holds everything, max(flat, vertex).
// A forest refined below L (source_refinement.h) adds the deep vertices that refined neighbours
// put on F's edges to the fans' term (the larger of theirs and the finest vertices', not the sum),
// and at L each face's bound drawn from its deep side; add_deep_terms folds them in before the stop
// bounds are cut, so that the base's bounds hold whatever deep patches a client holds.

#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/parallel.h"
#include "spherelet/core/sphere.h"

namespace spherelet {

// One sample of the source raster: where it is and its value.
struct SourceSample {
  LatLon at;
  double value = 0;
};

// The source's samples, in rows (a raster's rows; any partition into rows will do). row() must be
// safe to call from several threads at once; `weight` is the area a sample of the row stands for
// (cos latitude on a longitude/latitude grid), for the error summary's rms and relative l1.
class SourceSamples {
 public:
  virtual ~SourceSamples() = default;
  virtual size_t row_count() const = 0;
  virtual void row(size_t r, std::vector<SourceSample>& out, double& weight) const = 0;
};

// Calls visit(r, row, weight) for every row r of the samples, the rows split over the cores
// (parallel.h; one row buffer per worker), so visit must allow being called from several threads.
template <typename Visit>
void for_each_row(const SourceSamples& samples, const Visit& visit) {
  parallel_for(
      samples.row_count(),
      [&](size_t begin, size_t end) {
        std::vector<SourceSample> row;
        for (size_t r = begin; r < end; ++r) {
          double weight = 0;
          samples.row(r, row, weight);
          visit(r, std::span<const SourceSample>(row), weight);
        }
      },
      1);
}

// The full-resolution representation against its source. Per level of `levels` (ascending, the
// last one L), per face of that level in quadtree order: flat() with the finer levels' maxima
// folded in, and vertex() (see above), each rounded up to float. The summary is at the samples,
// of the representation drawn flat at level L.
struct SourceErrors {
  std::vector<int> levels;
  std::vector<std::vector<float>> flat, vertex;
  // At each level below L, before the finer levels' maxima are folded in: flat() itself, and its
  // terms, the finest vertices' edge term and the samples' and the pieces' together, each rounded
  // up, kept apart so that add_deep_terms takes the larger of two edge terms rather than their sum.
  std::vector<std::vector<float>> own, own_edge, own_rest;
  double max = 0, rms = 0, relative_l1 = 0;  // at the samples; relative l1 area-weighted
  size_t samples = 0;                        // samples inside the shape
  // max over the faces of level L of max(flat, vertex): the forest's tolerance T.
  double tolerance = 0;
};

// `full`: the representation at the finest vertices; `source`: the source at the same vertices
// (what the build sampled: the raster's bilinear surface). With no samples (nullptr) the source
// is known at the vertices alone, and flat() holds only its edge and geometry terms.
// REQUIRES: full.size() and source.size() >= the finest vertex count; levels ascending, each in
// 0..L, the last L. Samples outside the shape (the hemisphere's south) are skipped.
SourceErrors source_errors(const GeodesicForest& forest, std::span<const double> full,
                           std::span<const double> source, const SourceSamples* samples,
                           std::span<const int> levels);

// A forest refined below L (source_refinement.h) has deep vertices on the edges of its base faces,
// which a client fans a leaf through once it holds the deep patches of the faces beyond, and draws
// a face of level L from its deep patches instead of flat. `edge`: per level of errors.levels below
// L, per face, the largest |value(c) - P_F(c)| over the deep vertices c strictly inside F's edges
// that finer neighbours put there (SourceRefinement::edge_errors; 0 where there are none): F's own
// edge term becomes the larger of it and the finest vertices' (any fan through some of either).
// `below`: the faces of level L a client may draw otherwise than flat (their quadtree index), each
// with its bound so drawn, fanned or from its deep patches: the face's flat() becomes at least
// that. The coarser levels' maxima are then folded again. `tolerance` stays the base's: a client
// that holds no deep patch draws no deep vertex. A face with no deep vertex on its edges, none in
// `below` and none of either below it keeps its bits. REQUIRES: errors from source_errors;
// edge.size() + 1 == errors.levels.size(), each vector one entry a face; below's faces < the face
// count of level L.
void add_deep_terms(SourceErrors& errors, std::span<const std::vector<float>> edge,
                    std::span<const std::pair<uint64_t, float>> below);

}  // namespace spherelet
