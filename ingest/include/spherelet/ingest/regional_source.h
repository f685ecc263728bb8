#pragma once

// RegionalSource: a raster that covers part of the sphere, as the source of a regional forest
// (docs/design.md, "Regional forests"). The wavelet transform needs a value at every vertex of the
// sphere, and what it is given outside the raster is never served (the forest's footprint,
// format 6, cuts every answer there). So outside, the value continues the raster's nearest edge
// and fades, by a smoothstep of the distance over `margin` degrees, to the raster's mean: the
// transform sees no step at the edge (a step would refine every triangle along it to the deepest
// level) and only a constant farther out, whose gammas vanish.
//
// - The footprint: the box of the raster's sample centres (sample_extent), where its bilinear
//   surface has data on both sides of every point; inside it the value is RasterSampler's.
// - The samples the bounds hold against (source_bound.h) are the raster's own (RasterSamples)
//   but its holes: none outside, so nothing outside is refined.
// - NODATA holes: the raster comes filled from their rims (load_raster's default), for the
//   transform, with a flag per sample saying which were holes; they are no source, and the
//   hole mask (hole_mask.h) tells the service to answer null there.
// - The nearest edge point clamps latitude and, outside the longitudes, takes the nearer edge
//   meridian; beyond the margin the two meet at the mean, so the value is continuous everywhere
//   but at a pole the box comes within the margin of (a raster that reaches a pole should wrap).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "spherelet/core/hole_mask.h"
#include "spherelet/core/region.h"
#include "spherelet/core/source_bound.h"
#include "spherelet/core/sphere.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"
#include "spherelet/ingest/raster_samples.h"

namespace spherelet::ingest {

// The box of the raster's sample centres, longitudes in [-180, 180] (west > east across the
// antimeridian; all of them if it wraps), latitudes to a pole its rows reach (raster_sampler.h).
LatLonBox sample_extent(const Raster& raster, const RasterSampler& sampler);

class RegionalSource final : public SourceSamples {
 public:
  // `holes`: one flag per sample of `raster` (row-major), true where the file had none; empty
  // for a raster without holes. Throws std::invalid_argument, naming the raster, when it covers
  // the whole sphere (a global forest is built instead), has fewer than 2 x 2 samples, or the
  // flags do not match it.
  explicit RegionalSource(Raster raster, const std::vector<bool>& holes = {});
  RegionalSource(const RegionalSource&) = delete;
  RegionalSource& operator=(const RegionalSource&) = delete;

  // The raster's value inside the footprint, the faded edge outside.
  double at(LatLon p) const;

  const Raster& raster() const { return raster_; }
  const LatLonBox& footprint() const { return footprint_; }
  double margin() const { return margin_; }  // degrees
  double mean() const { return mean_; }
  // The raster's holes, none when it had none.
  const std::optional<HoleMask>& holes() const { return mask_; }
  std::string description() const;

  // SourceSamples: the raster's own samples.
  size_t row_count() const override { return samples_.row_count(); }
  void row(size_t r, std::vector<SourceSample>& out, double& weight) const override;

 private:
  // The raster's bilinear value at fractional row and column, each clamped to the raster.
  double clamped(double row, double col) const;

  Raster raster_;
  RasterSampler sampler_;
  RasterSamples samples_;
  std::optional<HoleMask> mask_;
  LatLonBox footprint_;
  double margin_ = 0, mean_ = 0;
};

}  // namespace spherelet::ingest
