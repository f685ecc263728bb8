#include "spherelet/core/threshold.h"

#include <cmath>

#include "spherelet/core/quadrature.h"

namespace spherelet {
namespace {

size_t threshold_vertex_level(const GeodesicForest& forest, std::span<double> c, int j,
                              std::span<const double> area, double bound) {
  const VertexStencils& s = forest.stencils(j);
  size_t kept = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const uint32_t a = s.origin[i] >> 2;
    const FaceEdge b = forest.across(j, a, static_cast<int>(s.origin[i] & 3));
    const double support = area[a] + (b.valid() ? area[b.face] : 0.0);
    double& gamma = c[s.first_vertex + i];
    if (std::abs(gamma) * std::sqrt(support) < bound) {
      gamma = 0;
    } else {
      ++kept;
    }
  }
  return kept;
}

size_t threshold_face_level(std::span<double> c, size_t faces, std::span<const double> area,
                            double bound) {
  size_t kept = 0;
  for (size_t f = 0; f < faces; ++f) {
    const double root = std::sqrt(area[f]);
    for (int m = 0; m < 3; ++m) {
      double& gamma = c[faces + 3 * f + m];
      if (std::abs(gamma) * root < bound) {
        gamma = 0;
      } else {
        ++kept;
      }
    }
  }
  return kept;
}

}  // namespace

ThresholdCount apply_threshold(const WaveletTransform& t, std::span<double> c, int level,
                               double eps, double range) {
  const GeodesicForest& forest = t.forest();
  const double bound = eps * range;
  ThresholdCount count{t.coefficient_count(0), t.coefficient_count(level)};
  for (int j = 0; j < level; ++j) {
    const FlatVector<double> area = face_areas(forest, j);
    count.kept += is_face_basis(t.basis())
                      ? threshold_face_level(c, forest.face_count(j), area, bound)
                      : threshold_vertex_level(forest, c, j, area, bound);
  }
  return count;
}

}  // namespace spherelet
