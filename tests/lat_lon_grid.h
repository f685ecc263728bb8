#pragma once

// A synthetic raster for the tests of the refinement below the base level: a node every `step`
// degrees on a latitude/longitude grid (rows from the north pole), as SourceSamples, with the
// test's own bilinear surface between the nodes (an independent reference, not the ingest's), and
// the relief with a cliff that several tests refine against.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <numbers>
#include <vector>

#include "spherelet/core/source_bound.h"
#include "spherelet/core/sphere.h"

namespace spherelet::testing_grid {

inline constexpr double kDegree = std::numbers::pi / 180;

class Grid final : public SourceSamples {
 public:
  Grid(double step, const std::function<double(double, double)>& height)
      : step_(step),
        rows_(static_cast<size_t>(std::lround(180 / step)) + 1),
        cols_(static_cast<size_t>(std::lround(360 / step))) {
    value_.resize(rows_ * cols_);
    for (size_t i = 0; i < rows_; ++i)
      for (size_t k = 0; k < cols_; ++k) value_[i * cols_ + k] = height(lat(i), lon(k));
  }
  size_t row_count() const override { return rows_; }
  // Every sample, row after row.
  std::vector<SourceSample> all() const {
    std::vector<SourceSample> out, one;
    for (size_t r = 0; r < rows_; ++r) {
      double w = 0;
      row(r, one, w);
      out.insert(out.end(), one.begin(), one.end());
    }
    return out;
  }
  void row(size_t r, std::vector<SourceSample>& out, double& weight) const override {
    out.clear();
    for (size_t k = 0; k < cols_; ++k) out.push_back({{lat(r), lon(k)}, value_[r * cols_ + k]});
    weight = std::cos(lat(r) * kDegree);
  }
  double bilinear(LatLon p) const {
    const double t = std::clamp((90 - p.lat) / step_, 0.0, static_cast<double>(rows_ - 1));
    const size_t i = std::min(static_cast<size_t>(t), rows_ - 2);
    double u = (p.lon + 180) / step_;
    u -= std::floor(u / static_cast<double>(cols_)) * static_cast<double>(cols_);
    const size_t k = std::min(static_cast<size_t>(u), cols_ - 1), k1 = (k + 1) % cols_;
    const double a = t - static_cast<double>(i), b = u - static_cast<double>(k);
    auto at = [&](size_t r, size_t c) { return value_[r * cols_ + c]; };
    return (1 - a) * ((1 - b) * at(i, k) + b * at(i, k1)) +
           a * ((1 - b) * at(i + 1, k) + b * at(i + 1, k1));
  }

 private:
  double lat(size_t i) const { return 90 - step_ * static_cast<double>(i); }
  double lon(size_t k) const { return -180 + step_ * static_cast<double>(k); }
  double step_;
  size_t rows_, cols_;
  std::vector<double> value_;
};

// Gentle relief everywhere (a few metres of curvature on a level-4 face) and a 1,500 m cliff
// around a box 40 degrees wide on the equator.
inline double cliff(double lat, double lon) {
  const bool up = std::abs(lat) < 20 && lon > 0 && lon < 40;
  return 200 * std::sin(2 * lat * kDegree) + (up ? 1500 : 0);
}

}  // namespace spherelet::testing_grid
