#include "spherelet/ingest/raster_samples.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace spherelet::ingest {
namespace {

// A 4 x 3 raster, rows north to south, with a value per sample that names its row and column.
Raster small_raster() {
  Raster r;
  r.width = 4;
  r.height = 3;
  r.lon0 = -135;
  r.dlon = 90;
  r.lat0 = 60;
  r.dlat = -60;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) r.values.push_back(10 * row + col);
  }
  r.wraps = true;
  return r;
}

TEST(RasterSamples, EveryRowIsTheRastersSamplesAtTheirCentresWeightedByCosLatitude) {
  const Raster r = small_raster();
  const RasterSamples samples(r);
  ASSERT_EQ(samples.row_count(), 3u);
  std::vector<SourceSample> row;
  double weight = -1;
  for (size_t k = 0; k < 3; ++k) {
    samples.row(k, row, weight);
    ASSERT_EQ(row.size(), 4u);
    const double lat = 60 - 60.0 * static_cast<double>(k);
    EXPECT_DOUBLE_EQ(weight, std::cos(lat * std::numbers::pi / 180));
    for (size_t c = 0; c < 4; ++c) {
      EXPECT_DOUBLE_EQ(row[c].at.lat, lat);
      EXPECT_DOUBLE_EQ(row[c].at.lon, -135 + 90.0 * static_cast<double>(c));
      EXPECT_EQ(row[c].value, 10.0 * static_cast<double>(k) + static_cast<double>(c));
    }
  }
}

TEST(RasterSamples, APoleRowWeighsNothingAndNeverLessThanZero) {
  Raster r = small_raster();
  r.lat0 = 90;
  r.dlat = -90;
  const RasterSamples samples(r);
  std::vector<SourceSample> row;
  double weight = -1;
  samples.row(0, row, weight);
  EXPECT_GE(weight, 0);
  EXPECT_LT(weight, 1e-15);
  samples.row(1, row, weight);
  EXPECT_DOUBLE_EQ(weight, 1);
}

}  // namespace
}  // namespace spherelet::ingest
