#pragma once

// The endpoints beyond the patch stream's own (the OSRM pattern: each parses, validates and calls
// the service facade; errors leave as ApiError, caught once at the router's edge).

#include <string_view>

#include "router.h"
#include "spherelet/server/api_error.h"
#include "spherelet/server/query.h"
#include "spherelet/service/web_mercator.h"

namespace spherelet::server {

// POST /v1/elevation: {"points": [[lat, lon], ...], "max_error": E} (point_service.cpp).
Reply elevation_batch(const Scope& scope, const Request& req);
// GET /v1/profile?path=lat,lon;lat,lon;...&samples=N[&max_error=E] (point_service.cpp).
Reply profile(const Scope& scope, const Request& req, const QueryParams& params);

// GET /v1/grid?bbox=W,S,E,N&width=W&height=H[&max_error=E][&format=geotiff|npy|json]
// (grid_service.cpp).
Reply grid(const Scope& scope, const Request& req, const QueryParams& params);

// GET /v1/tiles/{encoding}.json (tile_service.cpp).
Reply tilejson(const Scope& scope, const Request& req, const QueryParams& params,
               std::string_view encoding);
// GET /v1/tiles/{encoding}/{z}/{x}/{y}.png, the path's pieces as sent (tile_service.cpp).
struct TileText {
  std::string_view z, x, y;
};
// The three numbers of a tile's path (no range check). Throws 400 bad_tile for one that is not a
// whole number.
TileAddress tile_address(const TileText& zxy);
Reply tile(const Scope& scope, const Request& req, const QueryParams& params,
           std::string_view encoding, const TileText& zxy);

// GET /v1/quantized-mesh/layer.json and /v1/quantized-mesh/{z}/{x}/{y}.terrain
// (quantized_mesh_service.cpp).
Reply quantized_mesh_layer(const Scope& scope, const Request& req, const QueryParams& params);
Reply quantized_mesh_tile(const Scope& scope, const Request& req, const QueryParams& params,
                          const TileText& zxy);

// The 404 for a tile of a regional forest that lies wholly outside its footprint, naming both.
ApiError outside_footprint(const ServedForest& forest, const std::string& tile);
// A regional forest's footprint as "west,south,east,north"; "" for a forest of the whole sphere.
std::string footprint_text(const ForestHeader& header);
// GET /v1/openapi.json: the API's OpenAPI 3.1 description (openapi_service.cpp).
Reply openapi(const Request& req, const QueryParams& params);

}  // namespace spherelet::server
