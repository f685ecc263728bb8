#include "spherelet/server/routes.h"

#include <array>
#include <string>

namespace spherelet::server {
namespace {

constexpr std::array<RouteSpec, 16> kBareRoutes = {{
    {Route::kForests, "GET", "/v1/forests", Endpoint::kInfo},
    {Route::kInfo, "GET", "/v1/info", Endpoint::kInfo, true},
    {Route::kPatch, "GET", "/v1/patch/{name}", Endpoint::kPatch, true},
    {Route::kRegion, "GET", "/v1/region", Endpoint::kRegion, true},
    {Route::kElevation, "GET", "/v1/elevation", Endpoint::kElevation, true},
    {Route::kElevationBatch, "POST", "/v1/elevation", Endpoint::kElevation, true},
    {Route::kProfile, "GET", "/v1/profile", Endpoint::kElevation, true},
    {Route::kGrid, "GET", "/v1/grid", Endpoint::kGrid, true},
    {Route::kTileJson, "GET", "/v1/tiles/{encoding}.json", Endpoint::kTile, true},
    {Route::kTile, "GET", "/v1/tiles/{encoding}/{z}/{x}/{y}.png", Endpoint::kTile, true},
    {Route::kMeshLayer, "GET", "/v1/quantized-mesh/layer.json", Endpoint::kTile, true},
    {Route::kMeshTile, "GET", "/v1/quantized-mesh/{z}/{x}/{y}.terrain", Endpoint::kTile, true},
    {Route::kOpenApi, "GET", "/v1/openapi.json", Endpoint::kOther},
    {Route::kHealthz, "GET", "/healthz", Endpoint::kHealthz},
    {Route::kMetrics, "GET", "/metrics", Endpoint::kMetrics},
    {Route::kRoot, "GET", "/", Endpoint::kStatic},
}};

// The bare routes and, for each from a forest, its path under kForestPrefix (the texts made first,
// so that the table's views into them stay put).
struct Table {
  std::vector<std::string> paths;
  std::vector<RouteSpec> specs;
  Table() {
    for (const RouteSpec& r : kBareRoutes) {
      if (r.from_forest)
        paths.push_back(std::string(kForestPrefix) + std::string(r.path.substr(3)));
    }
    specs.assign(kBareRoutes.begin(), kBareRoutes.end());
    size_t next = 0;
    for (const RouteSpec& r : kBareRoutes) {
      if (!r.from_forest) continue;
      RouteSpec scoped = r;
      scoped.path = paths[next++];
      specs.push_back(scoped);
    }
  }
};

const Table& table() {
  static const Table t;
  return t;
}

// The next '/'-separated segment of s (s without its leading '/'), consumed.
std::string_view next_segment(std::string_view& s) {
  const size_t slash = s.find('/');
  const std::string_view seg = s.substr(0, slash);
  s = slash == std::string_view::npos ? std::string_view{} : s.substr(slash + 1);
  return seg;
}

}  // namespace

std::span<const RouteSpec> routes() {
  return table().specs;
}

std::string_view RouteMatch::param(std::string_view name) const {
  for (const auto& [k, v] : params) {
    if (k == name) return v;
  }
  return {};
}

std::optional<RouteMatch> match_path(const RouteSpec& spec, std::string_view path) {
  std::string_view pattern = spec.path;
  if (!path.starts_with('/') || !pattern.starts_with('/')) return std::nullopt;
  if (pattern == "/" || path == "/") {
    if (pattern != path) return std::nullopt;
    return RouteMatch{&spec, {}};
  }
  if (path.ends_with('/') != pattern.ends_with('/')) return std::nullopt;
  pattern.remove_prefix(1);
  path.remove_prefix(1);
  RouteMatch m{&spec, {}};
  while (!pattern.empty() || !path.empty()) {
    if (pattern.empty() || path.empty()) return std::nullopt;
    const std::string_view want = next_segment(pattern), have = next_segment(path);
    if (!want.starts_with('{')) {
      if (want != have) return std::nullopt;
      continue;
    }
    const size_t close = want.find('}');
    const std::string_view name = want.substr(1, close - 1), suffix = want.substr(close + 1);
    if (have.size() <= suffix.size() || !have.ends_with(suffix)) return std::nullopt;
    m.params.emplace_back(name, have.substr(0, have.size() - suffix.size()));
  }
  return m;
}

std::optional<RouteMatch> match_route(std::string_view method, std::string_view path) {
  if (method == "HEAD") method = "GET";
  for (const RouteSpec& spec : routes()) {
    if (spec.method != method) continue;
    if (auto m = match_path(spec, path)) return m;
  }
  return std::nullopt;
}

std::vector<std::string_view> methods_of(std::string_view path) {
  std::vector<std::string_view> out;
  for (const RouteSpec& spec : routes()) {
    if (match_path(spec, path)) out.push_back(spec.method);
  }
  return out;
}

}  // namespace spherelet::server
