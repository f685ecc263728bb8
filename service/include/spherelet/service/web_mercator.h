#pragma once

// Web Mercator tiles in the XYZ scheme that MapLibre, Mapbox and OpenLayers ask for: at zoom z the
// square world (EPSG:3857, latitudes to +-85.0511 degrees) is cut into 2^z x 2^z tiles, x from the
// antimeridian eastwards, y from the north edge southwards (docs/http.md, "Tiles").

#include <cstdint>
#include <optional>
#include <string>

#include "spherelet/core/sphere.h"

namespace spherelet {

// The mean radius of the earth (IUGG), metres: what ground sizes are measured with until a forest
// records its body.
inline constexpr double kEarthRadius = 6371008.8;

struct TileAddress {
  int z = 0;
  uint32_t x = 0, y = 0;
};

// Why a tile does not exist (z below 0 or above max_zoom, x or y outside 0..2^z - 1), or nullopt.
std::optional<std::string> check_tile(const TileAddress& t, int max_zoom);

// The point of the tile at (u, v), in tile widths from its north-west corner (0.5, 0.5: its
// centre). REQUIRES: check_tile(t, 30) is nullopt.
LatLon tile_point(const TileAddress& t, double u, double v);

// The ground width of one of the tile's `pixels` pixels at latitude `lat` on a sphere of `radius`.
double pixel_ground_size(int z, int pixels, double lat, double radius = kEarthRadius);

// The coarsest zoom whose pixels, `pixels` to a tile, are at most `ground` metres wide at the
// equator (capped at 24).
int zoom_for_ground_size(double ground, int pixels, double radius = kEarthRadius);

}  // namespace spherelet
