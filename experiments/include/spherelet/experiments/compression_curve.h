#pragma once

// The paper's perfect-oracle experiment (section 5.1): expand f on a dense forest, zero every
// wavelet coefficient below a threshold 2^-i (section 5's rule, threshold.h), synthesise, and
// measure the error. As in the paper, the error is computed by quadrature one level below the
// finest level of the expansion: the forest is built one level finer than the expansion, whose
// finest gammas are dropped, and the reconstruction is compared with f at that level's samples.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/basis.h"
#include "spherelet/core/error_metrics.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/threshold.h"

namespace spherelet::experiments {

struct CurvePoint {
  Basis basis;
  int exponent = 0;         // threshold 2^-exponent
  size_t coefficients = 0;  // kept: nonzero gammas plus the root scaling coefficients
  ErrorNorms error;
};

// One point per exponent 0..max_exponent for an expansion to forest.level() - 1.
// REQUIRES: forest.level() >= 2.
std::vector<CurvePoint> compression_curve(const GeodesicForest& forest, Basis basis,
                                          const SphereFunction& f, int max_exponent,
                                          ThresholdRule rule = ThresholdRule::kL2);

// The expansion thresholded so that about `target` coefficients remain (the threshold found by
// bisection), synthesised at forest.level() as compression_curve measures it.
struct ThresholdedExpansion {
  double threshold = 0;  // eps of section 5
  CurvePoint point;
  FlatVector<double> reconstruction;  // finest-level scaling coefficients
};
ThresholdedExpansion expansion_with_count(const GeodesicForest& forest, Basis basis,
                                          const SphereFunction& f, size_t target);

// The number of coefficients a curve needs for a given relative l1 error, interpolated in
// log-log between its points; 0 when the curve never gets there.
double coefficients_for_error(std::span<const CurvePoint> curve, double relative_l1);

// CSV with a header: basis,threshold_exponent,coefficients,relative_l1,relative_l2,
// relative_linf,max_abs,rms.
std::string curves_csv(std::span<const CurvePoint> points);

}  // namespace spherelet::experiments
