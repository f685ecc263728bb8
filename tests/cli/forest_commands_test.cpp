// `spherelet build`, `info` (cli/forest_commands.cpp) run as commands. SPHERELET_CLI is the path of
// the built `spherelet` (tests/CMakeLists.txt).
#include "forest_commands.h"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "command.h"
#include "gdal_grid.h"
#include "ingest/raster_files.h"
#include "spherelet/store/forest_part.h"

namespace {

namespace fs = std::filesystem;

constexpr const char* kEtopo60 = "/usr/share/ferret-vis/data/etopo60.cdf";

using spherelet::testing::Outcome;
using spherelet::testing::run;

fs::path temp_dir() {
  std::string pattern = (fs::temp_directory_path() / "spherelet-build-XXXXXX").string();
  return mkdtemp(pattern.data());
}

// A tolerance or max level that cannot be built: one line on stderr naming the option, exit 2,
// and no file (nor a temporary) left in the output's folder, an old forest there untouched.
TEST(BuildCommand, RefusesABadToleranceOrMaxLevelWithOneLineAndWritesNothing) {
  const fs::path dir = temp_dir();
  const fs::path out = dir / "f.forest";
  {
    std::ofstream old(out);
    old << "an older file";
  }
  const char* bad[] = {"--tolerance -1",
                       "--tolerance nan",
                       "--tolerance inf",
                       "--tolerance 0.5",
                       "--tolerance 2 --quantum 4",
                       "--tolerance x",
                       "--tolerance 5 --max-level 7",
                       "--tolerance 5 --max-level 6",
                       "--tolerance 5 --max-level 30",
                       "--tolerance 5 --max-level 12.5",
                       "--max-level 12"};
  for (const char* args : bad) {
    const Outcome r = run(std::string("build --input ") + kEtopo60 + " --level 7 --output '" +
                              out.string() + "' " + args,
                          dir);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    const bool names = r.err.find("--tolerance") != std::string::npos ||
                       r.err.find("--max-level") != std::string::npos;
    EXPECT_TRUE(names) << args << ": " << r.err;
    size_t files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 3u) << args;  // the old forest, out and err
    std::ifstream old(out);
    std::string text;
    std::getline(old, text);
    EXPECT_EQ(text, "an older file") << args;
  }
  fs::remove_all(dir);
}

// An overlay that cannot be drawn over the input: exit 1 with one line saying why (after the
// progress's first line), no file (nor a temporary) written, an old forest untouched.
TEST(BuildCommand, ABadOverlayIsRefusedWithOneLineAndWritesNothing) {
  const fs::path dir = temp_dir();
  const fs::path out = dir / "f.forest";
  {
    std::ofstream old(out);
    old << "an older file";
  }
  auto flat = [](double, double) { return 1.0; };
  const std::string coarse = (dir / "coarse.tif").string(), tiny = (dir / "tiny.tif").string(),
                    mars = (dir / "mars.tif").string();
  spherelet::ingest::write_geotiff(coarse, 180, 90, {-180, 2, 0, 90, 0, -2}, flat);
  spherelet::ingest::write_geotiff(tiny, 2, 2, {10, 0.1, 0, 50, 0, -0.1}, flat);
  spherelet::ingest::write_geotiff(mars, 10, 10, {10, 0.1, 0, 50, 0, -0.1}, flat);
  spherelet::ingest::set_crs(mars, spherelet::ingest::kMarsGeographic);
  const std::pair<std::string, std::string> bad[] = {
      {(dir / "none.tif").string(), "is not a raster GDAL can read"},
      {coarse, "is coarser than the raster beneath it"},
      {tiny, "is smaller than 3 x 3 samples"},
      {mars, "lies on Mars, the raster beneath on Earth"}};
  for (const auto& [overlay, why] : bad) {
    const Outcome r = run(std::string("build --input ") + kEtopo60 + " --level 4 --overlay '" +
                              overlay + "' --output '" + out.string() + "'",
                          dir);
    EXPECT_EQ(r.status, 1) << overlay << ": " << r.err;
    const std::string last = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
    EXPECT_EQ(last.rfind("spherelet: ", 0), 0u) << r.err;
    EXPECT_NE(last.find(why), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
    size_t forests = 0;
    for (const auto& e : fs::directory_iterator(dir)) forests += e.path().extension() != ".tif";
    EXPECT_EQ(forests, 3u) << overlay;  // the old forest, out and err
    std::ifstream old(out);
    std::string text;
    std::getline(old, text);
    EXPECT_EQ(text, "an older file");
  }
  fs::remove_all(dir);
}

// Piped, the build says each stage with the share done and the time left, rising to 100 %.
TEST(BuildCommand, ProgressIsOneLinePerStageWithAPercentageWhenPiped) {
  const fs::path dir = temp_dir();
  const Outcome b = run(std::string("build --input ") + kEtopo60 + " --level 6 --output '" +
                            (dir / "f.forest").string() + "' --tolerance 200 --max-level 9",
                        dir);
  ASSERT_EQ(b.status, 0) << b.err;
  std::stringstream in(b.err);
  double last = -1;
  int lines = 0;
  for (std::string line; std::getline(in, line);) {
    ASSERT_EQ(line.rfind("spherelet build: ", 0), 0u) << line;
    const double percent = std::stod(line.substr(17));
    EXPECT_GE(percent, last) << line;
    last = percent;
    ++lines;
    if (percent > 0 && percent < 100) {
      EXPECT_NE(line.find("s left)"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(last, 100);
  EXPECT_NE(b.err.find("refining below the base level"), std::string::npos) << b.err;
  EXPECT_GE(lines, 10);
  // Within the refinement (about half of the build) the share moves: lines of that stage at more
  // than one percentage.
  std::set<std::string> refining;
  std::stringstream again(b.err);
  for (std::string line; std::getline(again, line);) {
    if (line.find("% refining below the base level") != std::string::npos)
      refining.insert(line.substr(17, 4));
  }
  EXPECT_GE(refining.size(), 3u) << b.err;
  fs::remove_all(dir);
}

// A good tolerance builds a forest deeper than its base whose info says so.
TEST(BuildCommand, ToleranceBuildsDeepLevelsThatInfoReports) {
  const fs::path dir = temp_dir();
  const fs::path out = dir / "f.forest";
  const Outcome b = run(std::string("build --input ") + kEtopo60 + " --level 6 --output '" +
                            out.string() + "' --tolerance 100 --max-level 14",
                        dir);
  ASSERT_EQ(b.status, 0) << b.err;
  const Outcome i = run("info '" + out.string() + "'", dir);
  ASSERT_EQ(i.status, 0) << i.err;
  const auto j = nlohmann::json::parse(i.out);
  EXPECT_EQ(j["version"], 6);
  EXPECT_GT(j["deep_level"].get<int>(), 6);
  EXPECT_LE(j["deep_level"].get<int>(), 14);
  EXPECT_GT(j["deep_patches"].get<int>(), 0);
  EXPECT_LE(j["tolerance"].get<double>(), 100.0);
  EXPECT_GT(j["base_tolerance"].get<double>(), 100.0);
  EXPECT_LE(j["representation_error"]["max"].get<double>(), 100.0);
  // query --deep lists the deep patches after the base's; without it none below the base level.
  auto query = [&](const std::string& flag) {
    const Outcome q =
        run("query '" + out.string() + "' --bbox=80,25,95,35 --max-error 100" + flag, dir);
    EXPECT_EQ(q.status, 0) << q.err;
    size_t deep = 0, lines = 0;
    bool after_deep = false;
    std::stringstream in(q.out);
    for (std::string line; std::getline(in, line); ++lines) {
      const auto p = nlohmann::json::parse(line);
      const bool is_deep = p.value("deep", false);
      EXPECT_TRUE(is_deep || !after_deep) << "a base patch after a deep one: " << line;
      after_deep = after_deep || is_deep;
      if (is_deep) {
        ++deep;
        EXPECT_GT(p["bytes"].get<int>(), 0);
        EXPECT_LE(p["bound"].get<double>(), j["base_tolerance"].get<double>());
      }
    }
    EXPECT_GT(lines, 0u);
    return deep;
  };
  EXPECT_GT(query(" --deep"), 0u);
  EXPECT_EQ(query(""), 0u);
  fs::remove_all(dir);
}

// ETOPO5 over 80..90 E, 26..34 N (Himalaya's front, where 5' and 1 degree differ by kilometres)
// with a 3 x 3 degree hole, written as a GeoTIFF with NODATA; the hole's rows and columns.
struct Overlay {
  spherelet::testing_gdal::Grid grid;  // as written, north up
  int hole_row0 = 0, hole_row1 = 0, hole_col0 = 0, hole_col1 = 0;
  bool in_hole(int row, int col) const {
    return row >= hole_row0 && row < hole_row1 && col >= hole_col0 && col < hole_col1;
  }
  // The chessboard distance to the nearest sample the overlay lacks (beyond its edge or in the
  // hole), by brute force, and the weight raster_layers.h gives it over a feather of F samples.
  int distance(int row, int col) const {
    const int edge = std::min({row + 1, col + 1, grid.height - row, grid.width - col});
    auto gap = [](int x, int a, int b) { return x < a ? a - x : (x >= b ? x - b + 1 : 0); };
    return std::min(edge, std::max(gap(row, hole_row0, hole_row1), gap(col, hole_col0, hole_col1)));
  }
  double weight(int row, int col, int feather) const {
    const double t = std::clamp((distance(row, col) - 1.0) / feather, 0.0, 1.0);
    return t * t * (3 - 2 * t);
  }
};

Overlay write_etopo5_overlay(const fs::path& path) {
  const auto e5 = spherelet::testing_gdal::read_with_gdal(
      "NETCDF:\"/usr/share/ferret-vis/data/etopo5.cdf\":ROSE");
  Overlay o;
  std::vector<int> rows, cols;
  for (int r = 0; r < e5.height; ++r) {
    if (e5.lat(r) > 26 - 1e-6 && e5.lat(r) < 34 - 1e-6) rows.push_back(r);
  }
  for (int c = 0; c < e5.width; ++c) {
    if (e5.lon(c) > 80 - 1e-6 && e5.lon(c) < 90 - 1e-6) cols.push_back(c);
  }
  if (e5.gt[5] > 0) std::reverse(rows.begin(), rows.end());  // north up
  Overlay& out = o;
  out.grid.width = static_cast<int>(cols.size());
  out.grid.height = static_cast<int>(rows.size());
  const double dx = e5.gt[1], dy = std::abs(e5.gt[5]);
  const double gt[6] = {e5.lon(cols.front()) - dx / 2, dx, 0,
                        e5.lat(rows.front()) + dy / 2, 0,  -dy};
  std::copy(gt, gt + 6, out.grid.gt);
  out.hole_row0 = out.grid.height / 2 - 18;
  out.hole_row1 = out.hole_row0 + 36;
  out.hole_col0 = out.grid.width / 2 - 18;
  out.hole_col1 = out.hole_col0 + 36;
  std::vector<float> written;
  for (int r = 0; r < out.grid.height; ++r) {
    for (int c = 0; c < out.grid.width; ++c) {
      const double v = e5.at(rows[r], cols[c]);
      out.grid.value.push_back(v);
      written.push_back(o.in_hole(r, c) ? -32768.0f : static_cast<float>(v));
    }
  }
  GDALDriver* tiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  std::unique_ptr<GDALDataset> ds(
      tiff->Create(path.c_str(), out.grid.width, out.grid.height, 1, GDT_Float32, nullptr));
  EXPECT_TRUE(ds);
  ds->SetGeoTransform(out.grid.gt);
  OGRSpatialReference wgs84;
  wgs84.importFromEPSG(4326);
  ds->SetSpatialRef(&wgs84);
  GDALRasterBand* band = ds->GetRasterBand(1);
  band->SetNoDataValue(-32768);
  EXPECT_EQ(band->RasterIO(GF_Write, 0, 0, out.grid.width, out.grid.height, written.data(),
                           out.grid.width, out.grid.height, GDT_Float32, 0, 0),
            CE_None);
  return o;
}

// `spherelet export --max-error 0` of the box [w, s, e, n] in width x height cells, read back
// with GDAL: what a client holding everything draws, at the cells' centres.
spherelet::testing_gdal::Grid export_full(const fs::path& forest, const double box[4], int width,
                                          int height, const fs::path& dir) {
  const fs::path tif = dir / "full.tif";
  char bbox[128];
  std::snprintf(bbox, sizeof bbox, "%.12g,%.12g,%.12g,%.12g", box[0], box[1], box[2], box[3]);
  const Outcome x =
      run("export '" + forest.string() + "' --bbox=" + bbox + " --width " + std::to_string(width) +
              " --height " + std::to_string(height) + " --max-error 0 --out '" + tif.string() + "'",
          dir);
  EXPECT_EQ(x.status, 0) << x.err;
  auto g = spherelet::testing_gdal::read_with_gdal(tif.string());
  fs::remove(tif);
  return g;
}

// `build --overlay`: ETOPO5 with a hole drawn over etopo60, refined to 20 m (ETOPO5's peaks there
// need level 17). At every sample of
// the overlay it has (read here with GDAL), what a client holding everything draws is within the
// tolerance of the overlay's value where it wins, of the feathered blend with etopo60's bilinear
// surface towards its edges and hole, with no step between; etopo60's samples in the hole and
// outside the overlay are within the tolerance of etopo60, not of the ETOPO5 that the hole took
// out.
TEST(BuildCommand, AnOverlayWinsWhereItHasDataAndTheInputShowsThroughItsHoles) {
  const fs::path dir = temp_dir();
  const fs::path tif = dir / "etopo5-himalaya-with-hole.tif", out = dir / "f.forest";
  const Overlay o = write_etopo5_overlay(tif);
  ASSERT_EQ(o.grid.width, 120);
  ASSERT_EQ(o.grid.height, 96);
  const Outcome b =
      run(std::string("build --input ") + kEtopo60 + " --overlay '" + tif.string() +
              "' --level 6 --tolerance 20 --max-level 17 --output '" + out.string() + "'",
          dir);
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("feathered over 12 samples"), std::string::npos) << b.out;
  const Outcome i = run("info '" + out.string() + "'", dir);
  ASSERT_EQ(i.status, 0) << i.err;
  const auto info = nlohmann::json::parse(i.out);
  const double T = info["tolerance"].get<double>();
  EXPECT_LE(T, 20.0) << b.out;
  EXPECT_NE(info["source"].get<std::string>().find("over it, " + tif.string()), std::string::npos);
  const auto e60 =
      spherelet::testing_gdal::read_with_gdal(std::string("NETCDF:\"") + kEtopo60 + "\":ROSE");
  // The overlay's samples.
  const double* g = o.grid.gt;
  const double box[4] = {g[0], g[3] + o.grid.height * g[5], g[0] + o.grid.width * g[1], g[3]};
  const auto full = export_full(out, box, o.grid.width, o.grid.height, dir);
  ASSERT_EQ(full.width, o.grid.width);
  for (int k : {0, 1, 3, 5}) ASSERT_NEAR(full.gt[k], g[k], 1e-9);
  int winning = 0, blended = 0;
  for (int row = 0; row < o.grid.height; ++row) {
    for (int col = 0; col < o.grid.width; ++col) {
      const double w = o.weight(row, col, 12);
      if (w == 0) continue;  // not the overlay's data
      const spherelet::LatLon p{o.grid.lat(row), o.grid.lon(col)};
      const double source = (1 - w) * *e60.bilinear(p) + w * o.grid.at(row, col);
      ASSERT_LE(std::abs(full.at(row, col) - source), T + 1e-3) << p.lat << ", " << p.lon;
      winning += w == 1;
      blended += w < 1;
    }
  }
  EXPECT_EQ(winning, (120 - 24) * (96 - 24) - (36 + 24) * (36 + 24));
  EXPECT_GT(blended, 1000);
  // etopo60's samples from 70 to 100 E, 16 to 44 N.
  auto centre_near = [](double first, double x) { return first + std::round(x - first); };
  const double wide[4] = {centre_near(e60.lon(0), 70) - 0.5, centre_near(e60.lat(0), 16) - 0.5,
                          centre_near(e60.lon(0), 100) + 0.5, centre_near(e60.lat(0), 44) + 0.5};
  const auto base = export_full(out, wide, 31, 29, dir);
  int outside = 0, in_hole = 0, hole_differs = 0;
  for (int row = 0; row < base.height; ++row) {
    for (int col = 0; col < base.width; ++col) {
      const spherelet::LatLon p{base.lat(row), base.lon(col)};
      const int orow = static_cast<int>(std::floor((p.lat - g[3]) / g[5]));
      const int ocol = static_cast<int>(std::floor((p.lon - g[0]) / g[1]));
      const bool beyond = orow < 0 || ocol < 0 || orow >= o.grid.height || ocol >= o.grid.width;
      // In the hole: every overlay sample around p lacking.
      const bool hole = !beyond && o.in_hole(orow, ocol) && o.in_hole(orow + 1, ocol + 1) &&
                        o.in_hole(orow - 1, ocol - 1);
      if (!beyond && !hole) continue;
      const double source = *e60.bilinear(p);  // at its own sample centre: its value
      ASSERT_LE(std::abs(base.at(row, col) - source), T + 1e-3) << p.lat << ", " << p.lon;
      outside += beyond;
      in_hole += hole;
      if (hole) hole_differs += std::abs(o.grid.at(orow, ocol) - source) > 3 * T;
    }
  }
  EXPECT_GT(outside, 700);
  EXPECT_GE(in_hole, 4);
  EXPECT_GT(hole_differs, 0);  // the hole's ETOPO5 would have been another surface
  fs::remove_all(dir);
}

// etopo60's samples whose cells lie in [west, east] x [south, north] (whole degrees), written
// north up as a Float32 GeoTIFF in WGS 84: a regional raster with real relief. Samples for which
// `hole(lat, lon)` holds are written as NODATA (-32768) and kept as NaN in the grid returned.
template <class Hole = bool (*)(double, double)>
spherelet::testing_gdal::Grid write_etopo60_window(
    const fs::path& path, double west, double south, double east, double north,
    Hole hole = [](double, double) { return false; }) {
  const auto e60 =
      spherelet::testing_gdal::read_with_gdal(std::string("NETCDF:\"") + kEtopo60 + "\":ROSE");
  std::vector<int> rows, cols;
  for (int r = 0; r < e60.height; ++r) {
    if (e60.lat(r) > south && e60.lat(r) < north) rows.push_back(r);
  }
  for (int c = 0; c < e60.width; ++c) {
    if (e60.lon(c) > west && e60.lon(c) < east) cols.push_back(c);
  }
  if (e60.gt[5] > 0) std::reverse(rows.begin(), rows.end());  // north up
  spherelet::testing_gdal::Grid g;
  g.width = static_cast<int>(cols.size());
  g.height = static_cast<int>(rows.size());
  const double gt[6] = {west, e60.gt[1], 0, north, 0, -std::abs(e60.gt[5])};
  std::copy(gt, gt + 6, g.gt);
  std::vector<float> written;
  for (int r : rows) {
    for (int c : cols) {
      const bool in_hole = hole(e60.lat(r), e60.lon(c));
      g.value.push_back(in_hole ? std::nan("") : e60.at(r, c));
      written.push_back(in_hole ? -32768.0f : static_cast<float>(e60.at(r, c)));
    }
  }
  GDALDriver* tiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  std::unique_ptr<GDALDataset> ds(
      tiff->Create(path.c_str(), g.width, g.height, 1, GDT_Float32, nullptr));
  EXPECT_TRUE(ds);
  ds->SetGeoTransform(g.gt);
  OGRSpatialReference wgs84;
  wgs84.importFromEPSG(4326);
  ds->SetSpatialRef(&wgs84);
  ds->GetRasterBand(1)->SetNoDataValue(-32768);
  EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, g.width, g.height, written.data(),
                                           g.width, g.height, GDT_Float32, 0, 0),
            CE_None);
  return g;
}

// `build` of a raster that covers part of the sphere: a regional forest (format 6), its footprint
// the box of the raster's sample centres. Read back with `export --max-error 0` and GDAL: every
// sample of the raster, its edges included, is within the tolerance of what a client holding
// everything draws (no value invented at the edge); outside the footprint every cell is NODATA,
// and a box across the edge has data exactly at the cells whose centres lie inside.
TEST(BuildCommand, ARegionalRasterBuildsAForestWithDataOnlyInItsFootprint) {
  const fs::path dir = temp_dir();
  const fs::path tif = dir / "etopo60-asia.tif", out = dir / "f.forest";
  const auto g = write_etopo60_window(tif, 60, 10, 110, 50);
  ASSERT_EQ(g.width, 50);
  ASSERT_EQ(g.height, 40);
  const Outcome b =
      run("build --input '" + tif.string() +
              "' --level 6 --tolerance 20 --max-level 14 --output '" + out.string() + "'",
          dir);
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("regional: served within 60.5,10.5,109.5,49.5"), std::string::npos) << b.out;
  const Outcome i = run("info '" + out.string() + "'", dir);
  ASSERT_EQ(i.status, 0) << i.err;
  const auto info = nlohmann::json::parse(i.out);
  EXPECT_EQ(info["version"], 6);
  const double T = info["tolerance"].get<double>();
  EXPECT_LE(T, 20.0) << b.out;
  EXPECT_GT(info["deep_level"].get<int>(), 6) << b.out;  // refined where the raster has data
  // The sample centres' box, from the geotransform written.
  EXPECT_NEAR(info["footprint"]["west"].get<double>(), g.lon(0), 1e-9);
  EXPECT_NEAR(info["footprint"]["east"].get<double>(), g.lon(g.width - 1), 1e-9);
  EXPECT_NEAR(info["footprint"]["north"].get<double>(), g.lat(0), 1e-9);
  EXPECT_NEAR(info["footprint"]["south"].get<double>(), g.lat(g.height - 1), 1e-9);
  const double cells[4] = {60, 10, 110, 50};
  const auto full = export_full(out, cells, g.width, g.height, dir);
  ASSERT_EQ(full.width, g.width);
  for (int row = 0; row < g.height; ++row) {
    for (int col = 0; col < g.width; ++col) {
      ASSERT_LE(std::abs(full.at(row, col) - g.at(row, col)), T + 1e-3)
          << g.lat(row) << ", " << g.lon(col);
    }
  }
  const double far[4] = {0, -40, 40, 0};
  const auto outside = export_full(out, far, 20, 20, dir);
  EXPECT_TRUE(std::all_of(outside.value.begin(), outside.value.end(),
                          [](double v) { return std::isnan(v); }));
  // Across the west edge, 50..70 E: data from the cell centred on 60.5 E eastwards.
  const double across[4] = {50, 20, 70, 30};
  const auto edge = export_full(out, across, 20, 10, dir);
  int with_data = 0;
  for (int row = 0; row < edge.height; ++row) {
    for (int col = 0; col < edge.width; ++col) {
      const bool inside = edge.lon(col) >= 60.5 - 1e-9;
      EXPECT_EQ(std::isnan(edge.at(row, col)), !inside) << edge.lat(row) << ", " << edge.lon(col);
      if (!inside) continue;
      ++with_data;
      const int grow = static_cast<int>(std::lround((edge.lat(row) - g.lat(0)) / g.gt[5]));
      const int gcol = static_cast<int>(std::lround((edge.lon(col) - g.lon(0)) / g.gt[1]));
      EXPECT_LE(std::abs(edge.at(row, col) - g.at(grow, gcol)), T + 1e-3);
    }
  }
  EXPECT_EQ(with_data, 10 * 10);
  fs::remove_all(dir);
}

// What a regional input cannot be: drawn under an overlay (an overlay needs a global input
// beneath it), or a single sample. Each is one line and exit 1, the old forest untouched. A
// regional raster on Mars builds a regional forest on Mars.
TEST(BuildCommand, ARegionalInputIsRefusedUnderAnOverlayAndOnMarsIsMarss) {
  const fs::path dir = temp_dir();
  const fs::path out = dir / "f.forest";
  {
    std::ofstream old(out);
    old << "an older file";
  }
  auto flat = [](double, double) { return 1.0; };
  const std::string region = (dir / "region.tif").string(), one = (dir / "one.tif").string(),
                    mars = (dir / "mars.tif").string();
  spherelet::ingest::write_geotiff(region, 10, 10, {10, 0.1, 0, 50, 0, -0.1}, flat);
  spherelet::ingest::write_geotiff(one, 1, 1, {10, 0.1, 0, 50, 0, -0.1}, flat);
  const std::pair<std::string, std::string> bad[] = {
      {"--input '" + region + "' --overlay '" + region + "'",
       "does not cover the whole sphere; --overlay draws over a global --input"},
      {"--input '" + one + "'", "is smaller than 2 x 2 samples"}};
  for (const auto& [args, why] : bad) {
    const Outcome r = run("build " + args + " --level 4 --output '" + out.string() + "'", dir);
    EXPECT_EQ(r.status, 1) << args << ": " << r.err;
    const std::string last = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
    EXPECT_NE(last.find(why), std::string::npos) << r.err;
    std::ifstream old(out);
    std::string text;
    std::getline(old, text);
    EXPECT_EQ(text, "an older file");
  }
  spherelet::ingest::write_geotiff(mars, 40, 20, {130, 0.5, 0, 10, 0, -0.5},
                                   [](double lat, double lon) { return 100 * lat + lon; });
  spherelet::ingest::set_crs(mars, spherelet::ingest::kMarsGeographic);
  const Outcome b =
      run("build --input '" + mars + "' --level 5 --output '" + out.string() + "'", dir);
  ASSERT_EQ(b.status, 0) << b.err;
  const auto info = nlohmann::json::parse(run("info '" + out.string() + "'", dir).out);
  EXPECT_EQ(info["body"], "Mars");
  EXPECT_EQ(info["footprint"],
            nlohmann::json({{"west", 130.25}, {"south", 0.25}, {"east", 149.75}, {"north", 9.75}}));
  fs::remove_all(dir);
}

// A regional raster's NODATA holes stay holes: no value is invented there. etopo60 over Asia with
// a 6 x 4 degree hole over the Tibetan plateau: the build counts its samples, `info` names them,
// and `export --max-error 0` (read with GDAL) is NODATA exactly at them and within the tolerance
// of the raster at every other sample.
TEST(BuildCommand, ARegionalRastersHolesStayHoles) {
  const fs::path dir = temp_dir();
  const fs::path tif = dir / "etopo60-asia-with-hole.tif", out = dir / "f.forest";
  auto hole = [](double lat, double lon) { return lat > 30 && lat < 34 && lon > 84 && lon < 90; };
  const auto g = write_etopo60_window(tif, 60, 10, 110, 50, hole);
  const Outcome b =
      run("build --input '" + tif.string() +
              "' --level 6 --tolerance 20 --max-level 14 --output '" + out.string() + "'",
          dir);
  ASSERT_EQ(b.status, 0) << b.err;
  const auto info = nlohmann::json::parse(run("info '" + out.string() + "'", dir).out);
  EXPECT_EQ(info["hole_samples"], 24);
  EXPECT_NE(info["source"].get<std::string>().find("24 samples in NODATA holes"),
            std::string::npos);
  const double T = info["tolerance"].get<double>();
  const double cells[4] = {60, 10, 110, 50};
  const auto full = export_full(out, cells, g.width, g.height, dir);
  int holes = 0;
  for (int row = 0; row < g.height; ++row) {
    for (int col = 0; col < g.width; ++col) {
      if (std::isnan(g.at(row, col))) {
        EXPECT_TRUE(std::isnan(full.at(row, col))) << g.lat(row) << ", " << g.lon(col);
        ++holes;
        continue;
      }
      ASSERT_LE(std::abs(full.at(row, col) - g.at(row, col)), T + 1e-3)
          << g.lat(row) << ", " << g.lon(col);
    }
  }
  EXPECT_EQ(holes, 24);
  fs::remove_all(dir);
}

// The split build's command line: --part K/N for a share, merge for the whole.
struct SplitBuild {
  fs::path dir = temp_dir();
  std::string options =
      std::string("--input ") + kEtopo60 + " --level 6 --tolerance 30 --max-level 12";
  std::string part_of(const fs::path& out, int k, int n) const {
    return out.string() + ".part-" + std::to_string(k) + "-of-" + std::to_string(n);
  }
  Outcome build(const std::string& more) const { return run("build " + options + " " + more, dir); }
};

// Four parts built one by one in no order and merged in another are the single build's file,
// byte for byte (the forest depends on the pieces alone: source_refinement.h); so are two parts.
TEST(MergeCommand, PartsMergedAreTheSingleBuildByteForByte) {
  const SplitBuild s;
  const fs::path single = s.dir / "single.forest", merged = s.dir / "merged.forest";
  const Outcome b = s.build("--output '" + single.string() + "'");
  ASSERT_EQ(b.status, 0) << b.err;
  const auto j = nlohmann::json::parse(run("info '" + single.string() + "'", s.dir).out);
  ASSERT_GT(j["deep_level"].get<int>(), 9);  // refined deep, across many pieces' seams
  int pieces = 0;
  for (int k : {3, 1, 4, 2}) {
    const Outcome p =
        s.build("--output '" + merged.string() + "' --part " + std::to_string(k) + "/4");
    ASSERT_EQ(p.status, 0) << p.err;
    EXPECT_NE(
        p.out.find("wrote " + s.part_of(merged, k, 4) + ": part " + std::to_string(k) + " of 4, "),
        std::string::npos)
        << p.out;
    pieces += std::stoi(p.out.substr(p.out.find(" of 4, ") + 7));
  }
  EXPECT_EQ(pieces, 320);            // the shares cover the pieces
  EXPECT_FALSE(fs::exists(merged));  // parts write parts only
  std::string parts;
  for (int k : {2, 4, 1, 3}) parts += " '" + s.part_of(merged, k, 4) + "'";
  const Outcome m = run("merge" + parts, s.dir);
  ASSERT_EQ(m.status, 0) << m.err;
  ASSERT_TRUE(fs::exists(merged));  // the build's own --output, recorded in its parts
  EXPECT_EQ(spherelet::testing::slurp(merged), spherelet::testing::slurp(single));
  const fs::path two = s.dir / "two.forest";
  for (int k : {1, 2})
    ASSERT_EQ(s.build("--output '" + two.string() + "' --part " + std::to_string(k) + "/2").status,
              0);
  // The raster at another path (--input): the same bytes still, the header naming it as read.
  const fs::path link = s.dir / "moved-etopo60.cdf";
  fs::create_symlink(kEtopo60, link);
  const Outcome m2 =
      run("merge '" + s.part_of(two, 1, 2) + "' '" + s.part_of(two, 2, 2) + "' --input '" +
              link.string() + "' --output '" + (s.dir / "other-name.forest").string() + "'",
          s.dir);
  ASSERT_EQ(m2.status, 0) << m2.err;
  EXPECT_EQ(spherelet::testing::slurp(s.dir / "other-name.forest"),
            spherelet::testing::slurp(single));
  fs::remove_all(s.dir);
}

// Parts that do not make one build are refused with one line and exit 1, and nothing is
// written: a part missing, one given twice, a part of another build, a corrupt or cut part,
// a file that is not a part, another raster. A bad --part is a usage error (exit 2).
TEST(MergeCommand, RefusesPartsThatAreNotOneBuild) {
  const SplitBuild s;
  const fs::path out = s.dir / "f.forest";
  for (int k = 1; k <= 3; ++k)
    ASSERT_EQ(s.build("--output '" + out.string() + "' --part " + std::to_string(k) + "/3").status,
              0);
  auto part = [&](int k) { return "'" + s.part_of(out, k, 3) + "'"; };
  auto refused = [&](const std::string& args, const std::string& why) {
    const Outcome m = run("merge " + args, s.dir);
    EXPECT_EQ(m.status, 1) << args;
    EXPECT_NE(m.err.find(why), std::string::npos) << m.err;
    // One line of its own, after any progress lines.
    EXPECT_EQ(m.err.find("\n", m.err.find("spherelet: ")), m.err.size() - 1) << m.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  refused(part(1) + " " + part(3), "part 2 of 3 is missing");
  refused(part(1) + " " + part(2) + " " + part(3) + " " + part(2),
          "part 2 of 3 is given twice: " + s.part_of(out, 2, 3) + " and " + s.part_of(out, 2, 3));
  const fs::path other = s.dir / "other.forest";
  ASSERT_EQ(run("build --input " + std::string(kEtopo60) +
                    " --level 6 --tolerance 40 --max-level 12 --part 2/3 --output '" +
                    other.string() + "'",
                s.dir)
                .status,
            0);
  refused(part(1) + " '" + s.part_of(other, 2, 3) + "' " + part(3), "is a part of another build");
  std::string bytes = spherelet::testing::slurp(s.part_of(out, 2, 3));
  const fs::path corrupt = s.dir / "corrupt.part";
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 1);
  std::ofstream(corrupt, std::ios::binary) << bytes;
  refused(part(1) + " '" + corrupt.string() + "' " + part(3), "fails its checksum");
  std::ofstream(corrupt, std::ios::binary | std::ios::trunc) << bytes.substr(0, 100);
  refused(part(1) + " '" + corrupt.string() + "' " + part(3), "fails its checksum");
  refused(std::string("'") + kEtopo60 + "'", "is not a spherelet part file");
  // A part renamed without its suffix would be the forest's default name: refused, kept.
  const fs::path renamed = s.dir / "renamed";
  fs::copy_file(s.part_of(out, 1, 3), renamed);
  const Outcome over = run("merge '" + renamed.string() + "' " + part(2) + " " + part(3), s.dir);
  EXPECT_EQ(over.status, 2);
  EXPECT_NE(over.err.find("would overwrite the part " + renamed.string() + ": give --output"),
            std::string::npos)
      << over.err;
  EXPECT_EQ(spherelet::testing::slurp(renamed), spherelet::testing::slurp(s.part_of(out, 1, 3)));
  // The same options over another raster: etopo60 written to a GeoTIFF with a sample changed.
  const fs::path tif = s.dir / "changed.tif";
  write_etopo60_window(tif, -180, -90, 180, 90, [](double lat, double lon) {
    return std::abs(lat - 45.5) < 0.1 && std::abs(lon - 7.5) < 0.1;
  });
  refused(part(1) + " " + part(2) + " " + part(3) + " --input '" + tif.string() + "'",
          "is not the raster the parts were built from");
  // The same samples on another body: parts built from a GeoTIFF on Earth, merged from a copy of
  // it whose CRS says Mars.
  const fs::path earth = s.dir / "earth.tif", mars = s.dir / "mars.tif";
  write_etopo60_window(earth, -180, -90, 180, 90);
  fs::copy_file(earth, mars);
  spherelet::ingest::set_crs(mars.string(), spherelet::ingest::kMarsGeographic);
  const fs::path tiffed = s.dir / "tiffed.forest";
  for (int k = 1; k <= 2; ++k) {
    ASSERT_EQ(run("build --input '" + earth.string() +
                      "' --level 6 --tolerance 30 --max-level 12 --part " + std::to_string(k) +
                      "/2 --output '" + tiffed.string() + "'",
                  s.dir)
                  .status,
              0);
  }
  const Outcome on_mars = run("merge '" + s.part_of(tiffed, 1, 2) + "' '" +
                                  s.part_of(tiffed, 2, 2) + "' --input '" + mars.string() + "'",
                              s.dir);
  EXPECT_EQ(on_mars.status, 1);
  EXPECT_NE(on_mars.err.find("lies on another body than the parts' raster"), std::string::npos)
      << on_mars.err;
  EXPECT_FALSE(fs::exists(tiffed));
  for (const char* bad : {"0/3", "4/3", "3", "a/3", "1/0", "1/321", "2/-3", "1/3/3", "' 1/3'",
                          "1/+3", "1/3x", "/3"}) {
    const Outcome b = s.build("--output '" + out.string() + "' --part " + bad);
    EXPECT_EQ(b.status, 2) << bad << ": " << b.err;
    EXPECT_NE(b.err.find("--part"), std::string::npos) << b.err;
  }
  const Outcome flat = run(std::string("build --input ") + kEtopo60 +
                               " --level 6 --part 1/3 --output '" + out.string() + "'",
                           s.dir);
  EXPECT_EQ(flat.status, 2);
  EXPECT_NE(flat.err.find("--part needs --tolerance"), std::string::npos) << flat.err;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(s.dir);
}

// Parts written by hand with a good checksum but content no build of this spherelet wrote:
// merge refuses each with one line and exit 1, never a crash or an allocation sized by them.
TEST(MergeCommand, RefusesCraftedPartsWithOneLine) {
  const SplitBuild s;
  const fs::path out = s.dir / "f.forest";
  ASSERT_EQ(s.build("--output '" + out.string() + "' --part 1/2").status, 0);
  std::string error;
  const auto real = spherelet::read_part(s.part_of(out, 1, 2), &error);
  ASSERT_TRUE(real) << error;
  const auto identity = nlohmann::json::parse(real->build);
  auto refused = [&](spherelet::ForestPart p, const std::string& why) {
    const fs::path path = s.dir / "crafted.part";
    ASSERT_TRUE(spherelet::write_part(path.string(), p, &error)) << error;
    const Outcome m = run("merge '" + path.string() + "' --output '" + out.string() + "'", s.dir);
    EXPECT_EQ(m.status, 1) << why;
    EXPECT_NE(m.err.find(why), std::string::npos) << m.err;
    EXPECT_EQ(m.err.find("\n", m.err.find("spherelet: ")), m.err.size() - 1) << m.err;
    EXPECT_FALSE(fs::exists(out));
  };
  auto with = [&](const std::function<void(nlohmann::json&)>& change) {
    spherelet::ForestPart p = *real;
    p.parts = 1;
    auto j = identity;
    change(j);
    p.build = j.dump();
    return p;
  };
  spherelet::ForestPart huge = *real;
  huge.parts = huge.piece_count = UINT32_MAX;
  refused(huge, "part 2 of 4294967295 is missing");
  spherelet::ForestPart garbage = with([](nlohmann::json&) {});
  garbage.build = "{not json";
  refused(garbage, "does not record its build");
  refused(with([](nlohmann::json& j) { j["level"] = 1e300; }),
          "its level is not an integer in 1..11");
  refused(with([](nlohmann::json& j) { j["tolerance"] = "-5"; }), "--tolerance must be a number");
  refused(with([](nlohmann::json& j) { j["shape"] = "cube"; }), "is unknown");
  refused(with([](nlohmann::json& j) { j["piece_level"] = 3; }), "another format or piece level");
  refused(with([](nlohmann::json& j) { j.erase("band"); }), "does not record a build");
  spherelet::ForestPart few = with([](nlohmann::json&) {});
  few.piece_count = 400;
  refused(few, "counts 400 pieces, where its build has 320");
  fs::remove_all(s.dir);
}

}  // namespace
