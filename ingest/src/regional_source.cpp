#include "spherelet/ingest/regional_source.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace spherelet::ingest {
namespace {

// Degrees into [-180, 180], keeping 180 itself (an eastern edge on the antimeridian).
double wrap_lon(double lon) {
  const double w = std::fmod(lon + 180, 360);
  const double x = (w < 0 ? w + 360 : w) - 180;
  return x == -180 && lon > 0 ? 180 : x;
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
  }
  const double first = r.lat0, last = r.lat_of_row(r.height - 1);
  box.north = sampler.reaches_north() ? 90 : std::min(90.0, std::max(first, last));
  box.south = sampler.reaches_south() ? -90 : std::max(-90.0, std::min(first, last));
  return box;
}

RegionalSource::RegionalSource(Raster raster)
    : raster_(checked(std::move(raster))), sampler_(raster_), samples_(raster_) {
  if (sampler_.global())
    throw std::invalid_argument(raster_.description + " covers the whole sphere");
  footprint_ = sample_extent(raster_, sampler_);
  mean_ = std::accumulate(raster_.values.begin(), raster_.values.end(), 0.0) /
          static_cast<double>(raster_.values.size());
  // A quarter of the footprint's larger side, and at least four samples: wide enough that the
  // fade is smooth at the forest's coarse levels, narrow enough that little beyond it is not zero.
  const double wide = raster_.wraps ? 360 : std::abs(raster_.dlon) * (raster_.width - 1);
  const double tall = std::abs(raster_.dlat) * (raster_.height - 1);
  margin_ = std::max(0.25 * std::max(wide, tall),
                     4 * std::max(std::abs(raster_.dlon), std::abs(raster_.dlat)));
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
  // The nearest point of the sample centres' box: latitude clamped; longitude kept if within the
  // columns, else the nearer edge meridian.
  const double lat_lo = std::min(r.lat0, r.lat_of_row(r.height - 1));
  const double lat_hi = std::max(r.lat0, r.lat_of_row(r.height - 1));
  LatLon q{std::clamp(p.lat, lat_lo, lat_hi), p.lon};
  double col = 0;
  if (!r.wraps) {
    const double span = r.dlon * (r.width - 1);
    const double east_of_west = std::fmod(std::fmod(p.lon - r.lon0, 360.0) + 360, 360.0);
    if (east_of_west <= span) {
      col = east_of_west / r.dlon;
    } else if (east_of_west - span < 360 - east_of_west) {
      col = r.width - 1;
      q.lon = r.lon_of_col(r.width - 1);
    } else {
      q.lon = r.lon0;
    }
  }
  // On the box's edge the sampler answers (a wrapping raster's columns wrap there); the clamped
  // read only catches a point that round-off put a hair outside.
  const double edge = sampler_.at(q).value_or(clamped((q.lat - r.lat0) / r.dlat, col));
  return mean_ + (edge - mean_) * smoothstep(1 - angle(p, q) / margin_);
}

std::string RegionalSource::description() const {
  char box[160];
  std::snprintf(box, sizeof box, "; regional: footprint %g,%g,%g,%g (west,south,east,north)",
                footprint_.west, footprint_.south, footprint_.east, footprint_.north);
  return raster_.description + box;
}

}  // namespace spherelet::ingest
