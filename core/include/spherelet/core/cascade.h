#pragma once

// The cascade algorithm (section 3.7): a single scaling function or wavelet, synthesised from one
// unit coefficient down to a finer level, for pictures and for tests of the bases' properties.

#include <cstdint>
#include <vector>

#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {

// phi_{j,k} sampled as lambda_{level,.}: vertex values or face averages.
// REQUIRES: j <= level <= forest level, k < coefficient_count(j).
FlatVector<double> cascade_scaling_function(const WaveletTransform& t, int j, size_t k, int level);

// psi_{j,m} as lambda_{level,.}. For vertex bases m is the vertex new at level j+1
// (vertex_count(j) <= m < vertex_count(j+1)); for face bases m = 3 f + (child - 1) for face f of
// level j and child 1..3. REQUIRES: j < level <= forest level.
FlatVector<double> cascade_wavelet(const WaveletTransform& t, int j, size_t m, int level);

class VertexTransform;

// I_{l,k}, the integral of phi_{l,k} by the one-point rule of `level` (vertex_areas), for every
// level l <= `level` (entry l, by vertex number): the refinement relation's coarsening (section
// 3.5; the paper's rule from that level), the adjoint of synthesis, so I_{l,k} is the integral at
// `level` of phi_{l,k} cascaded there, and a vertex wavelet's is I_{j+1,m} - s_{j,v1,m} I_{j,v1}
// - s_{j,v2,m} I_{j,v2} for any lifting weights. REQUIRES: a vertex basis, level <= forest level.
std::vector<FlatVector<double>> scaling_integrals(const VertexTransform& t, int level);

// The integral of a vertex wavelet psi_{j,m} (section 3.5's vanishing moment) and of |psi_{j,m}|,
// measured on a finer level than its filters rest on: psi synthesised (gamma_{j,m} = 1, all else
// 0, with the transform's own stencils and lifting weights) over its support alone, at the
// vertices of `level`, then integrated over the level's faces as the flat-triangle integral of
// the values interpolated linearly on each face, times the face's spherical area (for psi this
// is the one-point rule of vertex_areas; for |psi| it is no more than that rule's). Time
// proportional to the support at `level`; for tests and benchmarks of the lifting rules.
class WaveletIntegrals {
 public:
  struct Integrals {
    double integral = 0;  // of psi
    double mass = 0;      // of |psi|
  };
  // REQUIRES: a vertex basis. The transform (and its forest) must outlive this. The lifting
  // weights are `weights`' when given (the same basis on a forest of any level: the paper's rule
  // on a coarser forest, measured on t's finer one), else t's.
  explicit WaveletIntegrals(const VertexTransform& t, const VertexTransform* weights = nullptr);
  // REQUIRES: j < level <= forest level, j < the weights' forest level, vertex_count(j) <= m <
  // vertex_count(j + 1).
  Integrals of(int j, size_t m, int level);
  // The values of psi_{j,m} at `level` the last call of() made (zero off its support), for tests.
  const FlatVector<double>& values() const { return value_; }

 private:
  void set(uint32_t v, double x);
  void stencils_at(int j);
  void faces_at(int level);

  const VertexTransform& t_;
  const VertexTransform& weights_;
  // Per level j, made when first needed: for vertex k of level j, the slots (i << 3 | k) of the
  // level's new vertices i whose stencil reads k, in entries [start[j][k], start[j][k + 1]).
  std::vector<std::vector<uint32_t>> start_, entry_;
  FlatVector<double> value_;
  std::vector<uint8_t> on_;
  std::vector<uint32_t> touched_;
  int face_level_ = -1;
  std::vector<uint32_t> face_start_, face_;  // the level's faces around each vertex
  FlatVector<double> area_;
};

}  // namespace spherelet
