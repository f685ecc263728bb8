#include "spherelet/experiments/brdf.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/sparse_forest.h"
#include "spherelet/core/sparse_on_dense.h"
#include "spherelet/experiments/earth.h"

namespace spherelet::experiments {

// The factors of Schlick 1994 as its Eq. 28 (Z, A), 31 (G) and 30 (their combination for one
// slope) give them. Found through the search tool in LuxRender (LuxRender/Lux,
// core/reflection/bxdf/schlickbrdf.h: SchlickG, SchlickZ, SchlickA and SchlickD's "multibounce"
// branch, which adds the same (1 - G) / (4 pi v v') re-emission, there clamped to [0, 1]), in
// RISE (aravindkrishnaswamy/RISE, src/Library/Materials/SchlickBRDF.cpp, which cites Eq. 31 for
// G), and in notes transcribing the paper's Eq. 22, 28, 30 and 31. Schlick's isotropic form has
// A = 1; without a tangent component of H (H = N) the azimuth is undefined and A is taken as 1,
// as LuxRender does.
namespace {

double schlick_g(double v, double r) {
  return v / (r - r * v + v);
}
double schlick_z(double t, double r) {
  const double d = 1 + r * t * t - t * t;
  return r / (d * d);
}
double schlick_a(double w, double p) {
  return std::sqrt(p / (p * p - p * p * w * w + w * w));
}

// G(v) G(v') Z(t) A(w) + 1 - G(v) G(v'): f_r times 4 pi v v' (without re-emission, the first
// term alone).
double numerator(const SchlickBrdf& b, const Vec3& outgoing, double v) {
  const double r = b.roughness, p = b.isotropy;
  // Only outgoing = -incoming, below the horizon, has no half vector; take the normal there.
  const Vec3 sum = b.incoming + outgoing;
  const Vec3 h = norm(sum) > 0 ? normalized(sum) : Vec3{0, 0, 1};
  const double t = std::clamp(h.z, 0.0, 1.0);
  const double tangential = std::hypot(h.x, h.y);
  const double a = tangential > 0 ? schlick_a(h.x / tangential, p) : 1.0;
  const double g = schlick_g(v, r) * schlick_g(b.incoming.z, r);
  return g * schlick_z(t, r) * a + (b.reemission ? 1 - g : 0.0);
}

}  // namespace

double SchlickBrdf::value(const Vec3& outgoing) const {
  assert(incoming.z > 0 && outgoing.z > 0);
  const double v = outgoing.z;
  return numerator(*this, outgoing, v) / (4 * std::numbers::pi * v * incoming.z);
}

double SchlickBrdf::cosine_weighted(const Vec3& outgoing) const {
  assert(incoming.z > 0);
  const double v = std::clamp(outgoing.z, 0.0, 1.0);
  return numerator(*this, outgoing, v) / (4 * std::numbers::pi * incoming.z);
}

Vec3 hemisphere_direction(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

namespace {

void check(const BrdfOptions& o) {
  const bool ok = o.level >= 1 && o.theta_i >= 0 && o.theta_i < std::numbers::pi / 2 &&
                  std::isfinite(o.phi_i) && o.roughness > 0 && o.roughness <= 1 && o.isotropy > 0 &&
                  o.isotropy <= 1 && o.max_exponent >= 0 && o.picture_width >= 4 &&
                  o.picture_width % 4 == 0;
  if (!ok) {
    throw std::invalid_argument(
        "brdf: needs level >= 1, 0 <= theta_i < pi/2, a finite phi_i, roughness and isotropy "
        "in (0, 1], max_exponent >= 0 and a picture width divisible by 4");
  }
}

std::vector<Basis> bases_or_all_but_lazy(const std::vector<Basis>& bases) {
  if (!bases.empty()) return bases;
  std::vector<Basis> out;
  for (Basis b : all_bases()) {
    if (b != Basis::kLazy) out.push_back(b);
  }
  return out;
}

// The northern half of an equirectangular rendering is the polar grid of BrdfResult::Picture.
BrdfResult::Picture picture_of(const GeodesicForest& forest, std::span<const double> lambda,
                               int width, const CurvePoint& point) {
  BrdfResult::Picture p{point, width / 4, width, {}};
  p.values = render_equirectangular(forest, Basis::kLiftedButterfly, lambda, width, width / 2);
  p.values.resize(static_cast<size_t>(p.rows) * p.cols);
  return p;
}

BrdfResult::Picture exact_picture(const SphereFunction& f, int width) {
  BrdfResult::Picture p{{}, width / 4, width, {}};
  const double step = std::numbers::pi / 2 / p.rows;
  for (int row = 0; row < p.rows; ++row) {
    for (int col = 0; col < p.cols; ++col) {
      const double phi = -std::numbers::pi + (col + 0.5) * 2 * std::numbers::pi / p.cols;
      p.values.push_back(static_cast<float>(f(hemisphere_direction((row + 0.5) * step, phi))));
    }
  }
  return p;
}

// Figure 13's rows: coefficients and relative l1 of the lifted Butterfly at 2^-3, 2^-6, 2^-9.
struct PaperRow {
  int exponent;
  size_t coefficients;
  double relative_l1;
};
constexpr PaperRow kPaperRows[] = {{3, 19, 0.35}, {6, 73, 0.065}, {9, 203, 0.015}};

const CurvePoint* at_exponent(std::span<const CurvePoint> curve, int exponent) {
  for (const CurvePoint& p : curve) {
    if (p.exponent == exponent) return &p;
  }
  return nullptr;
}

// The curves of every basis, and the table of what each needs for the paper's errors; returns
// the lifted Butterfly's curve (empty when it is not among the bases).
std::vector<CurvePoint> add_curves(const GeodesicForest& forest, const SphereFunction& f,
                                   const BrdfOptions& options, BrdfResult& result) {
  // options.curve.expansion_forest is set by run_brdf when the sampling needs it.
  std::vector<CurvePoint> lifted_butterfly;
  for (Basis b : bases_or_all_but_lazy(options.bases)) {
    const auto curve = compression_curve(forest, b, f, options.max_exponent, options.curve);
    result.points.insert(result.points.end(), curve.begin(), curve.end());
    if (b == Basis::kLiftedButterfly) lifted_butterfly = curve;
    BrdfResult::BasisRow row{b, {}};
    for (size_t i = 0; i < std::size(kPaperRows); ++i) {
      row.at_paper_errors[i] = coefficients_for_error(curve, kPaperRows[i].relative_l1);
    }
    result.bases.push_back(row);
  }
  return lifted_butterfly;
}

// The parts of BrdfResult::RegionRow: 0 the lobe, 1 the horizon band, 2 the rest.
int part_of(const Vec3& p, const Vec3& mirror, double cos_lobe, double sin_band) {
  if (dot(p, mirror) > cos_lobe) return 0;
  return p.z < sin_band ? 1 : 2;
}

BrdfResult::RegionRow region_row(const PreparedExpansion& p, const ThresholdedExpansion& e,
                                 const Vec3& mirror, const BrdfOptions& options) {
  const double cos_lobe = std::cos(options.lobe_degrees * std::numbers::pi / 180);
  const double sin_band = std::sin(options.horizon_degrees * std::numbers::pi / 180);
  const GeodesicForest& forest = p.error_forest();
  const auto pos = forest.positions();
  BrdfResult::RegionRow row{e.point, forest.vertex_count(0), {}};
  const auto f = p.samples(), w = p.weights();
  double total = 0;
  for (size_t v = 0; v < f.size(); ++v) {
    total += w[v] * std::abs(f[v]);
    row.part[part_of(pos[v], mirror, cos_lobe, sin_band)].relative_l1 +=
        w[v] * std::abs(f[v] - e.reconstruction[v]);
  }
  for (auto& part : row.part) part.relative_l1 /= total;
  for (size_t v = row.roots; v < e.coefficients.size(); ++v) {
    if (e.coefficients[v] != 0) ++row.part[part_of(pos[v], mirror, cos_lobe, sin_band)].wavelets;
  }
  return row;
}

// The oracle at each threshold, one after the other, measured against f at level + 1 as the
// dense curve is.
void add_deep_refinement(const PreparedExpansion& p, const SphereFunction& f,
                         const BrdfOptions& options, BrdfResult& result) {
  for (int i = 0; i <= options.deep_max_exponent; ++i) {
    const DeepRefinementOptions o{ShapeKind::kHemisphere,
                                  Basis::kLiftedButterfly,
                                  options.level,
                                  options.curve.threshold_scale * std::ldexp(1.0, -i),
                                  p.range(),
                                  options.lifting_depth};
    const auto start = std::chrono::steady_clock::now();
    const DeepRefinement run = deep_refinement(o, f);
    BrdfResult::DeepPoint d;
    d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    d.vertices = run.forest->vertex_count();
    d.triangles = run.forest->triangle_count();
    d.stats = run.stats;
    const FlatVector<double> g =
        synthesise_on_dense(*run.transform, run.coefficients, p.error_forest());
    d.point = {Basis::kLiftedButterfly, i, run.count.kept, p.error(g)};
    result.deep.push_back(d);
  }
}

}  // namespace

BrdfResult run_brdf(const BrdfOptions& options) {
  check(options);
  const SchlickBrdf brdf{options.roughness, options.isotropy,
                         hemisphere_direction(options.theta_i, options.phi_i), options.reemission};
  const SphereFunction f = [brdf](const Vec3& s) { return brdf.cosine_weighted(s); };
  const GeodesicForest forest(ShapeKind::kHemisphere, options.level + 1);
  BrdfOptions o = options;
  std::unique_ptr<GeodesicForest> expansion;
  if (o.curve.sampling == Sampling::kExpansionLevel && o.curve.expansion_forest == nullptr) {
    expansion = std::make_unique<GeodesicForest>(ShapeKind::kHemisphere, options.level);
    o.curve.expansion_forest = expansion.get();
  }
  BrdfResult result;
  const auto lifted_butterfly = add_curves(forest, f, o, result);
  for (const PaperRow& row : kPaperRows) {
    if (const CurvePoint* p = at_exponent(lifted_butterfly, row.exponent)) {
      result.paper_rows.push_back({row.exponent, *p, row.coefficients, row.relative_l1});
    }
  }
  result.exact = exact_picture(f, options.picture_width);
  if (lifted_butterfly.empty()) return result;
  // Figure 13's pictures and the regions: the lifted Butterfly at the curve's thresholds.
  const PreparedExpansion p(forest, Basis::kLiftedButterfly, f, o.curve);
  auto at = [&](int exponent) {
    return p.thresholded(o.curve.threshold_scale * std::ldexp(1.0, -exponent), exponent);
  };
  for (int exponent : options.picture_exponents) {
    if (at_exponent(lifted_butterfly, exponent) == nullptr) continue;
    const auto e = at(exponent);
    result.pictures.push_back(picture_of(forest, e.reconstruction, options.picture_width, e.point));
  }
  const Vec3 mirror = mirror_direction(brdf.incoming);
  for (int exponent : options.region_exponents) {
    if (at_exponent(lifted_butterfly, exponent) == nullptr) continue;
    result.regions.push_back(region_row(p, at(exponent), mirror, options));
  }
  if (options.deep_refinement) add_deep_refinement(p, f, o, result);
  return result;
}

std::string brdf_deep_refinement_csv(const BrdfResult& result, const BrdfOptions& options) {
  std::string out =
      "curve,basis,threshold_exponent,coefficients,relative_l1,relative_l2,relative_linf,max_abs,"
      "rms,oracle_bytes,visited,subdivided,vertices,seconds\n";
  char line[320];
  auto add = [&](const std::string& curve, const CurvePoint& p, const std::string& extra) {
    std::snprintf(line, sizeof line, "%s,%s,%d,%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%s\n", curve.c_str(),
                  std::string(basis_name(p.basis)).c_str(), p.exponent, p.coefficients,
                  p.error.relative_l1, p.error.relative_l2, p.error.relative_linf, p.error.max_abs,
                  p.error.rms, extra.c_str());
    out += line;
  };
  const std::string level = std::to_string(options.level);
  for (const auto& d : result.deep) {
    const DeepRefinementStats& s = d.stats;
    char extra[160];
    std::snprintf(extra, sizeof extra, "%zu,%llu,%zu,%u,%.3f", s.peak_bytes,
                  static_cast<unsigned long long>(s.visited),
                  s.kept + s.restriction_added + s.lifting_added, d.vertices, d.seconds);
    add("lifted-butterfly oracle to level " + level + " (lifting depth " +
            std::to_string(options.lifting_depth) + ")",
        d.point, extra);
  }
  const int sampled = options.level + (options.curve.sampling == Sampling::kErrorLevel ? 1 : 0);
  const bool local = options.curve.lifting == LiftingIntegrals::kLocal;
  for (const auto& p : result.points) {
    if (p.basis != Basis::kLiftedButterfly) continue;
    add("lifted-butterfly dense to level " + level + " from level-" + std::to_string(sampled) +
            " samples" + (local ? " (local lifting)" : ""),
        p, ",,,,");
  }
  return out;
}

}  // namespace spherelet::experiments
