#include "spherelet/core/error_metrics.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace spherelet {

ErrorNorms error_norms(std::span<const double> f, std::span<const double> g,
                       std::span<const double> weights) {
  assert(f.size() == g.size() && f.size() == weights.size());
  double l1 = 0, f1 = 0, l2 = 0, f2 = 0, w = 0, dmax = 0, fmax = 0;
  for (size_t k = 0; k < f.size(); ++k) {
    const double d = std::abs(f[k] - g[k]);
    l1 += weights[k] * d;
    f1 += weights[k] * std::abs(f[k]);
    l2 += weights[k] * d * d;
    f2 += weights[k] * f[k] * f[k];
    w += weights[k];
    dmax = std::max(dmax, d);
    fmax = std::max(fmax, std::abs(f[k]));
  }
  auto ratio = [](double a, double b) { return b > 0 ? a / b : (a > 0 ? INFINITY : 0.0); };
  return {ratio(l1, f1), std::sqrt(ratio(l2, f2)), ratio(dmax, fmax), dmax,
          std::sqrt(ratio(l2, w))};
}

}  // namespace spherelet
