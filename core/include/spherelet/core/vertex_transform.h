#pragma once

// The vertex bases (sections 3.3-3.5): a prediction step (dual lifting of the Lazy wavelet, with
// the Linear, Quadratic or Butterfly stencil) and, for the lifted bases, an update step (primal
// lifting) that gives every wavelet a vanishing integral:
//
//   AnalysisI(j):   gamma_{j,m}   = lambda_{j+1,m} - sum_k s~_{j,k,m} lambda_{j,k}
//   AnalysisII(j):  lambda_{j,v1} += s_{j,v1,m} gamma_{j,m},  lambda_{j,v2} += s_{j,v2,m} gamma
//   SynthesisI/II:  the same steps undone in reverse order,
//
// with s_{j,k,m} = I_{j+1,m} / (2 I_{j,k}) and I_{j,k} the integral of phi_{j,k} (section 3.5),
// taken by the paper's rule (LiftingIntegrals::kFinest), the local one (kLocal, basis.h) or the
// refined local one (kLocalRefined, lifting_integrals.h).

#include <array>
#include <cstdint>
#include <vector>

#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {

// The effective prediction stencil of the vertices new at one level: up to eight sites with
// their weights s~, after the hemisphere's boundary rules (section 4.2) have replaced missing
// sites. Site order: v1, v2, f1, f2, e1, e2, e3, e4 (Figure 5).
struct PredictionStencil {
  Predictor kind = Predictor::kLazy;
  uint32_t first_vertex = 0;
  size_t count = 0;
  int sites = 0;                             // 0 (Lazy), 2 (Linear), 4 (Quadratic), 8 (Butterfly)
  std::array<const uint32_t*, 8> site{};     // site[k][i]: the k-th site of vertex first_vertex + i
  std::array<double, 8> fixed_weight{};      // Linear and Butterfly
  std::array<FlatVector<double>, 4> weight;  // Quadratic: per-vertex weights of v1, v2, f1, f2
  std::array<FlatVector<uint32_t>, 8> substituted;  // own copies of sites changed at a boundary

  double weight_of(int k, size_t i) const {
    return kind == Predictor::kQuadratic ? weight[k][i] : fixed_weight[k];
  }
};

// How Butterfly's prediction reads its eight sites. kPacked copies them into one 32-byte row per
// new vertex, one stream instead of eight (1.1-1.2x faster, docs/benchmarks.md), for transforms
// run many times; it costs 32 bytes per vertex (335 MB at icosahedron level 10). kShared reads
// the forest's own arrays, for a transform run once, as spherelet build's, where the memory
// counts for more (it keeps the build under 2 GB). Both give the same gammas to the bit.
enum class StencilLayout { kPacked, kShared };

class VertexTransform final : public WaveletTransform {
 public:
  // REQUIRES: is_vertex_basis(basis).
  VertexTransform(const GeodesicForest& forest, Basis basis,
                  LiftingIntegrals lifting = LiftingIntegrals::kFinest,
                  StencilLayout layout = StencilLayout::kPacked);

  // The stencil predicting the vertices new at level j+1.
  const PredictionStencil& prediction(int j) const { return prediction_[j]; }
  // prediction(j) for every j < forest().level().
  std::span<const PredictionStencil> predictions() const { return prediction_; }
  // The primal lifting weights s_{j,v1,m} and s_{j,v2,m} of the vertices new at level j+1, in
  // stencil order; empty for the unlifted bases.
  std::span<const double> lift_v1(int j) const {
    return lift_v1_.empty() ? std::span<const double>() : std::span<const double>(lift_v1_[j]);
  }
  std::span<const double> lift_v2(int j) const {
    return lift_v2_.empty() ? std::span<const double>() : std::span<const double>(lift_v2_[j]);
  }

 protected:
  void analyse_level(std::span<double> c, int j, std::span<double> scratch) const override;
  void synthesise_level(std::span<double> c, int j, std::span<double> scratch) const override;
  size_t scratch_size(int) const override { return 0; }

 private:
  void build_prediction(int j, StencilLayout layout);
  void build_lifting_finest();
  void build_lifting_local();
  void build_lifting_refined();
  void predict(std::span<double> c, int j, double sign) const;
  void update(std::span<double> c, int j, double sign) const;

  std::vector<PredictionStencil> prediction_;
  // Primal lifting weights s_{j,v1,m}, s_{j,v2,m} per new vertex of level j+1.
  std::vector<FlatVector<double>> lift_v1_, lift_v2_;
  // Butterfly's kernel layout (StencilLayout::kPacked): the eight sites of each new vertex in one
  // row (32 bytes), one stream instead of eight; empty with kShared.
  std::vector<FlatVector<std::array<uint32_t, 8>>> butterfly_rows_;
};

}  // namespace spherelet
