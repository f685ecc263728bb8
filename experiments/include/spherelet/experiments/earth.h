#pragma once

// Section 5.1 and Figure 11 (left): ETOPO5 expanded from a base shape to a level with every basis,
// thresholded at 2^-i, i = 0..17; the paper's setting is the tetrahedron to level 9, where it
// reports 7,200 coefficients for 7 % relative l1 error and 119,000 for 2 %.

#include <string>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/experiments/compression_curve.h"

namespace spherelet::experiments {

inline constexpr const char* kEtopo5 = "NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE";

struct EarthOptions {
  std::string raster = kEtopo5;
  ShapeKind shape = ShapeKind::kTetrahedron;
  int level = 9;             // of the expansion; errors are measured at level + 1
  std::vector<Basis> bases;  // empty: the paper's eight (all but Lazy)
  int max_exponent = 17;
  // As the paper, halve ETOPO5's resolution to 10 arc minutes first (ingest::halve_resolution).
  bool halve_resolution = true;
  // Figure 12: Butterfly expansions with about these many coefficients, drawn as maps.
  std::vector<size_t> picture_coefficients = {15000, 190000};
  int picture_width = 1440;  // equirectangular, height = width / 2
};

struct EarthResult {
  std::string raster;  // what was read
  std::vector<CurvePoint> points;
  struct Row {
    Basis basis;
    double at_7_percent = 0, at_2_percent = 0;  // coefficients needed, interpolated
  };
  std::vector<Row> rows;
  struct Picture {
    CurvePoint point;  // coefficients kept and the error, as for the curves
    int width = 0, height = 0;
    std::vector<float> metres;  // rows north to south, pixel centres
  };
  std::vector<Picture> pictures;
};

// The expansion's values on an equirectangular grid of pixel centres, rows north to south.
std::vector<float> render_equirectangular(const GeodesicForest& forest, Basis basis,
                                          std::span<const double> lambda, int width, int height);

// Throws std::runtime_error with one clear sentence when the raster cannot be used (not
// readable, not global).
EarthResult run_earth(const EarthOptions& options);

}  // namespace spherelet::experiments
