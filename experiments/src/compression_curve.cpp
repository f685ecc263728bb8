#include "spherelet/experiments/compression_curve.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "spherelet/core/vertex_transform.h"

namespace spherelet::experiments {

namespace {

constexpr std::array<std::string_view, 2> kSamplingNames = {"error-level", "expansion-level"};

FlatVector<double> sample(const GeodesicForest& forest, Basis basis, int level,
                          const SphereFunction& f) {
  return is_face_basis(basis) ? sample_faces(forest, level, f) : sample_vertices(forest, level, f);
}

double range_of(std::span<const double> v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo;
}

// The level-E forest of the same shape, checked against the error forest: the coefficient
// layouts agree only if its vertices are the error forest's first ones, bit for bit.
void check_expansion_forest(const GeodesicForest& forest, const GeodesicForest& expansion) {
  const int e = forest.level() - 1;
  if (expansion.shape_kind() != forest.shape_kind() || expansion.level() != e) {
    throw std::invalid_argument(
        "the expansion forest must have the error forest's shape and level " + std::to_string(e));
  }
  const auto a = forest.positions().first(forest.vertex_count(e));
  const auto b = expansion.positions();
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].x != b[i].x || a[i].y != b[i].y || a[i].z != b[i].z) {
      throw std::logic_error("the expansion forest's vertices differ from the error forest's");
    }
  }
}

}  // namespace

std::string_view sampling_name(Sampling s) {
  return kSamplingNames[static_cast<size_t>(s)];
}

std::optional<Sampling> parse_sampling(std::string_view name) {
  for (size_t i = 0; i < kSamplingNames.size(); ++i) {
    if (kSamplingNames[i] == name) return static_cast<Sampling>(i);
  }
  return std::nullopt;
}

PreparedExpansion::PreparedExpansion(const GeodesicForest& forest, Basis basis,
                                     const SphereFunction& f, const CurveOptions& options)
    : forest_(&forest), basis_(basis), expansion_level_(forest.level() - 1) {
  if (forest.level() < 2) throw std::invalid_argument("the error forest needs level >= 2");
  const int fine = forest.level(), e = expansion_level_;
  const bool faces = is_face_basis(basis);
  samples_ = sample(forest, basis, fine, f);
  weights_ = faces ? face_areas(forest, fine) : vertex_areas(forest, fine);
  range_ = range_of(samples_);
  if (options.sampling == Sampling::kErrorLevel) {
    error_transform_ = make_transform(forest, basis, options.lifting);
    FlatVector<double> c = samples_;
    error_transform_->analyse(c, fine, e);
    const size_t n = error_transform_->coefficient_count(e);
    finest_.assign(c.begin(), c.begin() + static_cast<ptrdiff_t>(n));
    error_transform_->analyse(c, e, 0);
    analysed_.assign(c.begin(), c.begin() + static_cast<ptrdiff_t>(n));
    thresholder_ = std::make_unique<Thresholder>(*error_transform_, e, options.rule);
    return;
  }
  const GeodesicForest* expansion = options.expansion_forest;
  if (expansion == nullptr) {
    own_expansion_forest_ = std::make_unique<GeodesicForest>(forest.shape_kind(), e);
    expansion = own_expansion_forest_.get();
  }
  check_expansion_forest(forest, *expansion);
  expansion_transform_ = make_transform(*expansion, basis, options.lifting);
  // Used for one level with zero gammas: the stencils shared with the forest (same results as
  // the packed layout, to the bit; vertex_transform.h) to spare the memory.
  if (faces) {
    error_transform_ = make_transform(forest, basis, options.lifting);
  } else {
    error_transform_ =
        std::make_unique<VertexTransform>(forest, basis, options.lifting, StencilLayout::kShared);
  }
  finest_ = sample(*expansion, basis, e, f);
  analysed_ = finest_;
  expansion_transform_->analyse(analysed_, e, 0);
  thresholder_ = std::make_unique<Thresholder>(*expansion_transform_, e, options.rule);
}

PreparedExpansion::~PreparedExpansion() = default;

ThresholdCount PreparedExpansion::threshold(double eps, FlatVector<double>& c) const {
  c.assign(analysed_.begin(), analysed_.end());
  return thresholder_->apply(c, eps, range_);
}

void PreparedExpansion::reconstruct(std::span<const double> c, FlatVector<double>& out) const {
  const int fine = forest_->level(), e = expansion_level_;
  out.assign(error_transform_->coefficient_count(fine), 0.0);
  std::copy(c.begin(), c.begin() + static_cast<ptrdiff_t>(analysed_.size()), out.begin());
  const WaveletTransform& t = expansion_transform_ ? *expansion_transform_ : *error_transform_;
  t.synthesise(out, 0, e);
  error_transform_->synthesise(out, e, fine);
}

ErrorNorms PreparedExpansion::error(std::span<const double> reconstruction) const {
  return error_norms(samples_, reconstruction, weights_);
}

ThresholdedExpansion PreparedExpansion::thresholded(double eps, int exponent) const {
  ThresholdedExpansion out;
  out.threshold = eps;
  const size_t kept = threshold(eps, out.coefficients).kept;
  reconstruct(out.coefficients, out.reconstruction);
  out.point = {basis_, exponent, kept, error(out.reconstruction)};
  return out;
}

std::vector<CurvePoint> compression_curve(const GeodesicForest& forest, Basis basis,
                                          const SphereFunction& f, int max_exponent,
                                          const CurveOptions& options) {
  const PreparedExpansion p(forest, basis, f, options);
  std::vector<CurvePoint> curve;
  FlatVector<double> c, g;
  for (int i = 0; i <= max_exponent; ++i) {
    const size_t kept = p.threshold(options.threshold_scale * std::ldexp(1.0, -i), c).kept;
    p.reconstruct(c, g);
    curve.push_back({basis, i, kept, p.error(g)});
  }
  return curve;
}

ThresholdedExpansion expansion_with_count(const GeodesicForest& forest, Basis basis,
                                          const SphereFunction& f, size_t target,
                                          const CurveOptions& options) {
  const PreparedExpansion p(forest, basis, f, options);
  FlatVector<double> c;
  // The kept count falls as the exponent falls: bisect on it.
  double lo = 0, hi = 40;
  for (int step = 0; step < 40; ++step) {
    const double mid = 0.5 * (lo + hi);
    (p.threshold(std::exp2(-mid), c).kept < target ? lo : hi) = mid;
  }
  return p.thresholded(std::exp2(-hi), static_cast<int>(std::lround(hi)));
}

ThresholdedExpansion expansion_at_exponent(const GeodesicForest& forest, Basis basis,
                                           const SphereFunction& f, int exponent,
                                           const CurveOptions& options) {
  const PreparedExpansion p(forest, basis, f, options);
  return p.thresholded(options.threshold_scale * std::ldexp(1.0, -exponent), exponent);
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
