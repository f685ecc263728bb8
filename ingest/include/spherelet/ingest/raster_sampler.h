#pragma once

// Point values of a Raster anywhere on the sphere, for the vertex bases (their duals are Diracs):
// bilinear interpolation between the four surrounding sample centres, continuous across the
// antimeridian (for rasters that wrap) and at the poles, where the rows beyond the outermost
// sample blend linearly into the pole's value, the mean of that outermost row.

#include <optional>

#include "spherelet/core/sphere.h"
#include "spherelet/ingest/raster.h"

namespace spherelet::ingest {

class RasterSampler {
 public:
  // REQUIRES: raster outlives the sampler, raster.width >= 2, raster.height >= 2.
  explicit RasterSampler(const Raster& raster);

  // The interpolated value, or nullopt outside the raster's coverage (only for rasters that do
  // not wrap or do not reach a pole).
  std::optional<double> at(LatLon p) const;
  // Whether the raster's outermost row towards the north (south) pole reaches it (within a tenth
  // of a sample), so that the sampler answers up to the pole.
  bool reaches_north() const { return reaches_north_; }
  bool reaches_south() const { return reaches_south_; }
  // True when the raster covers the whole sphere.
  bool global() const { return raster_->wraps && reaches_north_ && reaches_south_; }

 private:
  double row_value(int row, double col) const;
  const Raster* raster_;
  double north_pole_ = 0, south_pole_ = 0;  // means of the outermost rows
  bool reaches_north_ = false, reaches_south_ = false;
  int north_row_ = 0, south_row_ = 0;
};

}  // namespace spherelet::ingest
