#include "spherelet/experiments/sqrt_abs.h"

#include <cmath>
#include <memory>

namespace spherelet::experiments {

SqrtAbsResult run_sqrt_abs(ShapeKind shape, int level, int max_exponent,
                           const CurveOptions& options) {
  const GeodesicForest forest(shape, level + 1);
  CurveOptions o = options;
  std::unique_ptr<GeodesicForest> expansion;
  if (o.sampling == Sampling::kExpansionLevel && o.expansion_forest == nullptr) {
    expansion = std::make_unique<GeodesicForest>(shape, level);
    o.expansion_forest = expansion.get();
  }
  const auto f = [](const Vec3& s) { return std::sqrt(std::abs(s.x)); };
  SqrtAbsResult result;
  const auto linear = compression_curve(forest, Basis::kLinear, f, max_exponent, o);
  const auto lifted = compression_curve(forest, Basis::kLiftedLinear, f, max_exponent, o);
  result.points = linear;
  result.points.insert(result.points.end(), lifted.begin(), lifted.end());
  for (double e : {3e-2, 1e-2, 3e-3, 1e-3, 3e-4}) {
    const double a = coefficients_for_error(linear, e), b = coefficients_for_error(lifted, e);
    if (a > 0 && b > 0) result.ratios.push_back({e, a, b});
  }
  return result;
}

}  // namespace spherelet::experiments
