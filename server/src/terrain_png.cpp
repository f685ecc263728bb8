#include "spherelet/server/terrain_png.h"

#include <png.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace spherelet::server {
namespace {

struct Code {
  double offset;  // the value of code 0
  double step;    // metres per code
};

Code code_of(TerrainEncoding e) {
  return e == TerrainEncoding::kTerrarium ? Code{-32768.0, 1.0 / 256} : Code{-10000.0, 0.1};
}

constexpr double kMaxCode = (1 << 24) - 1;  // 24 bits: R, G, B

}  // namespace

std::optional<TerrainEncoding> parse_terrain_encoding(std::string_view name) {
  if (name == "terrarium") return TerrainEncoding::kTerrarium;
  if (name == "mapbox") return TerrainEncoding::kMapbox;
  return std::nullopt;
}

std::string_view encoding_name(TerrainEncoding e) {
  return e == TerrainEncoding::kTerrarium ? "terrarium" : "mapbox";
}

double encoding_error(TerrainEncoding e) {
  return code_of(e).step / 2;
}

TerrainPng encode_terrain_png(const std::vector<double>& values, int width, int height,
                              TerrainEncoding e) {
  assert(width > 0 && height > 0 && values.size() == static_cast<size_t>(width) * height);
  const Code c = code_of(e);
  TerrainPng out;
  std::vector<uint8_t> rgb(values.size() * 3);
  for (size_t i = 0; i < values.size(); ++i) {
    const double v = std::isnan(values[i]) ? 0.0 : values[i];
    const double code = std::clamp(std::round((v - c.offset) / c.step), 0.0, kMaxCode);
    out.clamped = std::max(out.clamped, std::abs(c.offset + code * c.step - v) - c.step / 2);
    const auto n = static_cast<uint32_t>(code);
    rgb[3 * i] = static_cast<uint8_t>(n >> 16);
    rgb[3 * i + 1] = static_cast<uint8_t>(n >> 8);
    rgb[3 * i + 2] = static_cast<uint8_t>(n);
  }
  // libpng's simplified API: no setjmp here, errors come back in the image's message.
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, rgb.data(), 0, nullptr)) {
    throw std::runtime_error(std::string("libpng: ") + image.message);
  }
  out.bytes.resize(size);
  if (!png_image_write_to_memory(&image, out.bytes.data(), &size, 0, rgb.data(), 0, nullptr)) {
    throw std::runtime_error(std::string("libpng: ") + image.message);
  }
  out.bytes.resize(size);
  out.clamped = std::max(out.clamped, 0.0);
  return out;
}

}  // namespace spherelet::server
