// /v1/grid from the real server on loopback (docs/http.md, "Grids"): JSON and GeoTIFF (read back by
// GDAL) against the raster read through GDAL; the limits.

#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "server_fixture.h"

namespace spherelet::server::testing {
namespace {

using nlohmann::json;

ServerOptions small_grids() {
  ServerOptions o = test_options();
  o.max_grid_cells = 10'000;
  return o;
}

RunningServer& limited_server() {
  static RunningServer s(small_grids(), deep_test_service());
  return s;
}

// Cells of 0.25 degrees over the Himalaya, at their centres; each within the grid's bound.
TEST(ServerGrid, JsonCellsAreWithinTheBoundOfTheSource) {
  Client c(limited_server().port());
  const Reply r = c.get("/v1/grid?bbox=80,25,90,32&width=40&height=28&max_error=100&format=json");
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = json::parse(r.body);
  const double bound = j["bound"];
  EXPECT_EQ(r.header("x-spherelet-bound").substr(0, 4), std::to_string(bound).substr(0, 4));
  EXPECT_LE(bound, std::max(100.0, deep_test_service()->header().tolerance));
  ASSERT_EQ(j["values"].size(), 40u * 28u);
  for (int row = 0; row < 28; ++row) {
    for (int col = 0; col < 40; ++col) {
      const LatLon at{32 - (row + 0.5) * 0.25, 80 + (col + 0.5) * 0.25};
      EXPECT_LE(
          std::abs(j["values"][row * 40 + col].get<double>() - *etopo60_source().bilinear(at)),
          bound)
          << at.lat << "," << at.lon;
    }
  }
}

// The GeoTIFF of a box across the antimeridian, read by GDAL: its georeference and values.
TEST(ServerGrid, GeoTiffAcrossTheAntimeridianReadsBackWithGdal) {
  Client c(limited_server().port());
  const Reply r = c.get("/v1/grid?bbox=170,-20,-170,-10&width=40&height=20&max_error=200");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.header("content-type"), "image/tiff; application=geotiff");
  GDALAllRegister();
  const char* name = "/vsimem/server_grid_test.tif";
  VSIFCloseL(VSIFileFromMemBuffer(name, reinterpret_cast<GByte*>(const_cast<char*>(r.body.data())),
                                  r.body.size(), FALSE));
  std::unique_ptr<GDALDataset> d(static_cast<GDALDataset*>(GDALOpen(name, GA_ReadOnly)));
  ASSERT_TRUE(d);
  double gt[6];
  ASSERT_EQ(d->GetGeoTransform(gt), CE_None);
  EXPECT_DOUBLE_EQ(gt[0], 170);
  EXPECT_DOUBLE_EQ(gt[1], 0.5);
  EXPECT_DOUBLE_EQ(gt[3], -10);
  const double bound = std::stod(d->GetMetadataItem("SPHERELET_BOUND"));
  std::vector<float> v(40 * 20);
  ASSERT_EQ(
      d->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, 40, 20, v.data(), 40, 20, GDT_Float32, 0, 0),
      CE_None);
  for (int k = 0; k < 40 * 20; ++k) {
    const double lon = gt[0] + (k % 40 + 0.5) * gt[1];  // past 180 east of the antimeridian
    const LatLon at{gt[3] + (k / 40 + 0.5) * gt[5], lon > 180 ? lon - 360 : lon};
    EXPECT_LE(std::abs(v[k] - *etopo60_source().bilinear(at)), bound + 1e-3)
        << at.lat << "," << at.lon;
  }
  d.reset();
  VSIUnlink(name);
}

TEST(ServerGrid, BadGridsNameTheProblem) {
  Client c(limited_server().port());
  const Reply big = c.get("/v1/grid?bbox=0,0,10,10&width=101&height=100");
  expect_json_error(big, 413, "grid_too_large");
  EXPECT_NE(big.body.find("at most 10000"), std::string::npos) << big.body;
  expect_json_error(c.get("/v1/grid?bbox=0,0,10,10&width=0&height=10"), 400, "bad_parameter");
  expect_json_error(c.get("/v1/grid?bbox=0,0,10,10&width=10&height=1e3"), 400, "bad_parameter");
  expect_json_error(c.get("/v1/grid?bbox=0,0,10,10&width=10&height=10&format=png"), 400,
                    "bad_parameter");
  expect_json_error(c.get("/v1/grid?bbox=0,10,10,0&width=10&height=10"), 400, "bad_parameter");
  expect_json_error(c.get("/v1/grid?width=10&height=10"), 400, "missing_parameter");
  // Nothing disturbed: the .npy of a small box comes next, its 64-byte-aligned header and data.
  const Reply npy = c.get("/v1/grid?bbox=0,0,1,1&width=4&height=3&format=npy");
  ASSERT_EQ(npy.status, 200);
  const size_t header = static_cast<uint8_t>(npy.body[8]) | static_cast<uint8_t>(npy.body[9]) << 8;
  EXPECT_EQ(npy.body.size(), 10 + header + 12 * 4);
}

}  // namespace
}  // namespace spherelet::server::testing
