#pragma once

// A served forest of Debian's etopo60 (one degree), built with the given options, for the tests of
// the service, the server and the web client's core: the raster read through the ingest layer,
// the bounds measured at its own samples, the file written, opened and removed (the service maps
// it, so it keeps the bytes).

#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"
#include "spherelet/ingest/raster_samples.h"
#include "spherelet/ingest/regional_source.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"

namespace spherelet {

inline constexpr const char* kEtopo60Raster =
    "NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE";

// etopo60 built with `o` (its source and the samples its bounds hold against filled in here),
// written to `path`. Throws std::runtime_error with the reason.
inline void write_etopo60_forest(BuildOptions o, const std::filesystem::path& path) {
  std::string error;
  const auto raster = ingest::load_raster(kEtopo60Raster, &error);
  if (!raster) throw std::runtime_error(error);
  const ingest::RasterSampler sampler(*raster);
  o.source = raster->description;
  const ingest::RasterSamples samples(*raster);
  const BuiltForest built = build_forest(
      o, [&sampler](const Vec3& p) { return *sampler.at(to_lat_lon(p)); }, {}, &samples);
  if (!write_forest(path.string(), built.header, built.patches, &error)) {
    throw std::runtime_error(error);
  }
}

// etopo60's samples whose centres lie in `cells` (a box within the raster's longitudes, not
// across the antimeridian), as a regional forest built with `o` (format 6) and written to `path`;
// the samples where `hole(lat, lon)` holds are its NODATA holes (their values kept as the fill).
inline void write_etopo60_region_forest(BuildOptions o, const LatLonBox& cells,
                                        const std::filesystem::path& path,
                                        const std::function<bool(double, double)>& hole = {}) {
  std::string error;
  const auto whole = ingest::load_raster(kEtopo60Raster, &error);
  if (!whole) throw std::runtime_error(error);
  ingest::Raster r = *whole;
  std::vector<int> rows, cols;
  for (int row = 0; row < whole->height; ++row) {
    const double lat = whole->lat_of_row(row);
    if (lat >= cells.south && lat <= cells.north) rows.push_back(row);
  }
  for (int col = 0; col < whole->width; ++col) {
    const double lon = whole->lon_of_col(col);
    if (lon >= cells.west && lon <= cells.east) cols.push_back(col);
  }
  r.width = static_cast<int>(cols.size());
  r.height = static_cast<int>(rows.size());
  r.lat0 = whole->lat_of_row(rows.front());
  r.lon0 = whole->lon_of_col(cols.front());
  r.wraps = false;
  r.values.clear();
  std::vector<bool> holes;
  for (int row : rows) {
    for (int col : cols) {
      r.values.push_back(whole->at(row, col));
      holes.push_back(hole && hole(whole->lat_of_row(row), whole->lon_of_col(col)));
    }
  }
  const ingest::RegionalSource source(std::move(r), holes);
  o.source = source.description();
  o.footprint = source.footprint();
  o.holes = source.holes();
  const BuiltForest built = build_forest(
      o, [&source](const Vec3& p) { return source.at(to_lat_lon(p)); }, {}, &source);
  if (!write_forest(path.string(), built.header, built.patches, &error)) {
    throw std::runtime_error(error);
  }
}

// The same, opened and the file removed.
inline std::unique_ptr<ForestService> open_etopo60_forest(BuildOptions o,
                                                          const std::filesystem::path& path) {
  write_etopo60_forest(o, path);
  std::string error;
  std::unique_ptr<ForestService> s = ForestService::open(path.string(), &error);
  std::filesystem::remove(path);
  if (!s) throw std::runtime_error(error);
  return s;
}

}  // namespace spherelet
