#include "spherelet/experiments/earth.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "spherelet/core/point_evaluation.h"
#include "spherelet/ingest/raster_sampler.h"

namespace spherelet::experiments {

namespace {

void dense_curves(const EarthOptions& options, const SphereFunction& f, EarthResult& result) {
  const GeodesicForest forest(options.shape, options.level + 1);
  CurveOptions curve = options.curve;
  std::unique_ptr<GeodesicForest> expansion;
  if (curve.sampling == Sampling::kExpansionLevel && curve.expansion_forest == nullptr) {
    expansion = std::make_unique<GeodesicForest>(options.shape, options.level);
    curve.expansion_forest = expansion.get();
  }
  std::vector<Basis> bases = options.bases;
  if (bases.empty()) {
    for (Basis b : all_bases()) {
      if (b != Basis::kLazy) bases.push_back(b);
    }
  }
  for (Basis b : bases) {
    const auto points = compression_curve(forest, b, f, options.max_exponent, curve);
    result.points.insert(result.points.end(), points.begin(), points.end());
    result.rows.push_back(
        {b, coefficients_for_error(points, 0.07), coefficients_for_error(points, 0.02)});
  }
  for (size_t target : options.picture_coefficients) {
    const auto e = expansion_with_count(forest, Basis::kButterfly, f, target, curve);
    const int w = options.picture_width, h = options.picture_width / 2;
    result.pictures.push_back(
        {e.point, w, h, render_equirectangular(forest, Basis::kButterfly, e.reconstruction, w, h)});
  }
}

void deep_curves(const EarthOptions& options, const SphereFunction& f, const ingest::Raster& raster,
                 EarthResult& result) {
  const auto [lo, hi] = std::minmax_element(raster.values.begin(), raster.values.end());
  std::vector<double> thresholds;
  for (int i = 0; i <= options.deep_max_exponent; ++i) {
    thresholds.push_back(options.curve.threshold_scale * std::ldexp(1.0, -i));
  }
  for (Basis b : options.deep_bases) {
    const DeepRefinementOptions o{options.shape,        b, options.deep_level, 0, *hi - *lo,
                                  options.lifting_depth};
    const auto curve = deep_refinement_curve(o, f, thresholds, options.deep_level + 1);
    for (size_t i = 0; i < curve.size(); ++i) {
      result.deep.push_back({{b, static_cast<int>(i), curve[i].coefficients, curve[i].error},
                             curve[i].stats,
                             curve[i].seconds});
    }
  }
}

}  // namespace

EarthResult run_earth(const EarthOptions& options) {
  std::string error;
  auto raster = ingest::load_raster(options.raster, &error);
  if (!raster) throw std::runtime_error(error);
  if (options.halve_resolution) raster = ingest::halve_resolution(*raster);
  const ingest::RasterSampler sampler(*raster);
  if (!sampler.global()) {
    throw std::runtime_error(options.raster + " does not cover the whole sphere");
  }
  // Global coverage means every point has a value.
  const SphereFunction f = [&sampler](const Vec3& p) { return *sampler.at(to_lat_lon(p)); };
  EarthResult result;
  result.raster = raster->description;
  result.raster_bytes = raster->values.size() * sizeof(raster->values[0]);
  dense_curves(options, f, result);
  if (options.deep_level > 0) deep_curves(options, f, *raster, result);
  return result;
}

std::string deep_refinement_csv(const EarthResult& result, const EarthOptions& options) {
  std::string out =
      "curve,basis,threshold_exponent,coefficients,relative_l1,relative_l2,relative_linf,max_abs,"
      "rms,oracle_bytes,visited,subdivided,seconds\n";
  char line[320];
  auto add = [&](const std::string& curve, const CurvePoint& p, const std::string& extra) {
    std::snprintf(line, sizeof line, "%s,%s,%d,%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%s\n", curve.c_str(),
                  std::string(basis_name(p.basis)).c_str(), p.exponent, p.coefficients,
                  p.error.relative_l1, p.error.relative_l2, p.error.relative_linf, p.error.max_abs,
                  p.error.rms, extra.c_str());
    out += line;
  };
  for (const auto& d : result.deep) {
    const DeepRefinementStats& s = d.stats;
    char extra[128];
    std::snprintf(extra, sizeof extra, "%zu,%llu,%zu,%.3f", s.peak_bytes,
                  static_cast<unsigned long long>(s.visited),
                  s.kept + s.restriction_added + s.lifting_added, d.seconds);
    add(std::string(basis_name(d.point.basis)) + " oracle to level " +
            std::to_string(options.deep_level),
        d.point, extra);
  }
  const int sampled = options.level + (options.curve.sampling == Sampling::kErrorLevel ? 1 : 0);
  const std::string dense = " dense to level " + std::to_string(options.level) + " from level-" +
                            std::to_string(sampled) + " samples";
  for (const auto& p : result.points) {
    const bool deep_basis = std::any_of(result.deep.begin(), result.deep.end(),
                                        [&](const auto& d) { return d.point.basis == p.basis; });
    if (deep_basis) {
      const bool local = is_lifted(p.basis) && is_vertex_basis(p.basis) &&
                         options.curve.lifting == LiftingIntegrals::kLocal;
      add(std::string(basis_name(p.basis)) + dense + (local ? " (local lifting)" : ""), p, ",,,");
    }
  }
  return out;
}

std::vector<float> render_equirectangular(const GeodesicForest& forest, Basis basis,
                                          std::span<const double> lambda, int width, int height) {
  std::vector<float> out(static_cast<size_t>(width) * height);
  for (int row = 0; row < height; ++row) {
    const double lat = 90 - (row + 0.5) * 180.0 / height;
    for (int col = 0; col < width; ++col) {
      const double lon = -180 + (col + 0.5) * 360.0 / width;
      const auto v = evaluate(forest, basis, lambda, {lat, lon});
      out[static_cast<size_t>(row) * width + col] = static_cast<float>(v.value_or(0.0));
    }
  }
  return out;
}

}  // namespace spherelet::experiments
