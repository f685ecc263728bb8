#include "spherelet/ingest/regional_source.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace spherelet::ingest {
namespace {

// Degrees into [-180, 180): a western edge on the antimeridian is -180.
double wrap_lon(double lon) {
  const double w = std::fmod(lon + 180, 360);
  return (w < 0 ? w + 360 : w) - 180;
}

// The angle between two points, in degrees (atan2 of |a x b| and a . b: exact near 0).
double angle(LatLon a, LatLon b) {
  const Vec3 u = to_unit_vector(a), v = to_unit_vector(b);
  return std::atan2(norm(cross(u, v)), dot(u, v)) / kDegree;
}

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// The raster, refused before a sampler is made of it when it has fewer than 2 x 2 samples.
Raster checked(Raster r) {
  if (r.width < 2 || r.height < 2)
    throw std::invalid_argument(r.description + ": a regional raster needs 2 x 2 samples");
  return r;
}

}  // namespace

LatLonBox sample_extent(const Raster& r, const RasterSampler& sampler) {
  LatLonBox box;
  if (!r.wraps) {
    box.west = wrap_lon(r.lon0);
    box.east = wrap_lon(r.lon_of_col(r.width - 1));
    if (box.east == -180) box.east = 180;  // an eastern edge on the antimeridian
  }
  const double first = r.lat0, last = r.lat_of_row(r.height - 1);
  box.north = sampler.reaches_north() ? 90 : std::min(90.0, std::max(first, last));
  box.south = sampler.reaches_south() ? -90 : std::max(-90.0, std::min(first, last));
  return box;
}

RegionalSource::RegionalSource(Raster raster, const std::vector<bool>& holes)
    : raster_(checked(std::move(raster))), sampler_(raster_), samples_(raster_) {
  if (!holes.empty() && holes.size() != raster_.values.size())
    throw std::invalid_argument(raster_.description + ": its hole flags do not match its samples");
  if (std::find(holes.begin(), holes.end(), true) != holes.end()) {
    mask_ = HoleMask(
        {raster_.lon0, raster_.lat0, raster_.dlon, raster_.dlat, raster_.width, raster_.height},
        holes);
  }
  if (sampler_.global())
    throw std::invalid_argument(raster_.description + " covers the whole sphere");
  footprint_ = sample_extent(raster_, sampler_);
  mean_ = std::accumulate(raster_.values.begin(), raster_.values.end(), 0.0) /
          static_cast<double>(raster_.values.size());
  // A quarter of the footprint's larger side, and at least four samples: wide enough that the
  // fade is smooth at the forest's coarse levels, narrow enough that little beyond it is not zero.
  // A band round the whole parallel is measured by its latitudes alone, and no margin reaches a
  // pole the raster does not (so that the pole's value is the mean, whatever the meridian).
  const double wide = raster_.wraps ? 0 : std::abs(raster_.dlon) * (raster_.width - 1);
  const double tall = std::abs(raster_.dlat) * (raster_.height - 1);
  margin_ = std::max(0.25 * std::max(wide, tall),
                     4 * std::max(std::abs(raster_.dlon), std::abs(raster_.dlat)));
  for (double gap : {footprint_.north < 90 ? 90 - footprint_.north : 180.0,
                     footprint_.south > -90 ? footprint_.south + 90 : 180.0})
    margin_ = std::min(margin_, gap);
}

double RegionalSource::clamped(double row, double col) const {
  const Raster& r = raster_;
  row = std::clamp(row, 0.0, static_cast<double>(r.height - 1));
  col = std::clamp(col, 0.0, static_cast<double>(r.width - 1));
  const int r0 = std::min(static_cast<int>(row), r.height - 2);
  const int c0 = std::min(static_cast<int>(col), r.width - 2);
  const double s = row - r0, t = col - c0;
  return (1 - s) * ((1 - t) * r.at(r0, c0) + t * r.at(r0, c0 + 1)) +
         s * ((1 - t) * r.at(r0 + 1, c0) + t * r.at(r0 + 1, c0 + 1));
}

double RegionalSource::at(LatLon p) const {
  if (const auto v = sampler_.at(p)) return *v;
  const Raster& r = raster_;
  // The nearest point of the footprint: latitude clamped (to a pole the rows reach, where the
  // sampler blends into the pole's value); longitude kept if within the columns, else that of
  // the nearer edge meridian.
  const double lat = std::clamp(p.lat, footprint_.south, footprint_.north);
  double col = 0;
  double edge = 0, distance = 0;
  auto value = [&](LatLon q, double c) {
    // On the box's edge the sampler answers (a wrapping raster's columns wrap there); the clamped
    // read only catches a point that round-off put a hair outside.
    return sampler_.at(q).value_or(clamped((q.lat - r.lat0) / r.dlat, c));
  };
  const double span = r.wraps ? 360 : r.dlon * (r.width - 1);
  const double east_of_west = std::fmod(std::fmod(p.lon - r.lon0, 360.0) + 360, 360.0);
  if (r.wraps || east_of_west <= span) {
    col = r.wraps ? 0 : east_of_west / r.dlon;
    const LatLon q{lat, p.lon};
    edge = value(q, col);
    distance = angle(p, q);
  } else {
    // In the gap between the east edge and the west one: the two edges' values blended across
    // it, so that no meridian of the gap has a step, however narrow the gap is.
    const LatLon east{lat, r.lon_of_col(r.width - 1)}, west{lat, r.lon0};
    const double t = smoothstep((east_of_west - span) / (360 - span));
    edge = (1 - t) * value(east, r.width - 1) + t * value(west, 0);
    distance = std::min(angle(p, east), angle(p, west));
  }
  return mean_ + (edge - mean_) * smoothstep(1 - distance / margin_);
}

void RegionalSource::row(size_t r, std::vector<SourceSample>& out, double& weight) const {
  samples_.row(r, out, weight);
  if (!mask_) return;
  // The row's samples but its hole ranges (sorted, disjoint), in order.
  size_t kept = 0, c = 0;
  for (const auto& [begin, end] : mask_->row(static_cast<int>(r))) {
    for (; c < begin; ++c) out[kept++] = out[c];
    c = end;
  }
  for (; c < out.size(); ++c) out[kept++] = out[c];
  out.resize(kept);
}

std::string RegionalSource::description() const {
  char box[160];
  std::snprintf(box, sizeof box, "; regional: footprint %g,%g,%g,%g (west,south,east,north)",
                footprint_.west, footprint_.south, footprint_.east, footprint_.north);
  std::string text = raster_.description + box;
  if (mask_) {
    text += "; " + std::to_string(mask_->hole_count()) + " samples in NODATA holes, answered null";
  }
  return text;
}

}  // namespace spherelet::ingest
