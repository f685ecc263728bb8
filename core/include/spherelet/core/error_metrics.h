#pragma once

// Error norms between a function and its approximation, both sampled at the same points with
// quadrature weights (areas on the sphere), as the paper reports them (section 5: relative l1,
// also l2 and l-infinity).

#include <span>

namespace spherelet {

struct ErrorNorms {
  double relative_l1 = 0;    // sum w |f - g| / sum w |f|
  double relative_l2 = 0;    // sqrt(sum w (f - g)^2 / sum w f^2)
  double relative_linf = 0;  // max |f - g| / max |f|
  double max_abs = 0;        // max |f - g|
  double rms = 0;            // sqrt(sum w (f - g)^2 / sum w)
};

// REQUIRES: the three spans have the same size; weights >= 0.
ErrorNorms error_norms(std::span<const double> f, std::span<const double> g,
                       std::span<const double> weights);

}  // namespace spherelet
