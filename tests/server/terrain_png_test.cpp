#include "spherelet/server/terrain_png.h"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace spherelet::server {
namespace {

// The PNG read back by libpng's own reader, as 8-bit RGB.
std::vector<uint8_t> read_png(const std::string& bytes, int& width, int& height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  EXPECT_TRUE(png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()))
      << image.message;
  image.format = PNG_FORMAT_RGB;
  width = static_cast<int>(image.width);
  height = static_cast<int>(image.height);
  std::vector<uint8_t> rgb(PNG_IMAGE_SIZE(image));
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) << image.message;
  return rgb;
}

// The encodings' definitions (Mapzen's Terrarium; Mapbox's terrain-RGB), written here.
double terrarium(const uint8_t* p) {
  return p[0] * 256.0 + p[1] + p[2] / 256.0 - 32768.0;
}
double mapbox(const uint8_t* p) {
  return -10000.0 + (p[0] * 65536.0 + p[1] * 256.0 + p[2]) * 0.1;
}

TEST(TerrainPng, ValuesDecodeWithinHalfAStep) {
  std::vector<double> values;
  for (int k = 0; k < 12; ++k) values.push_back(-10900.3 + 1733.123457 * k);  // to 8,164 m
  for (TerrainEncoding e : {TerrainEncoding::kTerrarium, TerrainEncoding::kMapbox}) {
    const TerrainPng png = encode_terrain_png(values, 4, 3, e);
    int w = 0, h = 0;
    const auto rgb = read_png(png.bytes, w, h);
    ASSERT_EQ(w, 4);
    ASSERT_EQ(h, 3);
    for (size_t i = 0; i < values.size(); ++i) {
      const double back =
          e == TerrainEncoding::kTerrarium ? terrarium(&rgb[3 * i]) : mapbox(&rgb[3 * i]);
      // terrain-RGB cannot go below -10,000 m: the first value is clamped, and says so.
      const double clamp = e == TerrainEncoding::kMapbox && values[i] < -10000 ? png.clamped : 0;
      EXPECT_LE(std::abs(back - values[i]), encoding_error(e) + clamp + 1e-9)
          << encoding_name(e) << " " << values[i];
    }
    EXPECT_NEAR(png.clamped, e == TerrainEncoding::kMapbox ? 900.3 - 0.05 : 0.0, 1e-6);
  }
  EXPECT_DOUBLE_EQ(encoding_error(TerrainEncoding::kTerrarium), 1.0 / 512);
  EXPECT_DOUBLE_EQ(encoding_error(TerrainEncoding::kMapbox), 0.05);
}

TEST(TerrainPng, NoDataIsSeaLevel) {
  const std::vector<double> values{std::numeric_limits<double>::quiet_NaN()};
  int w = 0, h = 0;
  const auto rgb =
      read_png(encode_terrain_png(values, 1, 1, TerrainEncoding::kTerrarium).bytes, w, h);
  EXPECT_EQ(terrarium(rgb.data()), 0);
}

TEST(TerrainPng, EncodingNamesParseBack) {
  for (TerrainEncoding e : {TerrainEncoding::kTerrarium, TerrainEncoding::kMapbox}) {
    EXPECT_EQ(parse_terrain_encoding(encoding_name(e)), e);
  }
  EXPECT_FALSE(parse_terrain_encoding("Terrarium"));
  EXPECT_FALSE(parse_terrain_encoding(""));
}

}  // namespace
}  // namespace spherelet::server
