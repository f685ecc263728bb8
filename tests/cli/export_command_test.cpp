// `spherelet export` (cli/export_command.cpp) run as a command on an etopo60 forest it builds,
// its GeoTIFFs read back by GDAL and checked against the raster read through GDAL.
#include "export_command.h"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "gdal_grid.h"

namespace {

namespace fs = std::filesystem;
using spherelet::LatLon;

constexpr const char* kEtopo60 = "/usr/share/ferret-vis/data/etopo60.cdf";

using spherelet::testing::Outcome;
using spherelet::testing::run;

// A folder with an etopo60 forest (level 6, refined to 20 m down to level 10), made once.
const fs::path& work() {
  static const fs::path dir = [] {
    std::string pattern = (fs::temp_directory_path() / "spherelet-export-XXXXXX").string();
    const fs::path d = mkdtemp(pattern.data());
    const Outcome b = run(std::string("build --input ") + kEtopo60 +
                              " --level 6 --tolerance 20 --max-level 10 --output '" +
                              (d / "f.forest").string() + "'",
                          d);
    EXPECT_EQ(b.status, 0) << b.err;
    return d;
  }();
  return dir;
}

struct Read {
  int width = 0, height = 0;
  double gt[6] = {};
  double bound = 0;
  std::vector<float> v;
};

Read read_back(const fs::path& tif) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset> d(static_cast<GDALDataset*>(GDALOpen(tif.c_str(), GA_ReadOnly)));
  Read r;
  EXPECT_TRUE(d) << tif;
  if (!d) return r;
  r.width = d->GetRasterXSize();
  r.height = d->GetRasterYSize();
  EXPECT_EQ(d->GetGeoTransform(r.gt), CE_None);
  EXPECT_STREQ(d->GetSpatialRef()->GetAuthorityCode(nullptr), "4326");
  r.bound = std::stod(d->GetMetadataItem("SPHERELET_BOUND"));
  r.v.resize(static_cast<size_t>(r.width) * r.height);
  EXPECT_EQ(d->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, r.width, r.height, r.v.data(), r.width,
                                          r.height, GDT_Float32, 0, 0),
            CE_None);
  return r;
}

// Every cell within the file's stated bound of the raster's bilinear surface (where GDAL's rows
// reach); the number of cells checked.
int expect_within_bound(const Read& r) {
  static const auto source =
      spherelet::testing_gdal::read_with_gdal(std::string("NETCDF:\"") + kEtopo60 + "\":ROSE");
  int checked = 0;
  for (int k = 0; k < r.width * r.height; ++k) {
    double lon = r.gt[0] + (k % r.width + 0.5) * r.gt[1];
    if (lon > 180) lon -= 360;
    const LatLon at{r.gt[3] + (k / r.width + 0.5) * r.gt[5], lon};
    const auto s = source.bilinear(at);
    if (!s) continue;
    ++checked;
    EXPECT_LE(std::abs(r.v[k] - *s), r.bound + 1e-3) << at.lat << "," << at.lon;
  }
  return checked;
}

TEST(ExportCommand, ABoxAcrossTheAntimeridianReadsBackWithGdal) {
  const fs::path out = work() / "am.tif";
  const Outcome o = run("export '" + (work() / "f.forest").string() +
                            "' --bbox 170,-20,-170,-10 --max-error 200 --resolution 0.5 --out '" +
                            out.string() + "'",
                        work());
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.err.find("100 %"), std::string::npos) << o.err;  // the progress, when piped
  const Read r = read_back(out);
  EXPECT_EQ(r.width, 40);
  EXPECT_EQ(r.height, 20);
  EXPECT_DOUBLE_EQ(r.gt[0], 170);
  EXPECT_DOUBLE_EQ(r.gt[3], -10);
  EXPECT_EQ(expect_within_bound(r), 40 * 20);
}

TEST(ExportCommand, ACapAtThePoleReadsBackWithGdal) {
  const fs::path out = work() / "pole.tif";
  const Outcome o =
      run("export '" + (work() / "f.forest").string() +
              "' --bbox -180,80,180,90 --width 72 --height 10 --out '" + out.string() + "'",
          work());
  ASSERT_EQ(o.status, 0) << o.err;
  const Read r = read_back(out);
  EXPECT_EQ(r.width, 72);
  EXPECT_DOUBLE_EQ(r.gt[3], 90);
  EXPECT_DOUBLE_EQ(r.gt[5], -1);
  for (float v : r.v) EXPECT_FALSE(std::isnan(v));
  EXPECT_GT(expect_within_bound(r), 72 * 8);
}

// Bad input: one line naming the problem, exit 2 (usage) or 1 (failure), the output untouched.
TEST(ExportCommand, BadInputWritesNothing) {
  const fs::path out = work() / "kept.tif";
  {
    std::ofstream old(out);
    old << "an older file";
  }
  const std::string forest = "'" + (work() / "f.forest").string() + "'";
  for (const auto& [args, status] : std::vector<std::pair<std::string, int>>{
           {forest + " --bbox 0,10,1,5", 2},
           {forest + " --bbox 0,0,1,91", 2},
           {forest + " --bbox 0,0,1,1 --format png", 2},
           {forest + " --bbox 0,0,10,10 --resolution 0.00001", 2},
           {forest + " --bbox 0,0,1,1 --resolution -1", 2},
           {"'" + (work() / "err").string() + "' --bbox 0,0,1,1", 1}}) {
    const Outcome o = run("export " + args + " --out '" + out.string() + "'", work());
    EXPECT_EQ(o.status, status) << args << ": " << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    std::ifstream in(out);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text, "an older file") << args;
    EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  }
}

}  // namespace
