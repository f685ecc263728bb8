#pragma once

// The deep-refinement oracle of section 4.3: "quadtrees are built depth first exploring the
// expansion to some (possibly very deep) finest level. On the way out of the recursion a local
// AnalysisI is performed and any subtrees whose wavelet coefficients are all below a user supplied
// threshold are deallocated. Once the sparse tree is built the restriction criterion is enforced
// and the (possibly lifted) analysis is run level wise."
//
// - The local AnalysisI is the prediction alone (no primal lifting): for the vertex bases
//   gamma_{j,m} = f(m) - sum_k s~_{j,k,m} f(k), exact for the interpolating bases because their
//   lambda_j are f at every level; for the face bases the Bio-Haar gammas of the subtree's
//   averages. Section 5's threshold |gamma| sqrt(supp psi) < eps (max f - min f) decides.
// - A vertex's gamma belongs to the subtree of the face that owns its edge (the lower-numbered
//   one, as in the dense forest), so a subtree is pruned when every gamma it owns is small and
//   every gamma above the threshold keeps the faces it needs.
// - Time is exponential in the level (every triangle is visited), memory proportional to the
//   output: the search holds the triangles it keeps plus the current path, never the visited ones.
// - Afterwards: a SparseForest with the basis' restriction (section 4.1), f sampled at its
//   vertices (face bases: averages of the finest level's face rule over its leaves), the sparse
//   analysis, and section 5's thresholding of the final coefficients. The vertex bases use
//   SparseQuadrature's local integrals (memory stays proportional to the output); the face bases
//   the finest level's, so that their filters are the dense forest's.
// For the unlifted bases the kept coefficients are exactly the dense forest's thresholded ones.
// The lifted bases need more: on the pruned tree alone (the paper's procedure) a leaf's lambda is
// a point sample where the dense analysis has the lifted one, which the finer gammas' primal
// lifting turns into a local average (section 3.5), and the search's unlifted gammas miss lifted
// ones near steep features. Measured on a test function at level 6, that costs 1.1-2.7 times the
// dense relative l1 error at the same coefficient count. So for the lifted bases the analysis also
// samples f `lifting_depth` levels below every leaf (not beyond the deep level) and thresholds
// everything it gets there: with 2 levels the errors come within about 5 % of the dense ones, for
// 4^2 times the leaves in memory, still independent of the deep level.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/basis.h"
#include "spherelet/core/error_metrics.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/sparse_transform.h"
#include "spherelet/core/threshold.h"

namespace spherelet {

struct DeepRefinementOptions {
  ShapeKind shape = ShapeKind::kTetrahedron;
  Basis basis = Basis::kLiftedButterfly;
  int level = 10;         // the finest level explored, 0..29
  double threshold = 0;   // eps of section 5, >= 0
  double range = 1;       // max f - min f, which scales eps (section 5); > 0
  int lifting_depth = 2;  // lifted bases: levels sampled below the leaves, 0..29 (0: the paper)
};

struct DeepRefinementStats {
  uint64_t visited = 0;          // triangles the search explored (its time): all of them
  size_t peak_held = 0;          // the most triangles the search held at once (its memory)
  size_t kept = 0;               // triangles the search kept subdivided
  size_t restriction_added = 0;  // triangles subdivided afterwards by the restriction
  size_t lifting_added = 0;      // and below the leaves for lifting_depth
  size_t peak_bytes = 0;         // bytes of the search's list, forest, filters and coefficients
};

struct DeepRefinement {
  std::unique_ptr<SparseForest> forest;  // the kept tree, restricted, with lifting_depth below
  std::unique_ptr<SparseTransform> transform;
  FlatVector<double> coefficients;  // analysed and thresholded, SparseTransform's layout
  ThresholdCount count;             // section 5's count of the kept coefficients
  DeepRefinementStats stats;
};

// Throws std::invalid_argument for options out of range. f must be finite on the shape.
DeepRefinement deep_refinement(const DeepRefinementOptions& options, const SphereFunction& f);

// max f - min f over the vertices of `level`, depth first in O(level) memory (4^level time).
// REQUIRES (throws std::invalid_argument): 0 <= level <= 29.
double sampled_range(ShapeKind shape, int level, const SphereFunction& f);

// Figure 11 (middle) and the figures of section 5.1 ("a threshold of 2^-9 during oracle driven
// refinement to level 10 resulted in 4 616 coefficients and consumed a total of 27MB").
struct DeepRefinementPoint {
  double threshold = 0;
  size_t coefficients = 0;  // kept, as ThresholdCount::kept
  ErrorNorms error;         // against f at the vertices (faces) of error_level; 0 if unmeasured
  DeepRefinementStats stats;
  double seconds = 0;  // wall time of the oracle alone
};

// One deep refinement per threshold (options.threshold is ignored; they run side by side, one per
// core, so f is called from several threads at once), then, when error_level >= 0,
// the errors of each expansion against f sampled on a dense forest of error_level (the forest
// costs 4^error_level and is built only after every oracle has run, so the memory figures are
// the oracle's). REQUIRES (throws std::invalid_argument): valid options, error_level < 0 or
// options.level <= error_level <= GeodesicForest::kMaxLevel.
std::vector<DeepRefinementPoint> deep_refinement_curve(const DeepRefinementOptions& options,
                                                       const SphereFunction& f,
                                                       std::span<const double> thresholds,
                                                       int error_level);

}  // namespace spherelet
