#include "spherelet/core/wavelet_transform.h"

#include <cassert>

#include "spherelet/core/face_transform.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {

size_t WaveletTransform::coefficient_count(int j) const {
  return is_face_basis(basis_) ? forest_->face_count(j) : forest_->vertex_count(j);
}

// Section 3.2: analysis runs from the leaf level to the root, synthesis back down.
void WaveletTransform::analyse(std::span<double> c, int fine, int coarse) const {
  assert(0 <= coarse && coarse <= fine && fine <= forest_->level());
  assert(c.size() >= coefficient_count(fine));
  for (int j = fine - 1; j >= coarse; --j) analyse_level(c, j);
}

void WaveletTransform::synthesise(std::span<double> c, int coarse, int fine) const {
  assert(0 <= coarse && coarse <= fine && fine <= forest_->level());
  assert(c.size() >= coefficient_count(fine));
  for (int j = coarse; j < fine; ++j) synthesise_level(c, j);
}

std::unique_ptr<WaveletTransform> make_transform(const GeodesicForest& forest, Basis basis) {
  if (is_face_basis(basis)) return std::make_unique<FaceTransform>(forest, basis);
  return std::make_unique<VertexTransform>(forest, basis);
}

}  // namespace spherelet
