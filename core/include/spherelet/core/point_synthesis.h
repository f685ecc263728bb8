#pragma once

// Point synthesis: the value of a wavelet expansion at one point, straight from its coefficients,
// in O(level) time and memory, without synthesising the forest. The answer is the one that
// point_evaluation.h gives on the array that WaveletTransform::synthesise makes to the forest's
// finest level L (gnomonic barycentric interpolation for vertex bases, constant per finest
// triangle for face bases), optionally with every gamma new at levels > cut treated as zero: the
// level-of-detail answer a server gives for a requested accuracy.
//
// Synthesis (section 3.2) is local: a scaling coefficient lambda_{j+1,k} depends only on a few
// coefficients of level j near k. Walking from the point's finest triangle up to the roots
// collects, per level, the (vertex or face, level) pairs the answer depends on; this set stays
// of bounded size because stencils have bounded radius, so the cost is O(level). Walking back
// down computes exactly those lambdas:
// - Vertex bases (sections 3.4, 3.5): an old vertex v keeps lambda_{j,v} minus the primal lifting
//   terms s_{j,v,m} gamma_{j,m} of the new vertices m on its edges (SynthesisI); a new vertex m
//   gets gamma_{j,m} plus its prediction sum_k s~_{j,k,m} lambda_{j+1,k} (SynthesisII). The new
//   vertices on v's edges are found by walking the faces around v with GeodesicForest::across:
//   no table beyond the forest's and the transform's own.
// - Face bases (section 3.6): the path of triangles from the root down, plus, for lifted
//   Bio-Haar, the aunts that lift each parent's gammas. Child areas come from the forest's
//   positions (exact spherical areas), so no table is added here either.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "spherelet/core/sphere.h"
#include "spherelet/core/vec3.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {

// Where point synthesis reads coefficients. The dense prefix layout is one source; a sparse
// forest answers the same questions from its own storage (an absent coefficient is zero).
// Implementations must be safe to call from several threads at once.
class CoefficientSource {
 public:
  virtual ~CoefficientSource() = default;
  // lambda_{0,k}: base vertex k (vertex bases) or root k (face bases).
  virtual double base_lambda(uint32_t k) const = 0;
  // Vertex bases: gamma of vertex m, new at the level j+1 with vertex_count(j) <= m <
  // vertex_count(j+1).
  virtual double vertex_gamma(uint32_t m) const = 0;
  // Face bases: gamma_{j,1..3} of face f of level j, for its children 1, 2, 3.
  virtual std::array<double, 3> face_gammas(int j, uint32_t f) const = 0;
};

// The prefix layout of wavelet_transform.h, read in place (nothing is copied; `c` must outlive
// it). Throws std::invalid_argument when `c` is shorter than the forest's finest level needs.
class DenseCoefficients final : public CoefficientSource {
 public:
  DenseCoefficients(const WaveletTransform& transform, std::span<const double> c);

  double base_lambda(uint32_t k) const override { return c_[k]; }
  double vertex_gamma(uint32_t m) const override { return c_[m]; }
  std::array<double, 3> face_gammas(int j, uint32_t f) const override;

 private:
  const GeodesicForest* forest_;
  std::span<const double> c_;
};

// What one query did, for benchmarks and the O(level) claim.
struct PointSynthesisCount {
  size_t lambdas = 0;       // (vertex or face, level) values computed
  size_t coefficients = 0;  // coefficient reads from the source
};

// The value at p of the expansion with coefficients `c`, synthesised to the forest's finest level
// with the gammas new at levels > cut_level taken as zero (cut_level = the forest's level keeps
// every gamma). nullopt outside the shape (the hemisphere's south) or for a non-finite (or zero)
// point. Throws std::invalid_argument for cut_level outside 0..forest level. Thread-safe: all
// scratch is per call. When `count` is given, the work done is added to it.
std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    LatLon p, int cut_level, PointSynthesisCount* count = nullptr);
std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    const Vec3& p, int cut_level,
                                    PointSynthesisCount* count = nullptr);

// Every gamma kept: cut_level = the forest's level.
std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    LatLon p);

}  // namespace spherelet
