#pragma once

// A Raster's own samples as the source that bounds are measured against (source_bound.h): one row
// per raster row, each sample at its centre with the raster's value there, weighted by the area it
// stands for (cos latitude on a longitude/latitude grid).

#include <vector>

#include "spherelet/core/source_bound.h"
#include "spherelet/ingest/raster.h"

namespace spherelet::ingest {

class RasterSamples final : public SourceSamples {
 public:
  // REQUIRES: the raster outlives this.
  explicit RasterSamples(const Raster& raster) : raster_(&raster) {}

  size_t row_count() const override { return static_cast<size_t>(raster_->height); }
  void row(size_t r, std::vector<SourceSample>& out, double& weight) const override;

 private:
  const Raster* raster_;
};

}  // namespace spherelet::ingest
