#pragma once

// RasterLayers: finer regional rasters drawn over a global one, as one source (docs/design.md,
// "Several rasters"): a 1" survey over ETOPO5, say. Where a finer raster has data it wins; where it
// has none (beyond its extent, in its NODATA holes) what lies beneath shows; between the two it is
// feathered, so that the source is continuous and the forest has no seam to chase down to its
// deepest level.
//
// - Order: the base (which must cover the sphere) at the bottom, then the overlays from the
//   coarsest to the finest, so that the finer wins where two overlap (of two as fine, the later).
//   An overlay coarser than the base is refused: it would show nowhere.
// - The weight of overlay k: per sample, w = s((d - 1) / F), s(t) = 3t^2 - 2t^3 clamped to
//   [0, 1], d the chessboard distance in samples to the nearest sample it lacks (a hole, or beyond
//   its edge, but not beyond a pole that its columns, round the whole parallel, reach), F the
//   feather: one cell of the base, in samples of k (at most a quarter of its narrower side, so
//   that its middle wins outright). So w is 0 on its outermost ring (but at such a pole) and around
//   its holes, 1 from F + 1 samples in.
// - The surface: v_0 = the base's bilinear surface (raster_sampler.h), v_k = (1 - W_k) v_{k-1} +
//   (wo)_k, with W_k and (wo)_k the bilinear surfaces of w and of w times the overlay's value,
//   both 0 where the overlay does not reach. Continuous since every w vanishes at the edges of
//   what it covers; at a sample of k whose w is 1, exactly k's own value.
// - The samples the bounds hold against (source_bound.h): every sample of every layer, with the
//   surface's value there, but those an overlay drawn over it reaches (W_j > 0 for a finer j) and
//   an overlay's own with w = 0. So where an overlay wins, its samples are the source; where it is
//   feathered, its samples with the blend; elsewhere the base's. Each row weighs its cells' area
//   (cos latitude times the layer's cell area over the base's).

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "spherelet/core/source_bound.h"
#include "spherelet/core/sphere.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"

namespace spherelet::ingest {

class RasterLayers final : public SourceSamples {
 public:
  // What one overlay became, for reports.
  struct OverlayInfo {
    std::string description;
    int feather = 0;                                  // F, in the overlay's samples
    size_t winning = 0;                               // its samples with w = 1
    double west = 0, south = 0, east = 0, north = 0;  // its sample centres' extent, degrees
  };

  // Throws std::invalid_argument, naming the raster, when the base does not cover the sphere, an
  // overlay is coarser than the base or smaller than 3 x 3 samples, or lies on another body.
  RasterLayers(Raster base, std::vector<Raster> overlays);
  ~RasterLayers() override;
  RasterLayers(const RasterLayers&) = delete;
  RasterLayers& operator=(const RasterLayers&) = delete;

  // The layered surface at p: the base's value with each overlay's drawn over it, in order.
  double at(LatLon p) const;

  const Raster& base() const { return base_; }
  const std::vector<OverlayInfo>& overlays() const { return info_; }
  // The base's description, then each overlay's with its feather.
  std::string description() const;

  // SourceSamples: the base's rows, then each overlay's in order.
  size_t row_count() const override { return rows_.back(); }
  void row(size_t r, std::vector<SourceSample>& out, double& weight) const override;

 private:
  struct Overlay;
  // The value at p of the layers up to and including overlay `last` (-1: the base alone).
  double up_to(LatLon p, int last) const;
  // Whether an overlay after `layer` (0: the base) reaches p.
  bool covered_above(LatLon p, size_t layer) const;

  Raster base_;
  RasterSampler base_sampler_;
  std::vector<std::unique_ptr<Overlay>> overlays_;
  std::vector<OverlayInfo> info_;
  std::vector<size_t> rows_;  // rows_[k]: the first row of layer k (0: the base); last: the total
};

}  // namespace spherelet::ingest
