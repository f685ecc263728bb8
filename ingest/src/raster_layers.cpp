#include "spherelet/ingest/raster_layers.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace spherelet::ingest {
namespace {

double cell_area(const Raster& r) {
  return std::abs(r.dlon * r.dlat);
}

// Whether a's cells are larger than b's: by more than files with float32 coordinates are off
// (1/12 is 0.083334105 in ETOPO5's, a relative 1e-5), so that two grids of one spacing are as fine.
bool coarser(const Raster& a, const Raster& b) {
  return cell_area(a) > cell_area(b) * (1 + 1e-4);
}

// Chessboard distance, in samples, from each sample to the nearest one the raster lacks (a NaN, or
// beyond its edge; not beyond a pole its wrapping columns reach, and across their seam),
// capped at `cap`. The two sweeps of Rosenfeld and Pfaltz, each taking the four neighbours
// already swept; twice over for a raster that wraps, so that distances cross its seam.
std::vector<int> hole_distance(const Raster& r, int cap) {
  const int W = r.width, H = r.height;
  // Only a raster round the whole parallel goes on beyond its pole row: one that does not is a
  // wedge whose tip must fade like its sides, or the pole would have a value per meridian.
  const RasterSampler sampler(r);
  const bool north = r.wraps && sampler.reaches_north(), south = r.wraps && sampler.reaches_south();
  const bool first_is_north = r.dlat < 0;
  const int before_first = (first_is_north ? north : south) ? cap : 0;
  const int after_last = (first_is_north ? south : north) ? cap : 0;
  std::vector<int> d(static_cast<size_t>(W) * H);
  for (size_t i = 0; i < d.size(); ++i) d[i] = std::isnan(r.values[i]) ? 0 : cap;
  auto at = [&](int row, int col) {
    if (row < 0) return before_first;
    if (row >= H) return after_last;
    if (col < 0 || col >= W) {
      if (!r.wraps) return 0;
      col = (col + W) % W;
    }
    return d[static_cast<size_t>(row) * W + col];
  };
  auto relax = [&](int row, int col, int dr) {
    int& x = d[static_cast<size_t>(row) * W + col];
    const int n = std::min(
        {at(row, col - dr), at(row - dr, col - 1), at(row - dr, col), at(row - dr, col + 1)});
    x = std::min(x, n + 1);
  };
  for (int round = 0; round < (r.wraps ? 2 : 1); ++round) {
    for (int row = 0; row < H; ++row) {
      for (int col = 0; col < W; ++col) relax(row, col, 1);
    }
    for (int row = H; row-- > 0;) {
      for (int col = W; col-- > 0;) relax(row, col, -1);
    }
  }
  return d;
}

// The feather F of an overlay: one cell of the base in its samples, at least 1 and at most a
// quarter of its narrower side.
int feather_of(const Raster& overlay, const Raster& base) {
  const double cells = std::sqrt(cell_area(base) / cell_area(overlay));
  const int most = std::min(overlay.width, overlay.height) / 4;
  // Files with float32 coordinates are off in the sixth digit (1/12 is 0.083334105 in ETOPO5):
  // within a hundredth of a whole number of samples is that number.
  return std::max(1, std::min(static_cast<int>(std::ceil(cells - 0.01)), most));
}

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

void check_overlay(const Raster& o, const Raster& base, const std::string& name) {
  if (o.width < 3 || o.height < 3)
    throw std::invalid_argument(name + " is smaller than 3 x 3 samples: too small to draw over");
  if (coarser(o, base)) {
    throw std::invalid_argument(name + " is coarser than the raster beneath it (" +
                                base.description +
                                "): the finer raster wins where both have data, so it would show "
                                "nowhere");
  }
  if (o.body && base.body && o.body->name != base.body->name) {
    throw std::invalid_argument(name + " lies on " + o.body->name + ", the raster beneath on " +
                                base.body->name);
  }
}

}  // namespace

struct RasterLayers::Overlay {
  Raster weight, weighted;  // w and w times the value, on the overlay's grid
  RasterSampler w, wo;      // their bilinear surfaces, W_k and (wo)_k
  double area = 1;          // the overlay's cell area over the base's

  Overlay(Raster weight_in, Raster weighted_in, double area_in)
      : weight(std::move(weight_in)),
        weighted(std::move(weighted_in)),
        w(weight),
        wo(weighted),
        area(area_in) {}

  double weight_at(LatLon p) const { return w.at(p).value_or(0.0); }
};

RasterLayers::RasterLayers(Raster base, std::vector<Raster> overlays)
    : base_(std::move(base)), base_sampler_(base_) {
  if (!base_sampler_.global()) {
    throw std::invalid_argument(base_.description +
                                " does not cover the whole sphere: the raster beneath the "
                                "others must");
  }
  for (const Raster& o : overlays) check_overlay(o, base_, o.description);
  // Coarsest first, so that the finer is drawn later and wins; equal ones keep their order.
  std::stable_sort(overlays.begin(), overlays.end(),
                   [](const Raster& a, const Raster& b) { return coarser(a, b); });
  rows_.push_back(0);
  rows_.push_back(static_cast<size_t>(base_.height));
  for (Raster& o : overlays) {
    OverlayInfo info;
    info.description = o.description;
    info.feather = feather_of(o, base_);
    info.west = o.lon0;
    info.east = o.lon_of_col(o.width - 1);
    info.north = std::max(o.lat0, o.lat_of_row(o.height - 1));
    info.south = std::min(o.lat0, o.lat_of_row(o.height - 1));
    const std::vector<int> d = hole_distance(o, info.feather + 1);
    Raster weight = o;  // the geometry; values replaced below
    for (size_t i = 0; i < d.size(); ++i) {
      weight.values[i] = smoothstep((d[i] - 1.0) / info.feather);
      info.winning += weight.values[i] == 1.0;
      o.values[i] = weight.values[i] > 0 ? weight.values[i] * o.values[i] : 0.0;
    }
    rows_.push_back(rows_.back() + static_cast<size_t>(o.height));
    const double area = cell_area(o) / cell_area(base_);
    overlays_.push_back(std::make_unique<Overlay>(std::move(weight), std::move(o), area));
    info_.push_back(std::move(info));
  }
}

RasterLayers::~RasterLayers() = default;

double RasterLayers::up_to(LatLon p, int last) const {
  double v = *base_sampler_.at(p);
  for (int k = 0; k <= last; ++k) {
    const Overlay& o = *overlays_[static_cast<size_t>(k)];
    const double w = o.weight_at(p);
    if (w > 0) v = (1 - w) * v + o.wo.at(p).value_or(0.0);
  }
  return v;
}

double RasterLayers::at(LatLon p) const {
  return up_to(p, static_cast<int>(overlays_.size()) - 1);
}

bool RasterLayers::covered_above(LatLon p, size_t layer) const {
  for (size_t j = layer; j < overlays_.size(); ++j) {
    if (overlays_[j]->weight_at(p) > 0) return true;
  }
  return false;
}

std::string RasterLayers::description() const {
  std::string s = base_.description;
  for (const OverlayInfo& o : info_) {
    s += "; over it, " + o.description + " (feathered over " + std::to_string(o.feather) +
         " samples)";
  }
  return s;
}

void RasterLayers::row(size_t r, std::vector<SourceSample>& out, double& weight) const {
  const size_t layer =
      static_cast<size_t>(std::upper_bound(rows_.begin(), rows_.end(), r) - rows_.begin()) - 1;
  const int row = static_cast<int>(r - rows_[layer]);
  const Raster& grid = layer == 0 ? base_ : overlays_[layer - 1]->weight;
  const double lat = grid.lat_of_row(row);
  weight = std::max(0.0, std::cos(lat * std::numbers::pi / 180)) *
           (layer == 0 ? 1.0 : overlays_[layer - 1]->area);
  out.clear();
  for (int col = 0; col < grid.width; ++col) {
    const LatLon p{lat, grid.lon_of_col(col)};
    // An overlay's samples it does not draw (w = 0) are not its data; every sample is the
    // source only where nothing finer reaches.
    if (layer > 0 && grid.at(row, col) == 0) continue;
    if (covered_above(p, layer)) continue;
    // The base's own sample where it shows alone, as RasterSamples has it.
    const double v = layer == 0 ? base_.at(row, col) : up_to(p, static_cast<int>(layer) - 1);
    out.push_back({p, v});
  }
}

}  // namespace spherelet::ingest
