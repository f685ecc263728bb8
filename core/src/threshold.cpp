#include "spherelet/core/threshold.h"

#include <cassert>
#include <cmath>

#include "spherelet/core/quadrature.h"

namespace spherelet {
namespace {

// Vertex wavelets of level j: the two level-j faces on either side of the vertex's edge.
void vertex_supports(const GeodesicForest& forest, int j, std::span<const double> area,
                     double* out) {
  const VertexStencils& s = forest.stencils(j);
  for (size_t i = 0; i < s.size(); ++i) {
    const uint32_t a = s.origin[i] >> 2;
    const FaceEdge b = forest.across(j, a, static_cast<int>(s.origin[i] & 3));
    out[i] = std::sqrt(area[a] + (b.valid() ? area[b.face] : 0.0));
  }
}

// Face wavelets of level j: their parent face, three wavelets each.
void face_supports(size_t faces, std::span<const double> area, double* out) {
  for (size_t f = 0; f < faces; ++f) {
    const double root = std::sqrt(area[f]);
    out[3 * f] = out[3 * f + 1] = out[3 * f + 2] = root;
  }
}

}  // namespace

Thresholder::Thresholder(const WaveletTransform& t, int level, ThresholdRule rule)
    : roots_(t.coefficient_count(0)) {
  const GeodesicForest& forest = t.forest();
  assert(level >= 0 && level <= forest.level());
  root_support_.resize(t.coefficient_count(level) - roots_);
  for (int j = 0; j < level; ++j) {
    const FlatVector<double> area = face_areas(forest, j);
    double* out = root_support_.data() + (t.coefficient_count(j) - roots_);
    if (is_face_basis(t.basis())) {
      face_supports(forest.face_count(j), area, out);
    } else {
      vertex_supports(forest, j, area, out);
    }
  }
  if (rule == ThresholdRule::kL1 && level > 0) {
    // sqrt(supp) squared over sqrt of the finest wavelets' mean support.
    const size_t first = t.coefficient_count(level - 1) - roots_;
    double mean = 0;
    for (size_t i = first; i < root_support_.size(); ++i)
      mean += root_support_[i] * root_support_[i];
    mean /= static_cast<double>(root_support_.size() - first);
    const double scale = 1 / std::sqrt(mean);
    for (double& w : root_support_) w = w * w * scale;
  }
}

ThresholdCount Thresholder::apply(std::span<double> c, double eps, double range) const {
  assert(c.size() >= roots_ + root_support_.size());
  const double bound = eps * range;
  ThresholdCount count{roots_, roots_ + root_support_.size()};
  double* gamma = c.data() + roots_;
  for (size_t i = 0; i < root_support_.size(); ++i) {
    if (std::abs(gamma[i]) * root_support_[i] < bound) {
      gamma[i] = 0;
    } else {
      ++count.kept;
    }
  }
  return count;
}

ThresholdCount apply_threshold(const WaveletTransform& t, std::span<double> c, int level,
                               double eps, double range) {
  return Thresholder(t, level).apply(c, eps, range);
}

}  // namespace spherelet
