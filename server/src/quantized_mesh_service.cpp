// Cesium quantized-mesh-1.0 terrain (docs/http.md, "Quantized mesh"): layer.json and tiles of
// 65 x 65 posts in the geographic scheme, each at the geometric error Cesium assumes of its zoom,
// synthesised on the CPU pool; the bound against the source in X-Spherelet-Bound.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "reply.h"
#include "services.h"
#include "spherelet/server/api_error.h"
#include "spherelet/server/gzip.h"
#include "spherelet/server/quantized_mesh.h"
#include "spherelet/service/dataset.h"
#include "spherelet/service/elevation_grid.h"

namespace spherelet::server {
namespace {

constexpr int kPosts = 65;
constexpr std::string_view kMeshType = "application/vnd.quantized-mesh";

// layer.json's tile ranges at zoom z: every tile, or those that meet a regional forest's
// footprint (two ranges of x when it crosses the antimeridian), so that Cesium asks for no other.
// Both tiles of zoom 0 are always listed (and served, flat outside the footprint): Cesium cannot
// draw a root tile it may not load, nor anything under it.
nlohmann::json available_at(int z, const std::optional<LatLonBox>& footprint) {
  const uint64_t columns = uint64_t{2} << z, rows = uint64_t{1} << z;
  auto range = [](uint64_t x0, uint64_t y0, uint64_t x1, uint64_t y1) {
    return nlohmann::json{{"startX", x0}, {"startY", y0}, {"endX", x1}, {"endY", y1}};
  };
  // json::array, not braces: one json in braces is a copy of it under clang, an array under gcc.
  if (!footprint || z == 0) return nlohmann::json::array({range(0, 0, columns - 1, rows - 1)});
  const double size = 180.0 / static_cast<double>(rows);  // degrees per tile, both ways
  // The tile holding a west or south edge, and the last one starting before an east or north
  // edge (a tile that only touches the footprint is left out).
  auto first = [size](double degrees, uint64_t count) {
    return std::min(count - 1, static_cast<uint64_t>(std::max(0.0, std::floor(degrees / size))));
  };
  auto last = [size](double degrees, uint64_t count) {
    return std::min(count - 1, static_cast<uint64_t>(std::max(0.0, std::ceil(degrees / size) - 1)));
  };
  const LatLonBox& f = *footprint;
  const uint64_t y0 = first(f.south + 90, rows), y1 = last(f.north + 90, rows);
  const uint64_t x0 = first(f.west + 180, columns), x1 = last(f.east + 180, columns);
  if (f.west <= f.east)
    return nlohmann::json::array({range(x0, y0, std::max(x0, x1), std::max(y0, y1))});
  return nlohmann::json::array(
      {range(0, y0, x1, std::max(y0, y1)), range(x0, y0, columns - 1, std::max(y0, y1))});
}

}  // namespace

Reply quantized_mesh_layer(const Scope& scope, const Request& req, const QueryParams& params) {
  params.allow_only({});
  const ServedForest& forest = *scope.forest;
  // Versioned or not, the tile template differs (below).
  const std::string tag = etag(forest, scope.versioned ? "layer.json" : "layer.json?v");
  const std::string_view life = cache_life(scope, "no-cache");
  if (none_match(req, tag)) return not_modified(req, Endpoint::kTile, tag, life);
  const int max_zoom = geographic_max_zoom(*forest.service, kPosts);
  const std::optional<LatLonBox>& footprint = forest.service->header().footprint;
  nlohmann::json available = nlohmann::json::array();
  for (int z = 0; z <= max_zoom; ++z) available.push_back(available_at(z, footprint));
  const Dataset dataset = describe_dataset(forest.service->header().source);
  // Relative to this file; under an unversioned path the tiles name the version as ?v=, so that
  // each is immutable all the same.
  const std::string tiles =
      "{z}/{x}/{y}.terrain" + (scope.versioned ? std::string() : "?v=" + forest.digest);
  const nlohmann::json body = {
      {"tilejson", "2.1.0"},
      {"name", "spherelet " + dataset.name},
      {"attribution", dataset.attribution},
      {"format", "quantized-mesh-1.0"},
      {"version", "1.0.0"},
      {"scheme", "tms"},
      {"projection", "EPSG:4326"},
      {"bounds", footprint ? nlohmann::json{footprint->west, footprint->south, footprint->east,
                                            footprint->north}
                           : nlohmann::json{-180, -90, 180, 90}},
      {"minzoom", 0},
      {"maxzoom", max_zoom},
      {"tiles", {tiles}},
      {"extensions", {"octvertexnormals"}},
      {"available", available}};
  Reply reply = make_reply(req, Endpoint::kTile, http::status::ok);
  set_body(reply, kJson, body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  reply.response.set(http::field::etag, tag);
  reply.response.set(http::field::cache_control, bsv(life));
  maybe_gzip(reply, req);
  return reply;
}

Reply quantized_mesh_tile(const Scope& scope, const Request& req, const QueryParams& params,
                          const TileText& zxy) {
  params.allow_only({"v"});
  const TileAddress t = tile_address(zxy);
  const ServedForest& forest = *scope.forest;
  if (const auto why = check_geographic_tile(t, geographic_max_zoom(*forest.service, kPosts))) {
    throw ApiError(404, "no_tile", *why);
  }
  if (t.z > 0 && !forest.service->meets(geographic_tile_box(t))) {
    throw outside_footprint(
        forest, std::to_string(t.z) + "/" + std::to_string(t.x) + "/" + std::to_string(t.y));
  }
  const std::string_view life = versioned_cache_life(scope, params);
  // Cesium asks for the normals in Accept when layer.json offers them.
  const bool normals =
      header(req, http::field::accept).find("octvertexnormals") != std::string_view::npos;
  const bool gzip = accepts_gzip(header(req, http::field::accept_encoding));
  // "qm2": tiles on the forest's body (before, WGS 84 on every body), so that a cache holding the
  // old bytes of a Mars forest under its immutable URL does not answer 304 for them.
  const std::string tag =
      etag(forest, "qm2/" + std::to_string(t.z) + "/" + std::to_string(t.x) + "/" +
                       std::to_string(t.y) + (normals ? "n" : "") + (gzip ? ".gz" : ""));
  if (none_match(req, tag)) return not_modified(req, Endpoint::kTile, tag, life);
  Reply reply = make_reply(req, Endpoint::kTile, http::status::ok);
  reply.response.set(
      http::field::content_type,
      normals ? "application/vnd.quantized-mesh;extensions=octvertexnormals" : bsv(kMeshType));
  reply.response.set(http::field::etag, tag);
  reply.response.set(http::field::cache_control, bsv(life));
  reply.response.set(http::field::vary, "Accept, Accept-Encoding");
  reply.finish = [service = forest.service, t, normals, gzip](Reply& r) {
    const LatLonBox box = geographic_tile_box(t);
    const ForestHeader& h = service->header();
    const MeshEllipsoid e = mesh_ellipsoid(h.body, h.radius);
    const ElevationGrid g =
        vertex_grid(*service, box, kPosts, kPosts, geographic_tile_error(t.z, kPosts, e.a));
    r.response.body() = encode_quantized_mesh(g, box, normals, e);
    r.response.set("X-Spherelet-Bound", bound_text(g.bound));
    if (gzip) {
      r.response.set(http::field::content_encoding, "gzip");
      r.response.body() = gzip_compress(r.response.body());
    }
  };
  return reply;
}

}  // namespace spherelet::server
