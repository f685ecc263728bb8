#pragma once

// A raster as GDAL reads it, nothing of spherelet's ingest: the tests' independent reference for
// what the source is (its samples and their bilinear surface).

#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "spherelet/core/sphere.h"

namespace spherelet::testing_gdal {

// The raster as GDAL reads it, nothing of spherelet's ingest: sample centres from the
// geotransform, rows and columns as stored (a repeated 360-degree column included).
struct Grid {
  int width = 0, height = 0;
  double gt[6] = {};
  std::vector<double> value;
  double lon(int col) const { return gt[0] + (col + 0.5) * gt[1]; }
  double lat(int row) const { return gt[3] + (row + 0.5) * gt[5]; }
  double at(int row, int col) const { return value[static_cast<size_t>(row) * width + col]; }

  // Bilinear between the four samples around (lat, lon), longitudes wrapping; nullopt beyond the
  // outermost rows (the poles' caps, where the build's sampler blends in each pole's mean).
  std::optional<double> bilinear(LatLon p) const {
    const double y = (p.lat - lat(0)) / gt[5];
    if (y < 0 || y > height - 1) return std::nullopt;
    const int columns = std::abs(lon(width - 1) - lon(0) - 360) < gt[1] / 2 ? width - 1 : width;
    double x = std::fmod((p.lon - lon(0)) / gt[1], columns);
    if (x < 0) x += columns;
    const int r = std::min(static_cast<int>(y), height - 2), c = static_cast<int>(x) % columns;
    const double fy = y - r, fx = x - std::floor(x);
    const int c1 = (c + 1) % columns;
    return (1 - fy) * ((1 - fx) * at(r, c) + fx * at(r, c1)) +
           fy * ((1 - fx) * at(r + 1, c) + fx * at(r + 1, c1));
  }
};

inline Grid read_with_gdal(const std::string& name) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset> d(static_cast<GDALDataset*>(GDALOpen(name.c_str(), GA_ReadOnly)));
  EXPECT_TRUE(d) << name;
  Grid g;
  g.width = d->GetRasterXSize();
  g.height = d->GetRasterYSize();
  EXPECT_EQ(d->GetGeoTransform(g.gt), CE_None);
  g.value.resize(static_cast<size_t>(g.width) * g.height);
  EXPECT_EQ(d->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, g.width, g.height, g.value.data(), g.width,
                                          g.height, GDT_Float64, 0, 0),
            CE_None);
  return g;
}

}  // namespace spherelet::testing_gdal
