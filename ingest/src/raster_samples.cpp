#include "spherelet/ingest/raster_samples.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace spherelet::ingest {

void RasterSamples::row(size_t r, std::vector<SourceSample>& out, double& weight) const {
  const int row = static_cast<int>(r);
  const double lat = raster_->lat_of_row(row);
  weight = std::max(0.0, std::cos(lat * std::numbers::pi / 180));
  out.resize(static_cast<size_t>(raster_->width));
  for (int col = 0; col < raster_->width; ++col) {
    out[static_cast<size_t>(col)] = {{lat, raster_->lon_of_col(col)}, raster_->at(row, col)};
  }
}

}  // namespace spherelet::ingest
