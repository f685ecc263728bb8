#include "spherelet/experiments/compression_curve.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <memory>

#include "spherelet/core/threshold.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet::experiments {

namespace {

// f sampled one level below the expansion and analysed, with the expansion's finest level left
// out: the common start of every experiment of section 5.1.
struct Prepared {
  std::unique_ptr<WaveletTransform> transform;
  std::unique_ptr<Thresholder> thresholder;
  FlatVector<double> samples, weights, analysed;
  double range = 0;
  int expansion = 0;
};

Prepared prepare(const GeodesicForest& forest, Basis basis, const SphereFunction& f,
                 ThresholdRule rule = ThresholdRule::kL2) {
  assert(forest.level() >= 2);
  Prepared p;
  const int fine = forest.level();
  p.expansion = fine - 1;
  p.transform = make_transform(forest, basis);
  const bool faces = is_face_basis(basis);
  p.samples = faces ? sample_faces(forest, fine, f) : sample_vertices(forest, fine, f);
  p.weights = faces ? face_areas(forest, fine) : vertex_areas(forest, fine);
  const auto [lo, hi] = std::minmax_element(p.samples.begin(), p.samples.end());
  p.range = *hi - *lo;
  p.thresholder = std::make_unique<Thresholder>(*p.transform, p.expansion, rule);
  p.analysed = p.samples;
  p.transform->analyse(p.analysed, fine);
  std::fill(
      p.analysed.begin() + static_cast<ptrdiff_t>(p.transform->coefficient_count(p.expansion)),
      p.analysed.end(), 0.0);
  return p;
}

size_t kept_at(const Prepared& p, double eps, FlatVector<double>& c) {
  std::copy(p.analysed.begin(), p.analysed.end(), c.begin());
  return p.thresholder->apply(c, eps, p.range).kept;
}

}  // namespace

std::vector<CurvePoint> compression_curve(const GeodesicForest& forest, Basis basis,
                                          const SphereFunction& f, int max_exponent,
                                          ThresholdRule rule) {
  const Prepared p = prepare(forest, basis, f, rule);
  std::vector<CurvePoint> curve;
  FlatVector<double> c(p.analysed.size());
  for (int i = 0; i <= max_exponent; ++i) {
    const size_t kept = kept_at(p, std::ldexp(1.0, -i), c);
    p.transform->synthesise(c, 0, forest.level());
    curve.push_back({basis, i, kept, error_norms(p.samples, c, p.weights)});
  }
  return curve;
}

ThresholdedExpansion expansion_with_count(const GeodesicForest& forest, Basis basis,
                                          const SphereFunction& f, size_t target) {
  const Prepared p = prepare(forest, basis, f);
  FlatVector<double> c(p.analysed.size());
  // The kept count falls as the exponent falls: bisect on it.
  double lo = 0, hi = 40;
  for (int step = 0; step < 40; ++step) {
    const double mid = 0.5 * (lo + hi);
    (kept_at(p, std::exp2(-mid), c) < target ? lo : hi) = mid;
  }
  ThresholdedExpansion out;
  out.threshold = std::exp2(-hi);
  const size_t kept = kept_at(p, out.threshold, c);
  p.transform->synthesise(c, 0, forest.level());
  out.point = {basis, static_cast<int>(std::lround(hi)), kept,
               error_norms(p.samples, c, p.weights)};
  out.reconstruction = std::move(c);
  return out;
}

double coefficients_for_error(std::span<const CurvePoint> curve, double relative_l1) {
  for (size_t i = 1; i < curve.size(); ++i) {
    const CurvePoint &a = curve[i - 1], &b = curve[i];
    const double ea = a.error.relative_l1, eb = b.error.relative_l1;
    if (ea >= relative_l1 && eb <= relative_l1 && ea > eb && a.coefficients > 0) {
      const double s = (std::log(relative_l1) - std::log(ea)) / (std::log(eb) - std::log(ea));
      return std::exp(std::log(static_cast<double>(a.coefficients)) +
                      s * (std::log(static_cast<double>(b.coefficients)) -
                           std::log(static_cast<double>(a.coefficients))));
    }
  }
  return 0;
}

std::string curves_csv(std::span<const CurvePoint> points) {
  std::string out =
      "basis,threshold_exponent,coefficients,relative_l1,relative_l2,relative_linf,max_abs,rms\n";
  char line[256];
  for (const CurvePoint& p : points) {
    std::snprintf(line, sizeof line, "%s,%d,%zu,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  std::string(basis_name(p.basis)).c_str(), p.exponent, p.coefficients,
                  p.error.relative_l1, p.error.relative_l2, p.error.relative_linf, p.error.max_abs,
                  p.error.rms);
    out += line;
  }
  return out;
}

}  // namespace spherelet::experiments
