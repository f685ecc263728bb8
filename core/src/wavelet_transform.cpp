#include "spherelet/core/wavelet_transform.h"

#include <stdexcept>
#include <string>

#include "spherelet/core/face_transform.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {

size_t WaveletTransform::coefficient_count(int j) const {
  return is_face_basis(basis_) ? forest_->face_count(j) : forest_->vertex_count(j);
}

namespace {

void check_range(const WaveletTransform& t, std::span<const double> c, int coarse, int fine) {
  if (coarse < 0 || coarse > fine || fine > t.forest().level()) {
    throw std::invalid_argument("transform levels " + std::to_string(coarse) + ".." +
                                std::to_string(fine) + " outside the forest's 0.." +
                                std::to_string(t.forest().level()));
  }
  if (c.size() < t.coefficient_count(fine)) {
    throw std::invalid_argument("coefficient array of " + std::to_string(c.size()) +
                                " entries, level " + std::to_string(fine) + " needs " +
                                std::to_string(t.coefficient_count(fine)));
  }
}

}  // namespace

// Section 3.2: analysis runs from the leaf level to the root, synthesis back down. The scratch
// array is per call, so one transform can serve several threads.
void WaveletTransform::analyse(std::span<double> c, int fine, int coarse) const {
  check_range(*this, c, coarse, fine);
  FlatVector<double> scratch(scratch_size(fine));
  for (int j = fine - 1; j >= coarse; --j) analyse_level(c, j, scratch);
}

void WaveletTransform::synthesise(std::span<double> c, int coarse, int fine) const {
  check_range(*this, c, coarse, fine);
  FlatVector<double> scratch(scratch_size(fine));
  for (int j = coarse; j < fine; ++j) synthesise_level(c, j, scratch);
}

std::unique_ptr<WaveletTransform> make_transform(const GeodesicForest& forest, Basis basis,
                                                 LiftingIntegrals lifting) {
  if (is_face_basis(basis)) return std::make_unique<FaceTransform>(forest, basis);
  return std::make_unique<VertexTransform>(forest, basis, lifting);
}

}  // namespace spherelet
