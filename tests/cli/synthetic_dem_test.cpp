// tools/synthetic_dem.cpp run as a command, and what `spherelet build` makes of other worlds
// (issue 18, "Other worlds"): a synthetic Mars raster in MOLA's CRS builds a forest on Mars with
// its radius; --body names the body of a raster without a CRS and is refused against one. The
// GeoTIFF is read back with GDAL here.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "command.h"

namespace {

namespace fs = std::filesystem;

constexpr const char* kEtopo60 = "'NETCDF:\"/usr/share/ferret-vis/data/etopo60.cdf\":ROSE'";

using spherelet::testing::Outcome;
using spherelet::testing::run_program;
using spherelet::testing::slurp;

class OtherWorlds : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "spherelet-worlds-XXXXXX").string();
    dir_ = mkdtemp(pattern.data());
  }
  void TearDown() override { fs::remove_all(dir_); }
  Outcome dem(const std::string& args) { return run_program(SPHERELET_SYNTHETIC_DEM, args, dir_); }
  Outcome cli(const std::string& args) { return run_program(SPHERELET_CLI, args, dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  nlohmann::json info(const std::string& forest) {
    const Outcome i = cli("info '" + forest + "'");
    EXPECT_EQ(i.status, 0) << i.err;
    return nlohmann::json::parse(i.out);
  }
  fs::path dir_;
};

// The generator's Mars raster: MOLA's sphere as its CRS, tiled, marked synthetic, the same bytes
// from the same arguments; built, it is a forest on Mars of 3,396,190 m.
TEST_F(OtherWorlds, ASyntheticMarsRasterBuildsAForestOnMarsWithItsRadius) {
  const std::string tif = file("mars-synthetic-360x180.tif");
  const std::string args =
      std::string("--base ") + kEtopo60 + " --width 360 --height 180 --body mars --seed 7 --out '";
  const Outcome g = dem(args + tif + "'");
  ASSERT_EQ(g.status, 0) << g.err;
  EXPECT_NE(g.err.find("100 %"), std::string::npos) << g.err;  // progress, piped
  GDALAllRegister();
  GDALDataset* ds = GDALDataset::Open(tif.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY);
  ASSERT_NE(ds, nullptr);
  ASSERT_NE(ds->GetSpatialRef(), nullptr);
  EXPECT_DOUBLE_EQ(ds->GetSpatialRef()->GetSemiMajor(), 3396190);
  EXPECT_DOUBLE_EQ(ds->GetSpatialRef()->GetSemiMinor(), 3396190);
  EXPECT_NE(ds->GetMetadataItem("SPHERELET_SYNTHETIC"), nullptr);
  EXPECT_EQ(ds->GetRasterBand(1)->GetRasterDataType(), GDT_Int16);
  GDALClose(GDALDataset::ToHandle(ds));
  const std::string again = file("mars-synthetic-again.tif");
  ASSERT_EQ(dem(args + again + "'").status, 0);
  EXPECT_EQ(slurp(tif), slurp(again));

  const std::string forest = file("mars.forest");
  const Outcome b = cli("build --input '" + tif + "' --level 5 --band 2 --output '" + forest + "'");
  ASSERT_EQ(b.status, 0) << b.err;
  const auto j = info(forest);
  EXPECT_EQ(j["version"], 6);
  EXPECT_EQ(j["body"], "Mars");
  EXPECT_DOUBLE_EQ(j["radius"].get<double>(), 3396190);
  // --body against the CRS: refused, nothing written.
  const std::string other = file("contradicted.forest");
  const Outcome c =
      cli("build --input '" + tif + "' --level 5 --body earth --output '" + other + "'");
  EXPECT_EQ(c.status, 2) << c.err;
  EXPECT_NE(c.err.find("contradicts"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(other));
}

TEST_F(OtherWorlds, BodyNamesTheWorldOfARasterWithoutACrs) {
  const std::string forest = file("etopo60-on-the-moon.forest");
  const Outcome b = cli(std::string("build --input ") + kEtopo60 +
                        " --level 5 --band 2 --body moon --output '" + forest + "'");
  ASSERT_EQ(b.status, 0) << b.err;
  const auto j = info(forest);
  EXPECT_EQ(j["body"], "Moon");
  EXPECT_DOUBLE_EQ(j["radius"].get<double>(), 1737400);
  const std::string earth = file("etopo60.forest");
  ASSERT_EQ(
      cli(std::string("build --input ") + kEtopo60 + " --level 5 --output '" + earth + "'").status,
      0);
  EXPECT_EQ(info(earth)["body"], "Earth");
  const Outcome bad = cli(std::string("build --input ") + kEtopo60 +
                          " --level 5 --body pluto --output '" + file("pluto.forest") + "'");
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("--body"), std::string::npos) << bad.err;
}

TEST_F(OtherWorlds, TheGeneratorRefusesNamesThatDoNotSaySynthetic) {
  const Outcome g = dem("--width 8 --height 4 --out '" + file("real.tif") + "'");
  EXPECT_NE(g.status, 0);
  EXPECT_NE(g.err.find("synthetic"), std::string::npos) << g.err;
  EXPECT_FALSE(fs::exists(file("real.tif")));
}

}  // namespace
