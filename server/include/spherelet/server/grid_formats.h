#pragma once

// A longitude/latitude grid of elevations (service/elevation_grid.h) as a file others read
// (docs/http.md, "Grids"): GeoTIFF (libtiff + libgeotiff: float32, EPSG:4326, pixel-is-area,
// NaN as NODATA, the bound and the error asked in GDAL's metadata tag), NumPy's .npy (float32,
// rows from the north) or JSON. Used by /v1/grid and `spherelet export`.

#include <optional>
#include <string>
#include <string_view>

#include "spherelet/core/region.h"
#include "spherelet/service/elevation_grid.h"

namespace spherelet::server {

enum class GridFormat { kGeoTiff, kNpy, kJsonValues };

// "geotiff", "npy" or "json", else nullopt.
std::optional<GridFormat> parse_grid_format(std::string_view name);
std::string_view grid_content_type(GridFormat f);

// `g`, sampled over `box` (box_grid) at `max_error`, as a file of format `f`. The grid's bound
// travels inside it (GeoTIFF metadata SPHERELET_BOUND, .npy none: the server's header carries it,
// JSON "bound"). Throws std::runtime_error if libtiff fails. REQUIRES: g from box_grid(box).
std::string encode_grid(const ElevationGrid& g, const LatLonBox& box, double max_error,
                        const std::string& units, GridFormat f);

}  // namespace spherelet::server
