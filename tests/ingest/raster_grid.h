#pragma once

// In-memory rasters for the ingest tests that need no file.

#include <cmath>
#include <functional>

#include "spherelet/ingest/raster.h"

namespace spherelet::ingest {

// An in-memory pixel-registered grid of `width` x `height` samples spaced d degrees, its
// north-west corner at (north, west), each sample holding f(lat, lon) at its centre: what
// load_raster makes of such a file, without the file.
inline Raster grid_raster(double west, double north, double d, int width, int height,
                          const std::function<double(double, double)>& f) {
  Raster r;
  r.width = width;
  r.height = height;
  r.lon0 = west + d / 2;
  r.dlon = d;
  r.lat0 = north - d / 2;
  r.dlat = -d;
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col)
      r.values.push_back(f(r.lat_of_row(row), r.lon_of_col(col)));
  }
  r.wraps = std::abs(d * width - 360) < 1e-9;
  r.description = "grid";
  return r;
}

}  // namespace spherelet::ingest
