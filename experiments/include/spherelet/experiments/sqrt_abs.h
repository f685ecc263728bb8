#pragma once

// Section 3.8 and Figure 10: f(s) = sqrt(|s_x|), smooth but for a kink along the great circle
// s_x = 0, expanded with Linear and lifted Linear. The paper: for the same relative l1 error the
// lifted basis needs about a third of the coefficients.

#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/experiments/compression_curve.h"

namespace spherelet::experiments {

struct SqrtAbsResult {
  std::vector<CurvePoint> points;  // Linear, then lifted Linear
  struct Ratio {
    double relative_l1;
    double linear, lifted;  // coefficients needed, interpolated
  };
  std::vector<Ratio> ratios;  // at relative l1 errors the two curves both reach
};

// The expansion goes to `level` (the error is measured at level + 1); `options` as
// compression_curve takes them (its expansion_forest is made here when the sampling needs it).
SqrtAbsResult run_sqrt_abs(ShapeKind shape, int level, int max_exponent = 17,
                           const CurveOptions& options = {});

}  // namespace spherelet::experiments
