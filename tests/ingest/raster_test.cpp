#include "spherelet/ingest/raster.h"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "raster_files.h"
#include "spherelet/ingest/raster_sampler.h"

namespace spherelet::ingest {
namespace {

const std::string kEtopo60 = "NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE";

TEST(LoadRaster, ReadsEtopo60WithItsBathymetryAndWrapsInLongitude) {
  std::string error;
  const auto r = load_raster(kEtopo60, &error);
  ASSERT_TRUE(r) << error;
  EXPECT_EQ(r->width, 360);
  EXPECT_EQ(r->height, 180);
  EXPECT_TRUE(r->wraps);
  EXPECT_EQ(r->filled, 0u);
  const auto [lo, hi] = std::minmax_element(r->values.begin(), r->values.end());
  EXPECT_LT(*lo, -7000);  // ocean trenches: heights below sea level are kept
  EXPECT_GT(*hi, 5000);
  const RasterSampler s(*r);
  EXPECT_TRUE(s.global());
  EXPECT_GT(*s.at({32, 88}), 3000);    // the Tibetan plateau
  EXPECT_LT(*s.at({0, -150}), -3000);  // the central Pacific
  EXPECT_NE(r->description.find("METERS"), std::string::npos);
}

TEST(LoadRaster, PixelRegisteredCentresSitHalfAPixelIn) {
  const TempDir dir;
  const auto path = dir.file("pixel.tif");
  write_geotiff(path, 360, 180, {-180, 1, 0, 90, 0, -1},
                [](double lat, double lon) { return 1000 * lat + lon; });
  std::string error;
  const auto r = load_raster(path, &error);
  ASSERT_TRUE(r) << error;
  EXPECT_DOUBLE_EQ(r->lon0, -179.5);
  EXPECT_DOUBLE_EQ(r->lat0, 89.5);
  EXPECT_TRUE(r->wraps);
  const RasterSampler s(*r);
  EXPECT_NEAR(*s.at({10.5, 20.5}), 1000 * 10.5 + 20.5, 1e-9);
  // Between centres the sampler is bilinear: exact for this function away from the seam.
  EXPECT_NEAR(*s.at({10.25, 20.75}), 1000 * 10.25 + 20.75, 1e-9);
}

TEST(LoadRaster, GridRegisteredDuplicateColumnIsDroppedAndPoleRowsBecomeOnePoint) {
  const TempDir dir;
  const auto path = dir.file("grid.tif");
  // Centres on whole degrees from -180 to 180 inclusive and from 90 to -90: 361 x 181.
  write_geotiff(path, 361, 181, {-180.5, 1, 0, 90.5, 0, -1},
                [](double lat, double lon) { return lat + std::cos(lon * M_PI / 180); });
  std::string error;
  const auto r = load_raster(path, &error);
  ASSERT_TRUE(r) << error;
  EXPECT_EQ(r->width, 360);
  EXPECT_TRUE(r->wraps);
  // The pole row held 90 + cos(lon); it is one point now, the mean 90.
  for (int col = 0; col < r->width; col += 37) EXPECT_NEAR(r->at(0, col), 90.0, 1e-9);
  const RasterSampler s(*r);
  EXPECT_NEAR(*s.at({90, 0}), *s.at({90, 123}), 1e-12);
}

TEST(RasterSampler, IsContinuousAcrossTheAntimeridian) {
  std::string error;
  const auto r = load_raster(kEtopo60, &error);  // columns start at 20 degrees east
  ASSERT_TRUE(r) << error;
  const RasterSampler s(*r);
  for (double lat : {-60.3, 0.2, 45.7}) {
    EXPECT_NEAR(*s.at({lat, 179.9999}), *s.at({lat, -179.9999}), 1.0) << lat;
    EXPECT_DOUBLE_EQ(*s.at({lat, 180}), *s.at({lat, -180}));
    EXPECT_DOUBLE_EQ(*s.at({lat, 10}), *s.at({lat, 370}));
  }
}

TEST(RasterSampler, IsContinuousAtThePolesOfAPixelRegisteredRaster) {
  const TempDir dir;
  const auto path = dir.file("pixel.tif");
  write_geotiff(path, 360, 180, {-180, 1, 0, 90, 0, -1},
                [](double lat, double lon) { return lat + 10 * std::sin(lon * M_PI / 180); });
  const auto r = load_raster(path, nullptr);
  ASSERT_TRUE(r);
  const RasterSampler s(*r);
  const double north = *s.at({90, 0});
  for (double lon : {-170.0, -45.0, 33.0, 179.0}) {
    EXPECT_DOUBLE_EQ(*s.at({90, lon}), north);
    // Within 1e-5 degrees of the pole the blend leaves 2e-5 of the row's +-10 swing.
    EXPECT_NEAR(*s.at({89.99999, lon}), north, 3e-4);
    EXPECT_NEAR(*s.at({-90, lon}), *s.at({-90, 0}), 1e-12);
  }
}

TEST(LoadRaster, NodataIsFilledFromItsNeighboursWithoutSpikes) {
  const TempDir dir;
  const auto path = dir.file("holes.tif");
  auto smooth = [](double lat, double lon) { return 100 * std::sin(lat / 20) + lon / 4; };
  write_geotiff(path, 72, 36, {-180, 5, 0, 90, 0, -5}, smooth, GDT_Int16, -32768,
                [](int row, int col) { return row >= 10 && row < 15 && col >= 20 && col < 25; });
  std::string error;
  const auto r = load_raster(path, &error);
  ASSERT_TRUE(r) << error;
  EXPECT_EQ(r->filled, 25u);
  double rim_lo = 1e9, rim_hi = -1e9;
  for (int row = 9; row <= 15; ++row) {
    for (int col : {19, 25}) {
      rim_lo = std::min(rim_lo, r->at(row, col));
      rim_hi = std::max(rim_hi, r->at(row, col));
    }
  }
  for (int row = 10; row < 15; ++row) {
    for (int col = 20; col < 25; ++col) {
      EXPECT_GE(r->at(row, col), rim_lo - 1);
      EXPECT_LE(r->at(row, col), rim_hi + 1);
    }
  }
}

// For a raster drawn over another (raster_layers.h) the holes stay holes: NaN, counted as missing,
// every other sample as the file has it.
TEST(LoadRaster, KeepHolesLeavesNodataAsNaNAndCountsIt) {
  const TempDir dir;
  const auto path = dir.file("holes.tif");
  auto smooth = [](double lat, double lon) {
    return std::round(100 * std::sin(lat / 20) + lon / 4);
  };
  write_geotiff(path, 72, 36, {-180, 5, 0, 90, 0, -5}, smooth, GDT_Int16, -32768,
                [](int row, int col) { return row >= 10 && row < 15 && col >= 20 && col < 25; });
  std::string error;
  const auto r = load_raster(path, &error, {.keep_holes = true});
  ASSERT_TRUE(r) << error;
  EXPECT_EQ(r->missing, 25u);
  EXPECT_EQ(r->filled, 0u);
  size_t nan = 0;
  for (int row = 0; row < r->height; ++row) {
    for (int col = 0; col < r->width; ++col) {
      const bool hole = row >= 10 && row < 15 && col >= 20 && col < 25;
      nan += std::isnan(r->at(row, col));
      if (!hole) {
        ASSERT_EQ(r->at(row, col), smooth(r->lat_of_row(row), r->lon_of_col(col)))
            << row << ", " << col;
      }
    }
  }
  EXPECT_EQ(nan, 25u);
  // fill_holes fills them as loading without keep_holes does: the same values, every one finite.
  Raster kept = *r;
  ASSERT_TRUE(fill_holes(kept, &error)) << error;
  EXPECT_EQ(kept.missing, 0u);
  EXPECT_EQ(kept.filled, 25u);
  const auto filled = load_raster(path, &error);
  ASSERT_TRUE(filled) << error;
  ASSERT_EQ(kept.values.size(), filled->values.size());
  for (size_t i = 0; i < kept.values.size(); ++i) {
    ASSERT_TRUE(std::isfinite(kept.values[i])) << i;
    EXPECT_NEAR(kept.values[i], filled->values[i], 1e-9) << i;
  }
}

TEST(LoadRaster, IntegerRastersKeepTheirValues) {
  const TempDir dir;
  const auto path = dir.file("int.tif");
  write_geotiff(
      path, 36, 18, {-180, 10, 0, 90, 0, -10},
      [](double lat, double lon) { return std::round(lat * 100 - lon); }, GDT_Int16);
  const auto r = load_raster(path, nullptr);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->at(0, 0), std::round(85 * 100 + 175));
  EXPECT_EQ(r->at(17, 35), std::round(-85 * 100 - 175));
}

TEST(LoadRaster, ProjectedRastersAreReprojectedToLongitudeLatitude) {
  const TempDir dir;
  const auto path = dir.file("mercator.tif");
  // Web Mercator metres, about 0..9 degrees east and 0..9 degrees north.
  write_geotiff(
      path, 100, 100, {0, 10000, 0, 1000000, 0, -10000}, [](double, double) { return 250.0; },
      GDT_Float32, std::nullopt, {}, 3857);
  std::string error;
  const auto r = load_raster(path, &error);
  ASSERT_TRUE(r) << error;
  EXPECT_NE(r->description.find("reprojected"), std::string::npos) << r->description;
  EXPECT_FALSE(r->wraps);
  EXPECT_NEAR(r->lon0, 0, 0.2);
  EXPECT_NEAR(r->lon_of_col(r->width - 1), 8.98, 0.2);
  const RasterSampler s(*r);
  EXPECT_NEAR(*s.at({4, 4}), 250.0, 1e-6);
  EXPECT_FALSE(s.at({4, 20}));  // outside the raster
  EXPECT_FALSE(s.at({50, 4}));
  EXPECT_FALSE(s.global());
}

// Other worlds (issue 18): a raster on Mars keeps Mars's sphere; one projected on it is brought to
// Mars's longitude/latitude, never through the earth's (PROJ refuses that).
TEST(LoadRaster, AGeographicRasterOnMarsIsOnMarsWithItsRadius) {
  const TempDir dir;
  const auto path = dir.file("mars-synthetic.tif");
  write_geotiff(
      path, 36, 18, {-180, 10, 0, 90, 0, -10}, [](double lat, double) { return 1000 + lat; },
      GDT_Float32, std::nullopt, {}, 0);
  set_crs(path, kMarsGeographic);
  std::string error;
  const auto r = load_raster(path, &error);
  ASSERT_TRUE(r) << error;
  ASSERT_TRUE(r->body);
  EXPECT_EQ(r->body->name, "Mars");
  EXPECT_DOUBLE_EQ(r->body->radius, 3396190);
  EXPECT_TRUE(r->wraps);
  EXPECT_NEAR(*RasterSampler(*r).at({45, 10}), 1045, 1e-3);
}

TEST(LoadRaster, AProjectedRasterOnMarsIsBroughtToMarsLongitudeLatitude) {
  const TempDir dir;
  const auto path = dir.file("mars-eqc-synthetic.tif");
  // Metres on Mars's equator: 0..10 degrees east, 0..10 degrees north (59.27 km a degree).
  const double degree = 3396190 * 3.14159265358979323846 / 180;
  write_geotiff(
      path, 100, 100, {0, degree / 10, 0, 10 * degree, 0, -degree / 10},
      [](double, double) { return -2500.0; }, GDT_Float32, std::nullopt, {}, 0);
  set_crs(path, kMarsEquirectangular);
  std::string error;
  const auto r = load_raster(path, &error);
  ASSERT_TRUE(r) << error;
  ASSERT_TRUE(r->body);
  EXPECT_EQ(r->body->name, "Mars");
  EXPECT_NE(r->description.find("reprojected"), std::string::npos) << r->description;
  EXPECT_NEAR(r->lon0, 0, 0.2);
  EXPECT_NEAR(r->lon_of_col(r->width - 1), 10, 0.2);  // in Mars's degrees, not the earth's 5.3
  EXPECT_NEAR(*RasterSampler(*r).at({5, 5}), -2500.0, 1e-6);
}

TEST(LoadRaster, TheEarthsCrsIsTheEarthAndNoCrsIsNoBody) {
  const TempDir dir;
  const auto wgs84 = dir.file("wgs84.tif"), none = dir.file("none.tif");
  const auto f = [](double, double) { return 1.0; };
  write_geotiff(wgs84, 36, 18, {-180, 10, 0, 90, 0, -10}, f);
  write_geotiff(none, 36, 18, {-180, 10, 0, 90, 0, -10}, f, GDT_Float32, std::nullopt, {}, 0);
  std::string error;
  const auto earth = load_raster(wgs84, &error);
  ASSERT_TRUE(earth) << error;
  ASSERT_TRUE(earth->body);
  EXPECT_EQ(earth->body->name, "Earth");
  EXPECT_NEAR(earth->body->radius, 6371008.7714, 1e-3);  // (2a + b) / 3 of WGS 84: IUGG R1
  const auto plain = load_raster(none, &error);
  ASSERT_TRUE(plain) << error;
  EXPECT_FALSE(plain->body);
}

TEST(LoadRaster, MetresWithoutACrsAreRefused) {
  const TempDir dir;
  const auto path = dir.file("utm.tif");
  write_geotiff(
      path, 10, 10, {500000, 30, 0, 4000000, 0, -30}, [](double, double) { return 1.0; },
      GDT_Float32, std::nullopt, {}, 0);
  std::string error;
  EXPECT_FALSE(load_raster(path, &error));
  EXPECT_NE(error.find("longitude/latitude"), std::string::npos) << error;
}

TEST(LoadRaster, AFileThatIsNotARasterIsRefusedWithItsName) {
  const TempDir dir;
  const auto path = dir.file("notes.txt");
  std::ofstream(path) << "these are not heights\n";
  std::string error;
  EXPECT_FALSE(load_raster(path, &error));
  EXPECT_NE(error.find(path), std::string::npos);
  EXPECT_NE(error.find("not a raster"), std::string::npos) << error;
  EXPECT_FALSE(load_raster(dir.file("missing.tif"), &error));
  EXPECT_NE(error.find("missing.tif"), std::string::npos);
}

TEST(LoadRaster, ARasterWithNoValidSampleIsRefused) {
  const TempDir dir;
  const auto path = dir.file("empty.tif");
  write_geotiff(
      path, 8, 4, {-180, 45, 0, 90, 0, -45}, [](double, double) { return 0.0; }, GDT_Float32, 0.0);
  std::string error;
  EXPECT_FALSE(load_raster(path, &error));
  EXPECT_NE(error.find("no valid sample"), std::string::npos) << error;
}

TEST(RasterSampler, RefusesNonFinitePointsAndLatitudesBeyondThePoles) {
  const auto r = load_raster(kEtopo60, nullptr);
  ASSERT_TRUE(r);
  const RasterSampler s(*r);
  EXPECT_FALSE(s.at({NAN, 0}));
  EXPECT_FALSE(s.at({0, INFINITY}));
  EXPECT_FALSE(s.at({90.5, 0}));
}

}  // namespace
}  // namespace spherelet::ingest

namespace spherelet::ingest {
namespace {

TEST(HalveResolution, KeepsConstantsAndLinearFieldsAndHalvesTheGrid) {
  const TempDir dir;
  const auto path = dir.file("grid.tif");
  write_geotiff(path, 361, 181, {-180.5, 1, 0, 90.5, 0, -1},
                [](double lat, double) { return 3 * lat + 7; });
  const auto r = load_raster(path, nullptr);
  ASSERT_TRUE(r);
  const Raster h = halve_resolution(*r);
  EXPECT_EQ(h.width, 180);
  EXPECT_EQ(h.height, 91);
  EXPECT_TRUE(h.wraps);
  EXPECT_DOUBLE_EQ(h.dlon, 2);
  EXPECT_DOUBLE_EQ(h.lat_of_row(0), 90);
  EXPECT_DOUBLE_EQ(h.lat_of_row(90), -90);
  for (int row = 1; row < h.height - 1; row += 11) {
    // The tent keeps a field linear in latitude, away from the clamped first and last rows.
    EXPECT_NEAR(h.at(row, 17), 3 * h.lat_of_row(row) + 7, 1e-9);
  }
}

TEST(HalveResolution, SmoothsAwayDetailAtTheFinestScale) {
  const TempDir dir;
  const auto path = dir.file("checker.tif");
  write_geotiff(path, 360, 180, {-180, 1, 0, 90, 0, -1}, [](double lat, double lon) {
    return (static_cast<int>(std::floor(lat)) + static_cast<int>(std::floor(lon))) % 2 ? 1.0 : -1.0;
  });
  const auto r = load_raster(path, nullptr);
  ASSERT_TRUE(r);
  const Raster h = halve_resolution(*r);
  // A one-sample checkerboard is the tent's null frequency.
  for (int row = 1; row < h.height - 1; row += 7) EXPECT_NEAR(h.at(row, 33), 0.0, 1e-12);
}

}  // namespace
}  // namespace spherelet::ingest

namespace spherelet::ingest {
namespace {

TEST(HalveResolution, PixelRegisteredRastersStillReachBothPoles) {
  const auto r = load_raster("NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE", nullptr);
  ASSERT_TRUE(r);
  const Raster h = halve_resolution(*r);
  EXPECT_EQ(h.width, 180);
  EXPECT_EQ(h.height, 90);
  EXPECT_TRUE(h.wraps);
  EXPECT_TRUE(RasterSampler(h).global());
  EXPECT_NEAR(std::abs(h.lat0), 89.0, 1e-9);  // pairs of 89.5 and 88.5
}

TEST(HalveResolution, RefusesOddWrappingWidthsAndTinyRasters) {
  Raster odd;
  odd.width = 3;
  odd.height = 4;
  odd.dlon = 120;
  odd.dlat = -45;
  odd.lon0 = -120;
  odd.lat0 = 67.5;
  odd.wraps = true;
  odd.values.assign(12, 1.0);
  EXPECT_THROW(halve_resolution(odd), std::invalid_argument);
  Raster tiny = odd;
  tiny.width = 2;
  tiny.height = 2;
  tiny.dlon = 180;
  tiny.values.assign(4, 1.0);
  EXPECT_THROW(halve_resolution(tiny), std::invalid_argument);
}

// Each pole on its own: a cap from 80 N to the pole reaches the north pole only, and answers
// there and nowhere south of its last row; rows may run either way.
TEST(RasterSampler, SaysWhichPoleItsRowsReach) {
  for (const bool north_first : {true, false}) {
    Raster cap;
    cap.width = 8;
    cap.height = 10;
    cap.lon0 = -157.5;
    cap.dlon = 45;
    cap.dlat = north_first ? -1 : 1;
    cap.lat0 = north_first ? 89.5 : 80.5;
    cap.wraps = true;
    cap.values.assign(80, 3.0);
    const RasterSampler s(cap);
    EXPECT_TRUE(s.reaches_north()) << north_first;
    EXPECT_FALSE(s.reaches_south()) << north_first;
    EXPECT_FALSE(s.global());
    EXPECT_TRUE(s.at({90, 10}));
    EXPECT_FALSE(s.at({80, 10}));
  }
}

TEST(LoadRaster, Float32CoordinatesStillReachThePoles) {
  // etopo20's first row is centred at 89.8333154 with a spacing of 0.3333333: a hair short of
  // the pole by its own numbers.
  const auto r = load_raster("NETCDF:\"/usr/share/ferret-vis/data/etopo20.cdf\":ROSE", nullptr);
  ASSERT_TRUE(r);
  const RasterSampler s(*r);
  EXPECT_TRUE(s.global());
  EXPECT_TRUE(s.at({90, 0}));
  EXPECT_TRUE(s.at({-90, 45}));
}

TEST(LoadRaster, AGridRegisteredPoleRowSlightlyPastThePoleIsStillOnePoint) {
  const TempDir dir;
  const auto path = dir.file("past.tif");
  write_geotiff(path, 8, 5, {-202.5, 45, 0, 90.0000004 + 22.5, 0, -45},
                [](double lat, double lon) { return lat + lon; });
  const auto r = load_raster(path, nullptr);
  ASSERT_TRUE(r);
  const RasterSampler s(*r);
  EXPECT_DOUBLE_EQ(*s.at({90, 0}), *s.at({90, 45}));
  EXPECT_DOUBLE_EQ(*s.at({90, 0}), *s.at({90, 90}));
}

TEST(RasterSampler, RegionalRastersAnswerForEitherNameOfALongitude) {
  const TempDir dir;
  const auto path = dir.file("pacific.tif");
  write_geotiff(path, 50, 20, {200, 1, 0, 30, 0, -1}, [](double, double lon) { return lon; });
  const auto r = load_raster(path, nullptr);
  ASSERT_TRUE(r);
  const RasterSampler s(*r);
  ASSERT_TRUE(s.at({20, 210.5}));
  EXPECT_DOUBLE_EQ(*s.at({20, -149.5}), *s.at({20, 210.5}));
  EXPECT_NEAR(*s.at({20, 210.5}), 210.5, 1e-9);
  EXPECT_FALSE(s.at({20, 100}));
}

TEST(LoadRaster, ReprojectionLeavesNoFalseZerosOutsideTheSourceFootprint) {
  const TempDir dir;
  const auto path = dir.file("utm.tif");
  // UTM zone 33N: the warped lon/lat box has corners the source does not reach.
  write_geotiff(
      path, 60, 60, {400000, 1000, 0, 5500000, 0, -1000}, [](double, double) { return 250.0; },
      GDT_Float32, std::nullopt, {}, 32633);
  std::string error;
  const auto r = load_raster(path, &error);
  ASSERT_TRUE(r) << error;
  const auto [lo, hi] = std::minmax_element(r->values.begin(), r->values.end());
  EXPECT_NEAR(*lo, 250.0, 1e-6);
  EXPECT_NEAR(*hi, 250.0, 1e-6);
  EXPECT_GT(r->filled, 0u);  // the corners, reported as filled
}

TEST(LoadRaster, ScaleAndOffsetOfPackedRastersAreApplied) {
  const TempDir dir;
  const auto path = dir.file("packed.tif");
  write_geotiff(
      path, 36, 18, {-180, 10, 0, 90, 0, -10}, [](double lat, double) { return lat; }, GDT_Int16);
  {
    GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE);
    ASSERT_NE(ds, nullptr);
    ds->GetRasterBand(1)->SetScale(0.5);
    ds->GetRasterBand(1)->SetOffset(100);
    GDALClose(GDALDataset::ToHandle(ds));
  }
  const auto r = load_raster(path, nullptr);
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->at(0, 0), 85 * 0.5 + 100);
  EXPECT_DOUBLE_EQ(r->at(17, 3), -85 * 0.5 + 100);
}

TEST(LoadRaster, WideColumnsAreRefusedForTheirLongitudes) {
  const TempDir dir;
  const auto path = dir.file("wide.tif");
  write_geotiff(path, 400, 10, {-180, 1, 0, 90, 0, -1}, [](double, double) { return 1.0; });
  std::string error;
  EXPECT_FALSE(load_raster(path, &error));
  EXPECT_NE(error.find("columns span"), std::string::npos) << error;
}

}  // namespace
}  // namespace spherelet::ingest
