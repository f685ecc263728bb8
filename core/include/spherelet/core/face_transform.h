#pragma once

// The face bases (section 3.6). Scaling functions are the indicators of the spherical triangles,
// the duals their normalised indicators, so lambda_{j,k} is the average over T_{j,k}.
//
// Bio-Haar, for a parent T_* with children T_0..T_3 (areas a_0..a_3, a = sum a_i):
//   lambda_*       = sum_i a_i lambda_{j+1,i} / a
//   gamma_{j,m}    = (lambda_{j+1,m} - lambda_*) / 2                       m = 1, 2, 3
// from psi~_{j,m} = (phi~_{j+1,m} - phi~_*) / 2; synthesis inverts it exactly.
//
// Lifted Bio-Haar adds the dual lifting with the parent and its three neighbours ("aunts")
// K_m = {*, 4, 5, 6}:  gamma_{j,m} -= sum_{k in K_m} s~_{j,k,m} lambda_{j,k}, with the s~ that
// kill 1, x^2, y^2, z^2 (minimum-norm solution of the singular 4 x 4 system, moment_system.h).
// On the hemisphere a missing aunt is replaced by a further neighbour (section 4.2).

#include <array>
#include <vector>

#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {

class FaceTransform final : public WaveletTransform {
 public:
  // REQUIRES: is_face_basis(basis).
  FaceTransform(const GeodesicForest& forest, Basis basis);

  // The faces of level j whose lambdas lift the gammas of face f: f itself and its aunts.
  std::array<uint32_t, 4> lifting_sites(int j, uint32_t f) const;
  // s~_{j,k,m} for face f of level j and its aunts k = 1..3 (lifting_sites order): entry
  // 3 (m - 1) + (k - 1). The parent's own weight is minus their sum, since the weights of each
  // wavelet sum to zero (the constant row); storing it would only add traffic, and
  // sum_k s~_k (lambda_k - lambda_*) kills constants exactly.
  std::span<const double, 9> lifting_weights(int j, uint32_t f) const;

 protected:
  void analyse_level(std::span<double> c, int j, std::span<double> scratch) const override;
  void synthesise_level(std::span<double> c, int j, std::span<double> scratch) const override;
  // The lambdas of the coarser level wait here during a level step.
  size_t scratch_size(int fine) const override {
    return fine > 0 ? forest().face_count(fine - 1) : 0;
  }

 private:
  void build_lifting();
  void lift(std::span<double> c, int j, double sign) const;

  std::vector<FlatVector<double>> area_;  // spherical areas per level, 0..L
  // Per face of level j < L: its three aunts (after boundary substitution) and 9 weights.
  std::vector<FlatVector<std::array<uint32_t, 3>>> aunts_;
  std::vector<FlatVector<std::array<double, 9>>> lift_;
};

}  // namespace spherelet
