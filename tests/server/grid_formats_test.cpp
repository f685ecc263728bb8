#include "spherelet/server/grid_formats.h"

#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace spherelet::server {
namespace {

// 3 x 2 cells over a box across the antimeridian, one of them without data.
ElevationGrid sample_grid() {
  ElevationGrid g;
  g.width = 3;
  g.height = 2;
  g.values = {1.5, -2.25, 8848, std::numeric_limits<double>::quiet_NaN(), -10994, 0};
  g.bound = 12.5;
  g.level = 9;
  return g;
}
const LatLonBox kBox{179, -1, -178, 1};  // 3 degrees wide, west > east

// The file read back by GDAL itself, from memory.
std::unique_ptr<GDALDataset> open_with_gdal(const std::string& bytes, const char* name) {
  GDALAllRegister();
  VSIFCloseL(VSIFileFromMemBuffer(name, reinterpret_cast<GByte*>(const_cast<char*>(bytes.data())),
                                  bytes.size(), FALSE));
  return std::unique_ptr<GDALDataset>(static_cast<GDALDataset*>(GDALOpen(name, GA_ReadOnly)));
}

TEST(GridFormats, GeoTiffIsGeoreferencedWithItsBoundAndNoData) {
  const ElevationGrid g = sample_grid();
  const std::string tif = encode_grid(g, kBox, 10, "m", GridFormat::kGeoTiff);
  const auto d = open_with_gdal(tif, "/vsimem/grid_formats_test.tif");
  ASSERT_TRUE(d);
  EXPECT_STREQ(d->GetDriver()->GetDescription(), "GTiff");
  ASSERT_EQ(d->GetRasterXSize(), 3);
  ASSERT_EQ(d->GetRasterYSize(), 2);
  double gt[6];
  ASSERT_EQ(d->GetGeoTransform(gt), CE_None);
  EXPECT_DOUBLE_EQ(gt[0], 179);
  EXPECT_DOUBLE_EQ(gt[1], 1);
  EXPECT_DOUBLE_EQ(gt[3], 1);
  EXPECT_DOUBLE_EQ(gt[5], -1);
  const OGRSpatialReference* srs = d->GetSpatialRef();
  ASSERT_NE(srs, nullptr);
  EXPECT_STREQ(srs->GetAuthorityCode(nullptr), "4326");
  EXPECT_STREQ(d->GetMetadataItem("AREA_OR_POINT"), "Area");
  EXPECT_STREQ(d->GetMetadataItem("SPHERELET_BOUND"), "12.5");
  EXPECT_STREQ(d->GetMetadataItem("SPHERELET_MAX_ERROR"), "10");
  GDALRasterBand* band = d->GetRasterBand(1);
  int has = 0;
  EXPECT_TRUE(std::isnan(band->GetNoDataValue(&has)));
  EXPECT_TRUE(has);
  EXPECT_EQ(band->GetRasterDataType(), GDT_Float32);
  float back[6];
  ASSERT_EQ(band->RasterIO(GF_Read, 0, 0, 3, 2, back, 3, 2, GDT_Float32, 0, 0), CE_None);
  for (int i = 0; i < 6; ++i) {
    if (std::isnan(g.values[i])) {
      EXPECT_TRUE(std::isnan(back[i]));
    } else {
      EXPECT_EQ(back[i], static_cast<float>(g.values[i])) << i;
    }
  }
  VSIUnlink("/vsimem/grid_formats_test.tif");
}

// NumPy's format 1.0, parsed here: magic, version, header length, the dict, 64-byte aligned.
TEST(GridFormats, NpyIsNumpysFormatOne) {
  const ElevationGrid g = sample_grid();
  const std::string npy = encode_grid(g, kBox, 10, "m", GridFormat::kNpy);
  ASSERT_EQ(npy.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const size_t header = static_cast<uint8_t>(npy[8]) | static_cast<uint8_t>(npy[9]) << 8;
  EXPECT_EQ((10 + header) % 64, 0u);
  const std::string dict = npy.substr(10, header);
  EXPECT_EQ(dict.back(), '\n');
  EXPECT_NE(dict.find("'descr': '<f4'"), std::string::npos) << dict;
  EXPECT_NE(dict.find("'fortran_order': False"), std::string::npos);
  EXPECT_NE(dict.find("'shape': (2, 3)"), std::string::npos);
  ASSERT_EQ(npy.size(), 10 + header + 6 * 4);
  float third;
  std::memcpy(&third, npy.data() + 10 + header + 2 * 4, 4);
  EXPECT_EQ(third, 8848.0f);
}

TEST(GridFormats, JsonCarriesTheBoxTheBoundAndNullForNoData) {
  const ElevationGrid g = sample_grid();
  const auto j = nlohmann::json::parse(encode_grid(g, kBox, 10, "m", GridFormat::kJsonValues));
  EXPECT_EQ(j["width"], 3);
  EXPECT_EQ(j["height"], 2);
  EXPECT_EQ(j["bound"], 12.5);
  EXPECT_EQ(j["bbox"][0], 179.0);
  EXPECT_EQ(j["values"][2], 8848.0);
  EXPECT_TRUE(j["values"][3].is_null());
}

TEST(GridFormats, NamesParse) {
  EXPECT_EQ(parse_grid_format("geotiff"), GridFormat::kGeoTiff);
  EXPECT_EQ(parse_grid_format("npy"), GridFormat::kNpy);
  EXPECT_EQ(parse_grid_format("json"), GridFormat::kJsonValues);
  EXPECT_FALSE(parse_grid_format("tif"));
  EXPECT_EQ(grid_content_type(GridFormat::kGeoTiff), "image/tiff; application=geotiff");
}

}  // namespace
}  // namespace spherelet::server
