#include "spherelet/service/deep_surface.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "gdal_grid.h"
#include "spherelet/ingest/raster.h"
#include "spherelet/ingest/raster_sampler.h"
#include "spherelet/ingest/raster_samples.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"

namespace spherelet {
namespace {

namespace fs = std::filesystem;
using testing_gdal::Grid;
using testing_gdal::read_with_gdal;

constexpr const char* kEtopo60 = "/usr/share/ferret-vis/data/etopo60.cdf";

struct Deep {
  std::unique_ptr<ForestService> service;
  Grid grid;
  BuiltForest built;
};

// etopo60 built as `spherelet build --level 6 --tolerance T --max-level 16` does, written, and
// served from the file.
const Deep& deep_forest(double tolerance) {
  static std::map<double, std::unique_ptr<Deep>> made;
  auto& d = made[tolerance];
  if (d) return *d;
  d = std::make_unique<Deep>();
  std::string error;
  const auto r = ingest::load_raster(kEtopo60, &error);
  EXPECT_TRUE(r) << error;
  const ingest::RasterSampler sampler(*r);
  const ingest::RasterSamples samples(*r);
  BuildOptions o;
  o.level = 6;
  o.tolerance = tolerance;
  o.max_level = 16;
  d->built = build_forest(
      o, [&](const Vec3& p) { return *sampler.at(to_lat_lon(p)); }, {}, &samples);
  const std::string path =
      (fs::temp_directory_path() / ("deep-surface-" + std::to_string(getpid()) + ".forest"))
          .string();
  EXPECT_TRUE(write_forest(path, d->built.header, d->built.patches, &error)) << error;
  d->service = ForestService::open(path, &error);
  EXPECT_TRUE(d->service) << error;
  fs::remove(path);  // mapped: the open service keeps its bytes
  d->grid = read_with_gdal(kEtopo60);
  return *d;
}

// Every sample of the raster, read by GDAL itself, within T of what a client holding everything
// draws (the service's elevation at max_error 0), and the forest is deeper than its base.
TEST(DeepSurface, EverySampleWithinTheToleranceAtFullResolution) {
  const Deep& d = deep_forest(20);
  ASSERT_TRUE(d.service);
  const ForestHeader& h = d.service->header();
  EXPECT_TRUE(h.has_deep_levels());
  EXPECT_GT(h.deep_level, 8);
  EXPECT_LE(h.tolerance, 20.0);
  EXPECT_GT(h.base_tolerance, 200.0);  // what the base alone misses by
  EXPECT_GT(d.service->store().deep_patch_count(), 1000u);
  double worst = 0;
  int deeper = 0;
  for (int row = 0; row < d.grid.height; ++row) {
    for (int col = 0; col < d.grid.width; ++col) {
      const LatLon p{d.grid.lat(row), d.grid.lon(col)};
      const auto e = d.service->elevation(p, 0);
      ASSERT_TRUE(e);
      const double miss = std::abs(e->value - d.grid.at(row, col));
      worst = std::max(worst, miss);
      ASSERT_LE(miss, h.tolerance + 1e-9) << p.lat << ", " << p.lon;
      ASSERT_LE(miss, e->bound + 1e-9) << p.lat << ", " << p.lon;
      ASSERT_LE(e->bound, 20.0);
      deeper += e->level > h.level;
    }
  }
  EXPECT_GT(worst, 10.0);  // the tolerance is used, not met by accident
  EXPECT_GT(deeper, d.grid.width * d.grid.height / 10);
}

// At coarser bounds the walk stops at a deep patch's face and draws it flat: the answer's bound
// holds at every sample.
TEST(DeepSurface, StopsWhereAPatchsBoundMeetsTheError) {
  const Deep& d = deep_forest(20);
  ASSERT_TRUE(d.service);
  for (double max_error : {30.0, 60.0, 200.0}) {
    int stopped_deep = 0;
    for (int row = 0; row < d.grid.height; row += 3) {
      for (int col = 0; col < d.grid.width; col += 3) {
        const LatLon p{d.grid.lat(row), d.grid.lon(col)};
        const auto e = d.service->elevation(p, max_error);
        ASSERT_TRUE(e);
        ASSERT_LE(std::abs(e->value - d.grid.at(row, col)), e->bound + 1e-6)
            << p.lat << ", " << p.lon << " at " << max_error;
        stopped_deep += e->level > d.service->header().level && e->bound <= max_error;
      }
    }
    EXPECT_GT(stopped_deep, 0) << max_error;
  }
}

}  // namespace
}  // namespace spherelet
