#include "spherelet/experiments/earth.h"

#include <stdexcept>

#include "spherelet/core/point_evaluation.h"
#include "spherelet/ingest/raster_sampler.h"

namespace spherelet::experiments {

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
  const GeodesicForest forest(options.shape, options.level + 1);
  std::vector<Basis> bases = options.bases;
  if (bases.empty()) {
    for (Basis b : all_bases()) {
      if (b != Basis::kLazy) bases.push_back(b);
    }
  }
  EarthResult result;
  result.raster = raster->description;
  for (Basis b : bases) {
    const auto curve = compression_curve(forest, b, f, options.max_exponent);
    result.points.insert(result.points.end(), curve.begin(), curve.end());
    result.rows.push_back(
        {b, coefficients_for_error(curve, 0.07), coefficients_for_error(curve, 0.02)});
  }
  for (size_t target : options.picture_coefficients) {
    const auto e = expansion_with_count(forest, Basis::kButterfly, f, target);
    const int w = options.picture_width, h = options.picture_width / 2;
    result.pictures.push_back(
        {e.point, w, h, render_equirectangular(forest, Basis::kButterfly, e.reconstruction, w, h)});
  }
  return result;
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
