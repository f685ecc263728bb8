#include "spherelet/experiments/sqrt_abs.h"

#include <cmath>

namespace spherelet::experiments {

SqrtAbsResult run_sqrt_abs(ShapeKind shape, int level, int max_exponent) {
  const GeodesicForest forest(shape, level + 1);
  const auto f = [](const Vec3& s) { return std::sqrt(std::abs(s.x)); };
  SqrtAbsResult result;
  const auto linear = compression_curve(forest, Basis::kLinear, f, max_exponent);
  const auto lifted = compression_curve(forest, Basis::kLiftedLinear, f, max_exponent);
  result.points = linear;
  result.points.insert(result.points.end(), lifted.begin(), lifted.end());
  for (double e : {3e-2, 1e-2, 3e-3, 1e-3, 3e-4}) {
    const double a = coefficients_for_error(linear, e), b = coefficients_for_error(lifted, e);
    if (a > 0 && b > 0) result.ratios.push_back({e, a, b});
  }
  return result;
}

}  // namespace spherelet::experiments
