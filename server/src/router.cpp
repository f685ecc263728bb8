#include "router.h"

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "region_stream.h"
#include "reply.h"
#include "services.h"
#include "spherelet/server/api_error.h"
#include "spherelet/server/gzip.h"
#include "spherelet/server/patch_body.h"
#include "spherelet/server/query.h"
#include "spherelet/server/routes.h"
#include "spherelet/server/wire.h"

namespace spherelet::server {
namespace {

constexpr std::string_view kProtobuf = "application/x-protobuf; messageType=\"spherelet.v1.Patch\"";
constexpr std::string_view kProtobufInfo =
    "application/x-protobuf; messageType=\"spherelet.v1.Info\"";
constexpr std::string_view kProtobufStream =
    "application/x-protobuf; messageType=\"spherelet.v1.Patch\"; delimited=true";
constexpr std::string_view kPreflightMaxAge = "86400";  // seconds: a day
constexpr std::string_view kServerName = "spherelet/0.1";

std::optional<std::string> format_of(const QueryParams& params) {
  const std::string* f = params.find("format");
  if (f == nullptr) return std::nullopt;
  if (*f != "json" && *f != "protobuf") {
    throw bad_request("bad_parameter", "format: expected 'json' or 'protobuf'");
  }
  return *f;
}

// A regional forest's footprint as /v1/info has it; null for a forest of the whole sphere.
nlohmann::json footprint_json(const ForestHeader& h) {
  if (!h.footprint) return nullptr;
  const LatLonBox& b = *h.footprint;
  return {{"west", b.west}, {"south", b.south}, {"east", b.east}, {"north", b.north}};
}

// GET /v1/forests: every forest held, the default first, each with its version and the base of
// its versioned routes (docs/http.md, "Forests").
Reply forests(SharedState& state, const Request& req, const QueryParams& params) {
  params.allow_only({});
  const std::vector<std::shared_ptr<const ServedForest>> all = state.forests.all();
  nlohmann::json list = nlohmann::json::array();
  for (const auto& f : all) {
    const ForestHeader& h = f->service->header();
    list.push_back({{"name", f->name},
                    {"version", f->digest},
                    {"default", f == all.front()},
                    {"dataset", h.source},
                    {"shape", std::string(shape_name(h.shape))},
                    {"basis", std::string(basis_name(h.basis))},
                    {"level", h.level},
                    {"max_level", h.has_deep_levels() ? h.deep_level : h.level},
                    {"tolerance", h.bounds_against_source() ? h.tolerance : 0.0},
                    {"units", h.units},
                    {"body", h.body},
                    {"radius", h.radius},
                    {"footprint", footprint_json(h)},
                    {"base", f->base},
                    {"info", f->base + "/info"}});
  }
  const nlohmann::json body = {{"default", all.front()->name}, {"forests", list}};
  std::string text = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const std::string tag = "\"forests-" + fnv_hex(text) + "\"";
  if (none_match(req, tag)) return not_modified(req, Endpoint::kInfo, tag, "no-cache");
  Reply reply = make_reply(req, Endpoint::kInfo, http::status::ok);
  set_body(reply, kJson, std::move(text));
  reply.response.set(http::field::etag, tag);
  reply.response.set(http::field::cache_control, "no-cache");
  maybe_gzip(reply, req);
  return reply;
}

Reply info(const Scope& scope, const Request& req, const QueryParams& params) {
  params.allow_only({"format"});
  const bool proto = format_of(params).value_or("json") == "protobuf";
  const ServedForest& forest = *scope.forest;
  // The body names the forest and its base: the same file under another name is another body.
  const std::string tag = etag(forest, forest.name + (proto ? "/info.pb" : "/info"));
  const std::string_view life = cache_life(scope, "no-cache");
  if (none_match(req, tag)) return not_modified(req, Endpoint::kInfo, tag, life);
  Reply reply = make_reply(req, Endpoint::kInfo, http::status::ok);
  set_body(reply, proto ? kProtobufInfo : kJson, proto ? forest.info_proto : forest.info_json);
  reply.response.set(http::field::etag, tag);
  reply.response.set(http::field::cache_control, bsv(life));
  maybe_gzip(reply, req);
  return reply;
}

TriangleId parse_patch_name(const ServedForest& forest, std::string_view encoded) {
  const auto name = percent_decode(encoded);
  if (!name) throw bad_request("bad_name", "malformed percent-escape in the triangle name");
  std::string why;
  const auto id = TriangleId::parse(*name, &why);
  if (!id) throw bad_request("bad_name", "bad triangle name: " + why);
  const ForestHeader& h = forest.service->header();
  const int deepest = h.has_deep_levels() ? h.deep_level : h.level;
  if (id->level() > deepest) {
    throw bad_request("bad_name", "level " + std::to_string(id->level()) +
                                      " is finer than the forest's finest level " +
                                      std::to_string(deepest));
  }
  return *id;
}

ApiError no_patch(TriangleId id) {
  return ApiError(
      404, "not_found",
      "no patch for triangle " + id.to_string() + " (see patch_levels and deep_band in /v1/info)");
}

Reply patch(const Scope& scope, const Request& req, const QueryParams& params,
            std::string_view name) {
  params.allow_only({"max_error", "format"});
  // max_error is accepted and checked, but a patch is indivisible (DESIGN.md "Patches": what is
  // sent must never be re-sent in another form), so it does not change the body.
  if (const std::string* e = params.find("max_error")) parse_max_error(*e, "max_error");
  const bool json = format_of(params).value_or("protobuf") == "json";
  const ServedForest& forest = *scope.forest;
  const TriangleId id = parse_patch_name(forest, name);
  if (!forest.service->has_patch(id)) throw no_patch(id);  // cuts nothing: a 304 stays cheap
  const bool gzip = !json && accepts_gzip(header(req, http::field::accept_encoding));
  const std::string tag = etag(forest, id.to_string() + (json ? ".json" : gzip ? ".gz" : ""));
  const std::string plain_tag = etag(forest, id.to_string());
  const std::string_view life = cache_life(scope, kRevalidate);
  if (none_match(req, tag) || (!json && none_match(req, plain_tag))) {
    return not_modified(req, Endpoint::kPatch, tag, life);
  }
  Reply reply = make_reply(req, Endpoint::kPatch, http::status::ok);
  reply.response.set(http::field::cache_control, bsv(life));
  reply.response.set(http::field::vary, "Accept-Encoding");
  if (json) {
    const std::optional<spherelet::v1::Patch> message = patch_message(*forest.service, id);
    if (!message) throw no_patch(id);
    set_body(reply, kJson, to_json(*message));
    reply.response.set(http::field::etag, tag);
    maybe_gzip(reply, req);
    return reply;
  }
  const PatchCache::Value body =
      patch_body(*forest.service, id, gzip, forest.cache, scope.state.metrics);
  if (body == nullptr) throw no_patch(id);
  set_body(reply, kProtobuf, body->body);
  if (body->gzip) reply.response.set(http::field::content_encoding, "gzip");
  reply.response.set(http::field::etag, body->gzip ? tag : plain_tag);
  return reply;
}

// The region's validator: the forest's digest and the query's numbers, exactly.
std::string region_tag(const ServedForest& forest, const LatLonBox& box, double e,
                       std::optional<double> have, bool deep, bool gzip) {
  char text[256];
  std::snprintf(text, sizeof text, "%.17g,%.17g,%.17g,%.17g;%.17g;%.17g;%d;%d", box.west, box.south,
                box.east, box.north, e, have.value_or(-1), deep ? 1 : 0, gzip ? 1 : 0);
  return etag(forest, "region-" + fnv_hex(text));
}

Reply region(const Scope& scope, const Request& req, const QueryParams& params) {
  params.allow_only({"bbox", "max_error", "have", "deep"});
  const LatLonBox box = parse_bbox(params.require("bbox"));
  const double e = parse_max_error(params.require("max_error"), "max_error");
  std::optional<double> have;
  if (const std::string* h = params.find("have")) have = parse_max_error(*h, "have");
  bool deep = false;
  if (const std::string* d = params.find("deep")) deep = parse_flag(*d, "deep");
  if (const auto why = check_box(box)) throw bad_request("bad_parameter", "bbox: " + *why);
  const bool gzip = accepts_gzip(header(req, http::field::accept_encoding));
  const std::string tag = region_tag(*scope.forest, box, e, have, deep, gzip);
  const std::string_view life = cache_life(scope, kRevalidate);
  if (none_match(req, tag)) return not_modified(req, Endpoint::kRegion, tag, life);
  Reply reply = make_reply(req, Endpoint::kRegion, http::status::ok);
  reply.response.set(http::field::content_type, bsv(kProtobufStream));
  reply.response.set(http::field::cache_control, bsv(life));
  reply.response.set("X-Spherelet-Forest-Version", scope.forest->digest);
  reply.response.set(http::field::etag, tag);
  reply.response.set(http::field::vary, "Accept-Encoding");
  if (gzip) reply.response.set(http::field::content_encoding, "gzip");
  reply.response.chunked(true);
  if (!reply.head_only) {
    reply.stream = std::make_shared<RegionStream>(scope, box, e, have, deep, gzip);
  }
  return reply;
}

Reply elevation(const Scope& scope, const Request& req, const QueryParams& params) {
  params.allow_only({"lat", "lon", "max_error"});
  const double lat = parse_latitude(params.require("lat"));
  const double lon = parse_longitude(params.require("lon"));
  double e = 0;
  if (const std::string* m = params.find("max_error")) e = parse_max_error(*m, "max_error");
  const ForestService& service = *scope.forest->service;
  const std::optional<Elevation> r = service.elevation(LatLon{lat, lon}, e);
  if (!r) throw ApiError(404, "outside_forest", "the forest does not cover that point");
  nlohmann::json body = {{"lat", lat},
                         {"lon", lon},
                         {"max_error", e},
                         {"value", r->value},
                         {"bound", r->bound},
                         {"level", r->level},
                         {"units", service.header().units}};
  Reply reply = make_reply(req, Endpoint::kElevation, http::status::ok);
  set_body(reply, kJson, body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  reply.response.set(http::field::cache_control, bsv(cache_life(scope, kRevalidate)));
  return reply;
}

Reply healthz(SharedState& state, const Request& req, const QueryParams& params) {
  params.allow_only({});
  const bool stopping = state.stopping.load();
  Reply reply = make_reply(req, Endpoint::kHealthz,
                           stopping ? http::status::service_unavailable : http::status::ok);
  set_body(reply, "text/plain; charset=utf-8", stopping ? "stopping\n" : "ok\n");
  reply.response.set(http::field::cache_control, "no-store");
  return reply;
}

Reply metrics(SharedState& state, const Request& req, const QueryParams& params) {
  params.allow_only({});
  Reply reply = make_reply(req, Endpoint::kMetrics, http::status::ok);
  set_body(reply, "text/plain; version=0.0.4; charset=utf-8", state.metrics.render());
  reply.response.set(http::field::cache_control, "no-store");
  maybe_gzip(reply, req);
  return reply;
}

constexpr std::string_view kHomePage = R"(<!doctype html>
<html><head><meta charset="utf-8"><title>spherelet</title></head>
<body><h1>spherelet</h1>
<p>This server was started without <code>--web DIR</code>, so the web client is not served.
The HTTP API (docs/http.md):</p>
<ul><li><a href="/v1/openapi.json">/v1/openapi.json</a>: every route, described</li>
<li><a href="/v1/info">/v1/info</a></li>
<li>/v1/patch/{name}?max_error=E</li>
<li>/v1/region?bbox=west,south,east,north&amp;max_error=E[&amp;have=E0][&amp;deep=1]</li>
<li><a href="/v1/elevation?lat=27.988&amp;lon=86.925">/v1/elevation?lat=..&amp;lon=..</a>
(and POST {"points": [[lat, lon], ...]})</li>
<li>/v1/profile?path=lat,lon;lat,lon&amp;samples=N</li>
<li>/v1/grid?bbox=W,S,E,N&amp;width=W&amp;height=H&amp;format=geotiff|npy|json</li>
<li><a href="/v1/tiles/terrarium.json">/v1/tiles/terrarium.json</a>,
<a href="/v1/tiles/mapbox.json">/v1/tiles/mapbox.json</a>: raster-dem tiles</li>
<li><a href="/v1/quantized-mesh/layer.json">/v1/quantized-mesh/layer.json</a>: Cesium terrain</li>
<li><a href="/healthz">/healthz</a>, <a href="/metrics">/metrics</a></li></ul></body></html>
)";

std::string read_file(const std::filesystem::path& path, uint64_t size) {
  std::ifstream in(path, std::ios::binary);
  std::string data(size, '\0');
  if (!in.read(data.data(), static_cast<std::streamsize>(size))) {
    throw std::runtime_error("cannot read " + path.filename().string());
  }
  return data;
}

bool compressible(std::string_view type) {
  return type.starts_with("text/") || type.starts_with("application/json") ||
         type.starts_with("application/wasm") || type.starts_with("image/svg");
}

Reply static_file(SharedState& state, const Request& req, std::string_view path) {
  if (!state.web) {
    if (path != "/") throw ApiError(404, "not_found", "no such resource");
    Reply reply = make_reply(req, Endpoint::kStatic, http::status::ok);
    set_body(reply, "text/html; charset=utf-8", std::string(kHomePage));
    reply.response.set(http::field::cache_control, "no-cache");
    return reply;
  }
  const auto file = state.web->resolve(path);
  if (!file) throw ApiError(404, "not_found", "no such file");
  const bool gzip =
      compressible(file->content_type) && accepts_gzip(header(req, http::field::accept_encoding));
  const std::string tag = gzip ? file->etag.substr(0, file->etag.size() - 1) + "-gz\"" : file->etag;
  if (none_match(req, tag)) return not_modified(req, Endpoint::kStatic, tag, "no-cache");
  Reply reply = make_reply(req, Endpoint::kStatic, http::status::ok);
  reply.response.set(http::field::content_type, bsv(file->content_type));
  reply.response.set(http::field::cache_control, "no-cache");
  reply.response.set(http::field::etag, tag);
  if (compressible(file->content_type)) reply.response.set(http::field::vary, "Accept-Encoding");
  if (gzip) reply.response.set(http::field::content_encoding, "gzip");
  // Disk reads and gzip run on the CPU pool, never on an I/O thread.
  reply.finish = [path = file->path, size = file->size, gzip](Reply& r) {
    r.response.body() = read_file(path, size);
    if (gzip) r.response.body() = gzip_compress(r.response.body());
  };
  return reply;
}

Reply options_reply(const Request& req) {
  Reply reply = make_reply(req, Endpoint::kOther, http::status::no_content);
  reply.response.set(http::field::access_control_allow_methods, "GET, HEAD, POST, OPTIONS");
  reply.response.set(http::field::access_control_allow_headers,
                     "If-None-Match, Accept-Encoding, Content-Type");
  reply.response.set(http::field::access_control_max_age, bsv(kPreflightMaxAge));
  return reply;
}

// The metrics label of a path that no route answers with the request's method.
Endpoint endpoint_of(std::string_view path) {
  const std::vector<std::string_view> methods = methods_of(path);
  if (!methods.empty()) {
    for (const RouteSpec& spec : routes()) {
      if (match_path(spec, path)) return spec.endpoint;
    }
  }
  if (path == "/v1" || path.starts_with("/v1/")) return Endpoint::kOther;
  return Endpoint::kStatic;
}

std::string join(const std::vector<std::string_view>& methods) {
  std::string out;
  for (std::string_view m : methods) {
    if (m == "GET") out += "GET, HEAD, ";
    if (m != "GET") out += std::string(m) + ", ";
  }
  return out + "OPTIONS";
}

Reply method_not_allowed(const Request& req, std::string_view path) {
  const std::vector<std::string_view> methods = methods_of(path);
  const std::string allow = join(methods.empty() ? std::vector<std::string_view>{"GET"} : methods);
  Reply reply = error_reply(405, "method_not_allowed", "only " + allow + " are allowed here",
                            req.version(), endpoint_of(path));
  reply.response.keep_alive(req.keep_alive());
  reply.response.set(http::field::allow, allow);
  return reply;
}

// The routes of the server itself, answered from no forest.
Reply dispatch_server(SharedState& s, const Request& req, const RouteMatch& m,
                      const QueryParams& params) {
  switch (m.spec->route) {
    case Route::kForests:
      return forests(s, req, params);
    case Route::kOpenApi:
      return openapi(req, params);
    case Route::kHealthz:
      return healthz(s, req, params);
    case Route::kMetrics:
      return metrics(s, req, params);
    case Route::kRoot:
      return static_file(s, req, "/");
    default:
      break;
  }
  throw ApiError(404, "not_found", "no such endpoint (see /v1/openapi.json)");
}

// The forest a route answers from, one snapshot for the whole request: the default one for a bare
// route; under kForestPrefix, {forest} as a name, or name@version for the immutable routes.
Scope scope_of(const std::shared_ptr<SharedState>& state, const RouteMatch& m) {
  Scope scope{*state, state, nullptr, false};
  if (!m.spec->path.starts_with(kForestPrefix)) {
    scope.forest = state->forests.default_forest();
    return scope;
  }
  const auto text = percent_decode(m.param("forest"));
  if (!text) throw bad_request("bad_forest", "malformed percent-escape in the forest's name");
  const size_t at = text->find('@');
  const std::string name = text->substr(0, at);
  scope.forest = state->forests.find(name);
  if (!scope.forest) {
    throw ApiError(404, "unknown_forest",
                   "no forest called '" + name.substr(0, 64) + "' here (see /v1/forests)");
  }
  if (at == std::string::npos) return scope;
  const std::string version = text->substr(at + 1);
  if (version != scope.forest->digest) {
    throw ApiError(404, "unknown_version",
                   "forest '" + name + "' is at version " + scope.forest->digest + " here, not '" +
                       version.substr(0, 64) + "' (see /v1/forests)");
  }
  scope.versioned = true;
  return scope;
}

Reply dispatch(const std::shared_ptr<SharedState>& state, const Request& req, const RouteMatch& m,
               const QueryParams& params) {
  SharedState& s = *state;
  if (!m.spec->from_forest) return dispatch_server(s, req, m, params);
  const Scope scope = scope_of(state, m);
  switch (m.spec->route) {
    case Route::kInfo:
      return info(scope, req, params);
    case Route::kPatch:
      return patch(scope, req, params, m.param("name"));
    case Route::kRegion:
      return region(scope, req, params);
    case Route::kElevation:
      return elevation(scope, req, params);
    case Route::kElevationBatch:
      params.allow_only({});
      return elevation_batch(scope, req);
    case Route::kProfile:
      return profile(scope, req, params);
    case Route::kGrid:
      return grid(scope, req, params);
    case Route::kTileJson:
      return tilejson(scope, req, params, m.param("encoding"));
    case Route::kTile:
      return tile(scope, req, params, m.param("encoding"),
                  {m.param("z"), m.param("x"), m.param("y")});
    case Route::kMeshLayer:
      return quantized_mesh_layer(scope, req, params);
    case Route::kMeshTile:
      return quantized_mesh_tile(scope, req, params, {m.param("z"), m.param("x"), m.param("y")});
    default:
      break;
  }
  throw ApiError(404, "not_found", "no such endpoint (see /v1/openapi.json)");
}

// The routes table (routes.h) first; then the web folder for paths outside the API.
Reply route(const std::shared_ptr<SharedState>& state, const Request& req) {
  const Target target = split_target(sv(req.target()));
  if (req.method() == http::verb::options) return options_reply(req);
  const std::string_view method = sv(req.method_string());
  if (const auto m = match_route(method, target.path)) {
    return dispatch(state, req, *m, QueryParams::parse(target.query));
  }
  const bool api = target.path == "/v1" || target.path.starts_with("/v1/") ||
                   target.path == "/healthz" || target.path == "/metrics";
  if (!methods_of(target.path).empty() ||
      (req.method() != http::verb::get && req.method() != http::verb::head)) {
    return method_not_allowed(req, target.path);
  }
  if (api) throw ApiError(404, "not_found", "no such endpoint (see /v1/openapi.json)");
  return static_file(*state, req, target.path);
}

}  // namespace

Reply error_reply(unsigned status, std::string_view code, std::string_view message,
                  unsigned version, Endpoint endpoint) {
  Reply reply;
  reply.endpoint = endpoint;
  reply.response.result(status);
  reply.response.version(version);
  reply.response.set(http::field::content_type, bsv(kJson));
  reply.response.set(http::field::cache_control, "no-store");
  reply.response.body() = error_json(code, message);
  return reply;
}

namespace {

// What header_size adds to the method and the target: " HTTP/1.1\r\n" and the empty line that
// ends the header (not the space between method and target); and to each field's name and value:
// ": " and "\r\n".
constexpr size_t kRequestLineFraming =
    std::string_view(" HTTP/1.1\r\n").size() + std::string_view("\r\n").size();
constexpr size_t kFieldFraming = std::string_view(": \r\n").size();

// The size of the request line and headers as sent, but for optional whitespace.
size_t header_size(const Request& req) {
  size_t n = req.method_string().size() + req.target().size() + kRequestLineFraming;
  for (const auto& field : req) {
    n += field.name_string().size() + field.value().size() + kFieldFraming;
  }
  return n;
}

// Requests whose framing cannot be trusted, refused before routing (the connection then closes).
// Beast checks the header limit only while the header is incomplete, so a header that arrives
// whole in one read may exceed it; and it reads a Transfer-Encoding that does not end in chunked
// as no body, leaving the body to be parsed as the next request (a smuggling vector: RFC 9112
// section 6.1 requires a 400 and close).
std::optional<Reply> refuse_framing(const SharedState& state, const Request& req) {
  std::optional<Reply> reply;
  if (header_size(req) > state.options.header_limit) {
    reply = error_reply(
        431, "header_too_large",
        "request header larger than " + std::to_string(state.options.header_limit) + " bytes",
        req.version());
  } else if (req.find(http::field::transfer_encoding) != req.end() && !req.chunked()) {
    reply = error_reply(400, "bad_request",
                        "malformed HTTP request: a Transfer-Encoding other than chunked",
                        req.version());
  }
  if (reply) reply->response.keep_alive(false);
  return reply;
}

}  // namespace

Reply handle_request(const std::shared_ptr<SharedState>& state, const Request& req) {
  if (auto refused = refuse_framing(*state, req)) return std::move(*refused);
  Reply reply;
  try {
    reply = route(state, req);
  } catch (const ApiError& e) {
    const std::string_view target = sv(req.target());
    reply = error_reply(e.status(), e.code(), e.what(), req.version(),
                        endpoint_of(target.substr(0, target.find('?'))));
    reply.head_only = req.method() == http::verb::head;
    reply.response.keep_alive(req.keep_alive());
  } catch (const std::exception& e) {
    if (state->log) {
      state->log->error("{} {}: {}", sv(req.method_string()), sv(req.target()), e.what());
    }
    reply = error_reply(500, "internal", "internal error", req.version());
    reply.response.keep_alive(false);
  }
  if (state->stopping.load()) reply.response.keep_alive(false);
  return reply;
}

void finalize(Reply& reply) {
  Response& res = reply.response;
  res.set(http::field::server, bsv(kServerName));
  res.set(http::field::access_control_allow_origin, "*");
  res.set(http::field::access_control_expose_headers,
          "ETag, Content-Encoding, Content-Length, X-Spherelet-Patch-Count, X-Spherelet-Bound, "
          "X-Spherelet-Bound-Kind, X-Spherelet-Level, X-Spherelet-Forest-Version, "
          "X-Spherelet-Coverage, X-Spherelet-Footprint");
  if (!res.chunked()) {
    const http::status s = res.result();
    if (s != http::status::not_modified && s != http::status::no_content) {
      res.content_length(res.body().size());
    }
  }
}

}  // namespace spherelet::server
