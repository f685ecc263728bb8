#pragma once

// A planetary raster read through GDAL, normalised for sampling on the sphere (issue 3, "Ingest"):
// geographic coordinates (anything else is reprojected to its own body's longitude/latitude,
// body.h), sample
// centres on a regular lon/lat grid, NODATA and fill values filled (or kept as holes), a duplicated
// 360-degree column dropped. Sampling lives in raster_sampler.h.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "spherelet/ingest/body.h"

namespace spherelet::ingest {

struct Raster {
  int width = 0, height = 0;
  // Centre of sample (row 0, column 0) and the spacing between centres, in degrees. Rows run
  // north to south (dlat < 0) or south to north (dlat > 0) as the file has them.
  double lon0 = 0, lat0 = 0, dlon = 0, dlat = 0;
  // Row-major, height x width: every sample valid, or NaN where the file has none when loaded
  // with LoadOptions::keep_holes.
  std::vector<double> values;
  bool wraps = false;        // the columns cover all 360 degrees of longitude
  size_t filled = 0;         // NODATA samples that were filled from their neighbours
  size_t missing = 0;        // NODATA samples left as NaN (LoadOptions::keep_holes)
  std::string description;   // file, driver, size, CRS handling, units
  std::optional<Body> body;  // from the CRS's ellipsoid; none without a CRS (or its axes)

  double at(int row, int col) const { return values[static_cast<size_t>(row) * width + col]; }
  double lat_of_row(int row) const { return lat0 + row * dlat; }
  double lon_of_col(int col) const { return lon0 + col * dlon; }
};

struct LoadOptions {
  // Leave the samples the file marks missing as NaN instead of filling them from their rims: for a
  // raster drawn over another (raster_layers.h), where a hole shows what lies beneath.
  bool keep_holes = false;
};

// Opens `path` (any GDAL dataset name, e.g. NETCDF:"file.cdf":ROSE) and reads its first band.
// Returns nullopt with one clear sentence in *error when the file is not a raster, has no
// geotransform, cannot be brought to geographic coordinates, or holds no valid sample. GDAL's own
// messages never reach stderr.
std::optional<Raster> load_raster(const std::string& path, std::string* error,
                                  const LoadOptions& options = {});

// Fills the NaN samples of a raster loaded with keep_holes from their rims, as load_raster fills
// NODATA without it (missing becomes filled): for a regional raster, whose holes the forest keeps
// (regional_source.h) but whose transform needs a value everywhere. False with one sentence in
// *error if GDAL's fill fails.
bool fill_holes(Raster& raster, std::string* error);

}  // namespace spherelet::ingest

namespace spherelet::ingest {

// Half the resolution in both directions, keeping the raster's extent: an even number of samples
// is averaged in pairs (pixel-registered cells, whose new centres fall between the old), an odd
// number keeps every second sample after a [1/4 1/2 1/4] tent (grid-registered, ends kept, so a
// pole row stays on its pole). The paper resampled ETOPO5 to 10 arc minutes before expanding it
// (section 5.1). Throws std::invalid_argument for a wrapping raster with an odd number of
// columns and for a result smaller than 2 x 2.
Raster halve_resolution(const Raster& r);

}  // namespace spherelet::ingest
