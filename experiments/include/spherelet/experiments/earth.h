#pragma once

// Section 5.1 and Figure 11 (left): ETOPO5 expanded from a base shape to a level with every basis,
// thresholded at 2^-i, i = 0..17; the paper's setting is the tetrahedron to level 9, where it
// reports 7,200 coefficients for 7 % relative l1 error and 119,000 for 2 %. Figure 11 (middle):
// the deep-refinement oracle of section 4.3 from the same shape one level deeper, with the
// paper's 2^-9 -> 4,616 coefficients in 27 MB and 2^-10 -> 10,287 in 43 MB (lifted Butterfly).

#include <string>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/deep_refinement.h"
#include "spherelet/experiments/compression_curve.h"

namespace spherelet::experiments {

inline constexpr const char* kEtopo5 = "NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE";

struct EarthOptions {
  std::string raster = kEtopo5;
  ShapeKind shape = ShapeKind::kTetrahedron;
  int level = 9;             // of the expansion; errors are measured at level + 1
  std::vector<Basis> bases;  // empty: the paper's eight (all but Lazy)
  int max_exponent = 17;
  // The dense curves' and pictures' rule, lifting integrals, sampling and threshold scale
  // (compression_curve.h); the threshold scale applies to the oracle's thresholds too.
  CurveOptions curve;
  // As the paper, halve ETOPO5's resolution to 10 arc minutes first (ingest::halve_resolution).
  bool halve_resolution = true;
  // Figure 12: Butterfly expansions with about these many coefficients, drawn as maps.
  std::vector<size_t> picture_coefficients = {15000, 190000};
  int picture_width = 1440;  // equirectangular, height = width / 2
  // Figure 11 (middle): the deep-refinement oracle to this level (0: not run) for each of
  // deep_bases at 2^-i, i = 0..deep_max_exponent, its errors measured at deep_level + 1 as the
  // dense curves' are at level + 1; section 5's range is the raster's max - min. The oracle
  // samples f at the vertices it keeps, down to deep_level, and lifts with the paper's rule at
  // each vertex's finest present level (deep_refinement.h; curve.lifting does not reach it).
  int deep_level = 0;
  std::vector<Basis> deep_bases = {Basis::kLiftedButterfly};
  int deep_max_exponent = 12;
  int lifting_depth = 2;  // DeepRefinementOptions::lifting_depth (0: the paper's procedure)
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
  struct DeepPoint {
    CurvePoint point;  // kept coefficients (ThresholdCount::kept) and errors
    DeepRefinementStats stats;
    double seconds = 0;  // the oracle's wall time
  };
  std::vector<DeepPoint> deep;
  size_t raster_bytes = 0;  // the samples the oracle reads (the paper counts its data set)
};

// CSV of the deep-refinement points, with a `curve` column for the plot ("BASIS oracle to level
// D") and the dense curves of the same bases beside them ("BASIS dense to level L from level-S
// samples", S = L + 1 or L as options.curve.sampling says, then " (local lifting)" when the
// dense curve lifted with the local rule; no commas, the names are CSV fields): the columns of
// curves_csv, then oracle_bytes, visited, subdivided and seconds (empty for dense).
std::string deep_refinement_csv(const EarthResult& result, const EarthOptions& options);

// The expansion's values on an equirectangular grid of pixel centres, rows north to south.
std::vector<float> render_equirectangular(const GeodesicForest& forest, Basis basis,
                                          std::span<const double> lambda, int width, int height);

// Throws std::runtime_error with one clear sentence when the raster cannot be used (not
// readable, not global).
EarthResult run_earth(const EarthOptions& options);

}  // namespace spherelet::experiments
