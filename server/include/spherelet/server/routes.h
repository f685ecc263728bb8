#pragma once

// The routes of the HTTP API (docs/http.md): each a method and a path template in OpenAPI's form
// ("/v1/patch/{name}", "/v1/tiles/{encoding}/{z}/{x}/{y}.png"). The router dispatches from this
// table, so it is the whole truth of what is answered; /v1/openapi.json describes every entry
// (tests/server/server_openapi_test.cpp compares the two both ways). Paths outside the API are the
// web client's static files. Every route answered from a forest is also under
// /v1/forests/{forest}/, where {forest} is a name or name@version (docs/http.md, "Forests").

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "spherelet/server/metrics.h"

namespace spherelet::server {

enum class Route : uint8_t {
  kForests,
  kInfo,
  kPatch,
  kRegion,
  kElevation,
  kElevationBatch,
  kProfile,
  kGrid,
  kTileJson,
  kTile,
  kMeshLayer,
  kMeshTile,
  kOpenApi,
  kHealthz,
  kMetrics,
  kRoot,
};

struct RouteSpec {
  Route route;
  std::string_view method;   // "GET" (HEAD too) or "POST"
  std::string_view path;     // the template
  Endpoint endpoint;         // its metrics label
  bool from_forest = false;  // answered from one forest: also under /v1/forests/{forest}/
};

// The table: the bare routes, then each route from a forest again under /v1/forests/{forest}/.
std::span<const RouteSpec> routes();

// The prefix of the routes under a named forest, and its path parameter.
inline constexpr std::string_view kForestPrefix = "/v1/forests/{forest}";

struct RouteMatch {
  const RouteSpec* spec = nullptr;
  // The template's {names} and the path's text there, as sent (not percent-decoded).
  std::vector<std::pair<std::string_view, std::string_view>> params;
  std::string_view param(std::string_view name) const;
};

// Whether `path` fits `pattern`: '/'-separated segments, a {name} taking the whole of a non-empty
// segment or, with text after it ("{y}.png"), the non-empty part before that text.
std::optional<RouteMatch> match_path(const RouteSpec& spec, std::string_view path);

// The route `method` on `path` answers ("HEAD" as "GET"), or nullopt.
std::optional<RouteMatch> match_route(std::string_view method, std::string_view path);

// The methods some route answers on `path` (for 405's Allow), in the table's order.
std::vector<std::string_view> methods_of(std::string_view path);

}  // namespace spherelet::server
