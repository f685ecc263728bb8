#pragma once

// WaveletTransform: the fast lifted wavelet transform of section 3.2 on a dense GeodesicForest,
// level by level, in place on one flat array of coefficients.
//
// Coefficient layout (both families keep the coarse part as a prefix, so that a level-k
// approximation of a level-L array is simply its first coefficient_count(k) entries):
// - Vertex bases: entry k < vertex_count(0) is lambda_{0,k}; entry m in
//   [vertex_count(j), vertex_count(j+1)) is gamma_{j,m}, the wavelet coefficient of the vertex
//   new at level j+1. Before analysis, and after synthesis to level L, entry k is lambda_{L,k}.
// - Face bases: the first face_count(0) entries are lambda_0 per root; then, for each level j,
//   3 * face_count(j) entries gamma_j, three per level-j face f at offset face_count(j) + 3f +
//   (m-1) for its children m = 1, 2, 3 (section 3.6 stores them "with the children T1, T2, T3").
//   Before analysis entry f is lambda_{L,f}, the average of the function over face f.
//
// Filter weights are computed once when the transform is made (the paper re-solved its 4x4
// systems in every transform, section 4.4) and kept.

#include <memory>
#include <span>

#include "spherelet/core/basis.h"
#include "spherelet/core/geodesic_forest.h"

namespace spherelet {

// A transform holds only its filters: analyse and synthesise are const and may run on several
// threads at once, each on its own array. Not copyable (the filters point into themselves).
class WaveletTransform {
 public:
  virtual ~WaveletTransform() = default;
  WaveletTransform(const WaveletTransform&) = delete;
  WaveletTransform& operator=(const WaveletTransform&) = delete;

  Basis basis() const { return basis_; }
  // The rule for the lifted vertex bases' integrals (section 3.5); kFinest for the others.
  LiftingIntegrals lifting_integrals() const { return lifting_; }
  const GeodesicForest& forest() const { return *forest_; }
  // The number of scaling coefficients at level j: vertex_count(j) or face_count(j).
  size_t coefficient_count(int j) const;

  // Fine to coarse: on entry c[0, count(fine)) holds lambda_fine; on exit lambda_coarse followed
  // by the gammas of levels coarse..fine-1. Levels out of range or a short array throw
  // std::invalid_argument (the array may come from outside, e.g. a WebAssembly caller).
  void analyse(std::span<double> c, int fine, int coarse = 0) const;
  // The inverse: coarse to fine.
  void synthesise(std::span<double> c, int coarse, int fine) const;

 protected:
  WaveletTransform(const GeodesicForest& forest, Basis basis, LiftingIntegrals lifting)
      : forest_(&forest), basis_(basis), lifting_(lifting) {}

  // One level: lambda_{j+1} -> (lambda_j, gamma_j), and back (AnalysisI/II, SynthesisI/II).
  // `scratch` holds scratch_size(j + 1) doubles for this call alone.
  virtual void analyse_level(std::span<double> c, int j, std::span<double> scratch) const = 0;
  virtual void synthesise_level(std::span<double> c, int j, std::span<double> scratch) const = 0;
  virtual size_t scratch_size(int fine) const = 0;

 private:
  const GeodesicForest* forest_;
  Basis basis_;
  LiftingIntegrals lifting_;
};

// The transform of `basis` on `forest`; the forest must outlive it. `lifting` matters for the
// lifted vertex bases only (the face bases' filters rest on exact areas and are the same).
std::unique_ptr<WaveletTransform> make_transform(
    const GeodesicForest& forest, Basis basis,
    LiftingIntegrals lifting = LiftingIntegrals::kFinest);

}  // namespace spherelet
