#pragma once

// The paper's perfect-oracle experiment (section 5.1): expand f on a dense forest, zero every
// wavelet coefficient below a threshold 2^-i (section 5's rule, threshold.h), synthesise, and
// measure the error. As in the paper, the error is computed by quadrature one level below the
// finest level E of the expansion: the reconstruction is synthesised to the forest's level E + 1
// and compared with f at that level's samples. Where the expansion's level-E coefficients come
// from is a choice (Sampling, below): the paper's, samples at level E, or samples at level E + 1
// analysed and the level-E gammas dropped.

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "spherelet/core/basis.h"
#include "spherelet/core/error_metrics.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/threshold.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet::experiments {

// Where the expansion's finest scaling coefficients lambda_E come from. Either way the
// expansion has the same coefficients (lambda_0 and the gammas of levels 0..E-1) and its error
// is measured against f at the vertices (faces) of level E + 1.
enum class Sampling : uint8_t {
  // f sampled at the error level E + 1 and analysed from there with the transform of that level's
  // forest; the gammas of level E then dropped. For the interpolating unlifted vertex bases
  // (Linear, Quadratic, Butterfly) lambda_E is f at the level-E vertices, as with kExpansionLevel;
  // with lifting, the update step of level E moves lambda_E by s gamma_E (and so every coarser
  // coefficient), and a face basis' lambda_E is the area-weighted mean of its four children's
  // face-rule samples.
  kErrorLevel,
  // The paper's (section 5.1: "after computing the coefficients of the respective expansions at
  // the finest level of the subdivision an analysis was performed"): f sampled at level E
  // (point values, face-rule averages) and analysed with the transform made on a forest of level
  // E, so that the finest rule's integrals (section 3.5) and lifted Bio-Haar's moments start at
  // level E. For the error, the thresholded expansion is synthesised one more level, every gamma
  // of level E zero, by the transform of the forest of level E + 1.
  kExpansionLevel,
};

// "error-level", "expansion-level".
std::string_view sampling_name(Sampling s);
std::optional<Sampling> parse_sampling(std::string_view name);

struct CurveOptions {
  ThresholdRule rule = ThresholdRule::kL2;               // section 5's; kL1 by the l1 norm
  LiftingIntegrals lifting = LiftingIntegrals::kFinest;  // the lifted vertex bases' (basis.h)
  Sampling sampling = Sampling::kErrorLevel;
  // Every threshold eps of section 5 is multiplied by this (1: the paper's 2^-i).
  double threshold_scale = 1;
  // kExpansionLevel: a forest of level forest.level() - 1 of the same shape, shared by several
  // curves (made for each curve when null). Must outlive the calls it is passed to.
  const GeodesicForest* expansion_forest = nullptr;
};

struct CurvePoint {
  Basis basis;
  int exponent = 0;         // threshold threshold_scale x 2^-exponent
  size_t coefficients = 0;  // kept: nonzero gammas plus the root scaling coefficients
  ErrorNorms error;
};

// A thresholded expansion, synthesised at forest.level() as compression_curve measures it.
struct ThresholdedExpansion {
  double threshold = 0;  // eps of section 5
  CurvePoint point;
  FlatVector<double> coefficients;    // lambda_0 and the gammas kept (zero where dropped)
  FlatVector<double> reconstruction;  // finest-level scaling coefficients
};

// An expansion to E = forest.level() - 1, analysed and ready to be thresholded: the common start
// of every experiment of section 5.1. Holds f's samples at level E + 1 for the error.
class PreparedExpansion {
 public:
  // REQUIRES (throws std::invalid_argument): forest.level() >= 2; options.expansion_forest, when
  // given, of the same shape and level forest.level() - 1.
  PreparedExpansion(const GeodesicForest& forest, Basis basis, const SphereFunction& f,
                    const CurveOptions& options = {});
  ~PreparedExpansion();
  PreparedExpansion(const PreparedExpansion&) = delete;
  PreparedExpansion& operator=(const PreparedExpansion&) = delete;

  Basis basis() const { return basis_; }
  int level() const { return expansion_level_; }  // E
  const GeodesicForest& error_forest() const { return *forest_; }
  // lambda_E, the finest scaling coefficients the analysis to level 0 starts from (vertex or face
  // values of level E; Sampling says where they come from).
  std::span<const double> finest_lambdas() const { return finest_; }
  // lambda_0 followed by the gammas of levels 0..E-1 (coefficient_count(E) entries).
  std::span<const double> analysed() const { return analysed_; }
  // max - min of f's samples at level E + 1, section 5's scale of eps, with either sampling, so
  // that the two samplings differ in the coefficients alone (for the unlifted interpolating bases
  // not at all).
  double range() const { return range_; }
  // f and the quadrature weights (areas) at the vertices (faces) of level E + 1.
  std::span<const double> samples() const { return samples_; }
  std::span<const double> weights() const { return weights_; }

  // Copies analysed() into c (resized) and zeroes the gammas below section 5's threshold eps
  // (absolute: options.threshold_scale is not applied here).
  ThresholdCount threshold(double eps, FlatVector<double>& c) const;
  // The thresholded coefficients synthesised to level E + 1: `out` (resized) gets the scaling
  // coefficients of the error level (vertex values, face averages).
  void reconstruct(std::span<const double> c, FlatVector<double>& out) const;
  // The error of a reconstruction against f at level E + 1, area-weighted.
  ErrorNorms error(std::span<const double> reconstruction) const;
  // threshold, reconstruct and error in one: the expansion at eps, its point labelled `exponent`.
  ThresholdedExpansion thresholded(double eps, int exponent) const;

 private:
  const GeodesicForest* forest_;
  Basis basis_;
  int expansion_level_;
  std::unique_ptr<GeodesicForest> own_expansion_forest_;
  std::unique_ptr<WaveletTransform> error_transform_;      // on forest (level E + 1)
  std::unique_ptr<WaveletTransform> expansion_transform_;  // kExpansionLevel: on level E
  std::unique_ptr<Thresholder> thresholder_;
  FlatVector<double> samples_, weights_;  // f and the quadrature weights at level E + 1
  FlatVector<double> finest_, analysed_;
  double range_ = 0;
};

// One point per exponent 0..max_exponent for an expansion to forest.level() - 1.
// REQUIRES: forest.level() >= 2.
std::vector<CurvePoint> compression_curve(const GeodesicForest& forest, Basis basis,
                                          const SphereFunction& f, int max_exponent,
                                          const CurveOptions& options = {});

// The expansion thresholded so that about `target` coefficients remain (the threshold found by
// bisection; options.threshold_scale does not matter). point.exponent is the nearest whole
// exponent of that threshold.
ThresholdedExpansion expansion_with_count(const GeodesicForest& forest, Basis basis,
                                          const SphereFunction& f, size_t target,
                                          const CurveOptions& options = {});
// The expansion at compression_curve's point `exponent` (threshold threshold_scale x 2^-exponent):
// the same count and error.
ThresholdedExpansion expansion_at_exponent(const GeodesicForest& forest, Basis basis,
                                           const SphereFunction& f, int exponent,
                                           const CurveOptions& options = {});

// The number of coefficients a curve needs for a given relative l1 error, interpolated in
// log-log between its points; 0 when the curve never gets there.
double coefficients_for_error(std::span<const CurvePoint> curve, double relative_l1);

// CSV with a header: basis,threshold_exponent,coefficients,relative_l1,relative_l2,
// relative_linf,max_abs,rms.
std::string curves_csv(std::span<const CurvePoint> points);

}  // namespace spherelet::experiments
