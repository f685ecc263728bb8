// Raster-DEM tiles for MapLibre and Mapbox GL, and their TileJSON (docs/http.md, "Tiles"): each
// tile synthesised on the CPU pool at half a pixel's ground size (or the encoding's step where
// that is coarser), its bound against the source in X-Spherelet-Bound.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "reply.h"
#include "services.h"
#include "shared_state.h"
#include "spherelet/server/api_error.h"
#include "spherelet/server/terrain_png.h"
#include "spherelet/server/wire.h"
#include "spherelet/service/dataset.h"
#include "spherelet/service/elevation_grid.h"

namespace spherelet::server {
namespace {

constexpr int kTilePixels = 256;
constexpr std::string_view kPng = "image/png";

TerrainEncoding encoding_of(std::string_view name) {
  const auto e = parse_terrain_encoding(name);
  if (!e) {
    throw ApiError(404, "unknown_encoding",
                   "unknown tile encoding \"" + std::string(name) + "\" (terrarium, mapbox)");
  }
  return *e;
}

// The scheme and host the client reached us by, for TileJSON's absolute tile URLs.
std::string base_url(const Request& req) {
  const std::string_view host = header(req, http::field::host);
  if (host.empty()) return "";
  const auto proto = req.find("X-Forwarded-Proto");
  const bool https = proto != req.end() && sv(proto->value()) == "https";
  return std::string(https ? "https://" : "http://") + std::string(host);
}

}  // namespace

Reply tilejson(const Scope& scope, const Request& req, const QueryParams& params,
               std::string_view encoding_text) {
  params.allow_only({});
  const TerrainEncoding encoding = encoding_of(encoding_text);
  const ServedForest& forest = *scope.forest;
  // Revalidated even under a versioned base: its tile URLs are absolute, made from the request's
  // Host and X-Forwarded-Proto, and name the forest.
  const std::string tag =
      etag(forest, forest.name + "/" + std::string(encoding_name(encoding)) + ".tilejson");
  const std::string_view life = "no-cache";
  if (none_match(req, tag)) return not_modified(req, Endpoint::kTile, tag, life);
  const ForestService& service = *forest.service;
  const Dataset dataset = describe_dataset(service.header().source);
  const double edge = 85.0511287798066;  // atan(sinh(pi)): Web Mercator's north and south edges
  const double south = base_shape(service.header().shape).closed() ? -edge : 0;
  // A regional forest's tiles lie within its footprint (TileJSON's west, south, east, north).
  nlohmann::json bounds = {-180, south, 180, edge};
  if (const auto& f = service.header().footprint) {
    bounds = {f->west, std::clamp(f->south, south, edge), f->east,
              std::clamp(f->north, south, edge)};
  }
  const nlohmann::json body = {
      {"tilejson", "3.0.0"},
      {"name", "spherelet " + dataset.name + " (" + std::string(encoding_name(encoding)) + ")"},
      {"description",
       "Elevation synthesised from a spherical wavelet forest; each tile within its "
       "X-Spherelet-Bound metres of the source"},
      {"version", forest.digest},
      {"attribution", dataset.attribution},
      {"licence", dataset.licence},
      {"scheme", "xyz"},
      // Under the versioned routes, so every tile is immutable and no cache mixes versions.
      {"tiles",
       {base_url(req) + forest.base + "/tiles/" + std::string(encoding_name(encoding)) +
        "/{z}/{x}/{y}.png"}},
      {"minzoom", 0},
      {"maxzoom", tile_max_zoom(service, kTilePixels)},
      {"bounds", bounds},
      {"tileSize", kTilePixels},
      {"encoding", std::string(encoding_name(encoding))}};
  Reply reply = make_reply(req, Endpoint::kTile, http::status::ok);
  set_body(reply, kJson, body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  reply.response.set(http::field::etag, tag);
  reply.response.set(http::field::cache_control, bsv(life));
  maybe_gzip(reply, req);
  return reply;
}

namespace {

uint32_t tile_number(std::string_view text, std::string_view what) {
  uint32_t n = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
    throw bad_request("bad_tile", std::string(what) + ": not a whole number: \"" +
                                      std::string(text.substr(0, 32)) + "\"");
  }
  return n;
}

// The tile cache's key: the encoding in bit 0, then z (5 bits), x and y (29 bits each); nullopt
// beyond zoom 29, which is not kept.
std::optional<uint64_t> tile_key(TerrainEncoding e, const TileAddress& t) {
  if (t.z > 29) return std::nullopt;
  return uint64_t{t.y} << 35 | uint64_t{t.x} << 6 | uint64_t(t.z) << 1 |
         (e == TerrainEncoding::kMapbox ? 1 : 0);
}

}  // namespace

std::string footprint_text(const ForestHeader& header) {
  if (!header.footprint) return "";
  const LatLonBox& b = *header.footprint;
  // The shortest text that reads back as each number, as /v1/info's JSON has it.
  return format_bound(b.west) + "," + format_bound(b.south) + "," + format_bound(b.east) + "," +
         format_bound(b.north);
}

ApiError outside_footprint(const ServedForest& forest, const std::string& tile) {
  return ApiError(404, "outside_footprint",
                  "tile " + tile + " lies outside the forest's footprint " +
                      footprint_text(forest.service->header()) +
                      " (west,south,east,north; /v1/info): it has no data there");
}

TileAddress tile_address(const TileText& zxy) {
  const uint32_t z = tile_number(zxy.z, "z");
  // Beyond 64 every zoom is out of range alike; kept so, the shift in check_tile stays defined.
  return {z > 64 ? 64 : static_cast<int>(z), tile_number(zxy.x, "x"), tile_number(zxy.y, "y")};
}

Reply tile(const Scope& scope, const Request& req, const QueryParams& params,
           std::string_view encoding_text, const TileText& zxy) {
  params.allow_only({"v"});
  const TerrainEncoding encoding = encoding_of(encoding_text);
  const TileAddress t = tile_address(zxy);
  const std::shared_ptr<const ServedForest>& forest = scope.forest;
  if (const auto why = check_tile(t, tile_max_zoom(*forest->service, kTilePixels))) {
    throw ApiError(404, "no_tile", *why);
  }
  const LatLon nw = tile_point(t, 0, 0), se = tile_point(t, 1, 1);
  if (!forest->service->meets({nw.lon, se.lat, se.lon, nw.lat})) {
    throw outside_footprint(
        *forest, std::to_string(t.z) + "/" + std::to_string(t.x) + "/" + std::to_string(t.y));
  }
  const std::string_view life = versioned_cache_life(scope, params);
  const std::string name = std::string(encoding_name(encoding)) + "/" + std::to_string(t.z) + "/" +
                           std::to_string(t.x) + "/" + std::to_string(t.y);
  const std::string tag = etag(*forest, name);
  if (none_match(req, tag)) return not_modified(req, Endpoint::kTile, tag, life);
  Reply reply = make_reply(req, Endpoint::kTile, http::status::ok);
  reply.response.set(http::field::content_type, bsv(kPng));
  reply.response.set(http::field::etag, tag);
  reply.response.set(http::field::cache_control, bsv(life));
  const auto key = tile_key(encoding, t);
  if (const PatchCache::Value hit = key ? forest->tiles.find(*key) : nullptr) {
    // Made before: answered on the I/O thread, without the CPU pool.
    for (const auto& [field, value] : hit->headers) reply.response.set(field, value);
    reply.response.set("X-Spherelet-Cache", "hit");
    reply.response.body() = hit->body;
    return reply;
  }
  // The forest's version this request began with, to its end.
  reply.finish = [forest, t, encoding, key](Reply& r) {
    const double e = std::max(tile_max_error(t, kTilePixels, forest->service->header().radius),
                              2 * encoding_error(encoding));
    const ElevationGrid g = tile_grid(*forest->service, t, kTilePixels, e);
    TerrainPng png = encode_terrain_png(g.values, g.width, g.height, encoding);
    const double bound = g.bound + encoding_error(encoding) + png.clamped;
    auto made = std::make_shared<PatchCache::Entry>();
    made->headers = {{"X-Spherelet-Bound", bound_text(bound)},
                     {"X-Spherelet-Level", std::to_string(g.level)}};
    for (const auto& [field, value] : made->headers) r.response.set(field, value);
    r.response.set("X-Spherelet-Cache", "miss");
    r.response.body() = png.bytes;
    made->body = std::move(png.bytes);
    if (key) forest->tiles.insert(*key, std::move(made));
  };
  return reply;
}

}  // namespace spherelet::server
