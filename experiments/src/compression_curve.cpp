#include "spherelet/experiments/compression_curve.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>

#include "spherelet/core/threshold.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet::experiments {

std::vector<CurvePoint> compression_curve(const GeodesicForest& forest, Basis basis,
                                          const SphereFunction& f, int max_exponent) {
  assert(forest.level() >= 2);
  const int fine = forest.level(), expansion = fine - 1;
  const auto t = make_transform(forest, basis);
  const bool faces = is_face_basis(basis);
  const FlatVector<double> samples =
      faces ? sample_faces(forest, fine, f) : sample_vertices(forest, fine, f);
  const FlatVector<double> weights = faces ? face_areas(forest, fine) : vertex_areas(forest, fine);
  const auto [lo, hi] = std::minmax_element(samples.begin(), samples.end());
  const double range = *hi - *lo;

  FlatVector<double> analysed = samples;
  t->analyse(analysed, fine);
  // The expansion stops at `expansion`: the finest gammas are not part of it.
  std::fill(analysed.begin() + static_cast<ptrdiff_t>(t->coefficient_count(expansion)),
            analysed.end(), 0.0);

  std::vector<CurvePoint> curve;
  FlatVector<double> c(analysed.size());
  for (int i = 0; i <= max_exponent; ++i) {
    std::copy(analysed.begin(), analysed.end(), c.begin());
    const ThresholdCount kept = apply_threshold(*t, c, expansion, std::ldexp(1.0, -i), range);
    t->synthesise(c, 0, fine);
    curve.push_back({basis, i, kept.kept, error_norms(samples, c, weights)});
  }
  return curve;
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
