#pragma once

// Elevations as the RGB PNG tiles of raster-dem map sources (docs/http.md, "Tiles"):
//   terrarium (Mapzen):     value = R * 256 + G + B / 256 - 32768       (steps of 1/256 m)
//   mapbox (terrain-RGB):   value = -10000 + (R * 65536 + G * 256 + B) / 10   (steps of 0.1 m)
// Each value is rounded to the nearest step, so the encoding adds at most half a step; values
// beyond the encoding's range are clamped to it, and the clamp is reported.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace spherelet::server {

enum class TerrainEncoding { kTerrarium, kMapbox };

// "terrarium" or "mapbox", else nullopt.
std::optional<TerrainEncoding> parse_terrain_encoding(std::string_view name);
std::string_view encoding_name(TerrainEncoding e);

// Half the encoding's step: the most rounding adds to a value.
double encoding_error(TerrainEncoding e);

struct TerrainPng {
  std::string bytes;   // the PNG file
  double clamped = 0;  // the largest distance a value was moved to fit the encoding's range
};

// `values`, width x height row by row from the top, as an 8-bit RGB PNG; NaN (no data) is
// written as 0 m. Throws std::runtime_error if libpng fails. REQUIRES: values.size() = width *
// height, both > 0.
TerrainPng encode_terrain_png(const std::vector<double>& values, int width, int height,
                              TerrainEncoding e);

}  // namespace spherelet::server
