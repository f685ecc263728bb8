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

void append(png_structp png, png_bytep data, size_t size) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), size);
}
void flush(png_structp) {}
// What libpng said before it jumped back: volatile, as an object changed between setjmp and
// longjmp must be to keep its value.
struct Failure {
  const char* volatile message = nullptr;
};
void fail(png_structp png, png_const_charp message) {
  static_cast<Failure*>(png_get_error_ptr(png))->message = message;
  png_longjmp(png, 1);
}

// 8-bit RGB rows into *out (reserved beforehand, so that appending never allocates), or the
// reason libpng gave. The rows are filtered by Sub, the left neighbour's difference, and deflated
// at zlib's level 6: on terrain it beats libpng's choice among all five filters row by row, in
// bytes (17 % fewer at zoom 12, 19 % at zoom 9, within 2 % at the coarse zooms) and in time (30 %
// less; docs/http.md, "Tiles"). libpng reports errors by longjmp: nothing in this frame has a
// destructor.
const char* write_rgb_png(const uint8_t* rgb, int width, int height, std::string* out) {
  // At worst deflate stores the filtered rows (a byte a row more than the pixels) in blocks of
  // 64 KiB with 5 bytes each, in IDAT chunks of 8 KiB with 12: within raw / 256 of them.
  const size_t raw = size_t(height) * (size_t(width) * 3 + 1);
  out->reserve(raw + raw / 256 + 4096);
  Failure failure;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &failure, fail, nullptr);
  if (png == nullptr) return "out of memory";
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return "out of memory";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return failure.message != nullptr ? failure.message : "out of memory";
  }
  png_set_write_fn(png, out, append, flush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  for (int r = 0; r < height; ++r) {
    png_write_row(png, rgb + size_t(r) * size_t(width) * 3);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return nullptr;
}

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
  if (const char* why = write_rgb_png(rgb.data(), width, height, &out.bytes)) {
    throw std::runtime_error(std::string("libpng: ") + why);
  }
  out.clamped = std::max(out.clamped, 0.0);
  return out;
}

}  // namespace spherelet::server
