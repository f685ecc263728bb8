#include "spherelet/ingest/raster_sampler.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

namespace spherelet::ingest {
namespace {

double row_mean(const Raster& r, int row) {
  const double* first = &r.values[static_cast<size_t>(row) * r.width];
  return std::accumulate(first, first + r.width, 0.0) / r.width;
}

}  // namespace

RasterSampler::RasterSampler(const Raster& raster) : raster_(&raster) {
  assert(raster.width >= 2 && raster.height >= 2);
  // The outermost row towards each pole, and whether its cells reach the pole.
  const bool north_first = raster.dlat < 0;
  north_row_ = north_first ? 0 : raster.height - 1;
  south_row_ = north_first ? raster.height - 1 : 0;
  // A tenth of a sample of slack, as the loader allows for float32 coordinates.
  const double half = 0.6 * std::abs(raster.dlat);
  reaches_north_ = raster.lat_of_row(north_row_) + half >= 90;
  reaches_south_ = raster.lat_of_row(south_row_) - half <= -90;
  north_pole_ = row_mean(raster, north_row_);
  south_pole_ = row_mean(raster, south_row_);
}

// Linear interpolation along one row at fractional column `col`, wrapping if the raster does.
double RasterSampler::row_value(int row, double col) const {
  const Raster& r = *raster_;
  const double c0 = std::floor(col);
  const double t = col - c0;
  int a = static_cast<int>(c0);
  int b = a + 1;
  if (r.wraps) {
    a %= r.width;
    b %= r.width;
  } else if (b >= r.width) {
    b = r.width - 1;
  }
  return (1 - t) * r.at(row, a) + t * r.at(row, b);
}

std::optional<double> RasterSampler::at(LatLon p) const {
  const Raster& r = *raster_;
  if (!std::isfinite(p.lat) || !std::isfinite(p.lon) || std::abs(p.lat) > 90) return std::nullopt;
  // Longitudes are ambiguous by whole turns: take the one at or east of the first column.
  double lon = std::fmod(p.lon - r.lon0, 360.0);
  if (lon < 0) lon += 360;
  double col = lon / r.dlon;
  if (r.wraps) {
    col = std::fmod(col, r.width);
    if (col < 0) col += r.width;
  } else if (col < -1e-9 || col > r.width - 1 + 1e-9) {
    return std::nullopt;
  } else {
    col = std::clamp(col, 0.0, static_cast<double>(r.width - 1));
  }
  const double lat_north = r.lat_of_row(north_row_), lat_south = r.lat_of_row(south_row_);
  // Beyond the outermost rows: blend into the pole's single value, so that every meridian arrives
  // at the same number.
  if (p.lat > lat_north) {
    if (!reaches_north_) return std::nullopt;
    const double t = lat_north < 90 ? (p.lat - lat_north) / (90 - lat_north) : 1.0;
    return (1 - t) * row_value(north_row_, col) + t * north_pole_;
  }
  if (p.lat < lat_south) {
    if (!reaches_south_) return std::nullopt;
    const double t = lat_south > -90 ? (lat_south - p.lat) / (lat_south + 90) : 1.0;
    return (1 - t) * row_value(south_row_, col) + t * south_pole_;
  }
  const double row = (p.lat - r.lat0) / r.dlat;
  const double r0 = std::floor(row);
  const double t = row - r0;
  const int a = static_cast<int>(r0);
  const int b = std::min(a + 1, r.height - 1);
  return (1 - t) * row_value(a, col) + t * row_value(b, col);
}

}  // namespace spherelet::ingest
