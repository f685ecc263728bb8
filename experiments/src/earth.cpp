#include "spherelet/experiments/earth.h"

#include <stdexcept>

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
  EarthResult result{raster->description, {}, {}};
  for (Basis b : bases) {
    const auto curve = compression_curve(forest, b, f, options.max_exponent);
    result.points.insert(result.points.end(), curve.begin(), curve.end());
    result.rows.push_back(
        {b, coefficients_for_error(curve, 0.07), coefficients_for_error(curve, 0.02)});
  }
  return result;
}

}  // namespace spherelet::experiments
