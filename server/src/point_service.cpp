// Points in bulk and along paths (docs/http.md, "Points"): one synthesis walk for all of them
// (ForestService::elevations), on the CPU pool.

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reply.h"
#include "services.h"
#include "spherelet/server/api_error.h"
#include "spherelet/server/gzip.h"
#include "spherelet/service/great_circle.h"
#include "spherelet/service/web_mercator.h"

namespace spherelet::server {
namespace {

using nlohmann::json;

std::string dump(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

json point_json(LatLon p, const std::optional<Elevation>& e) {
  json j = {{"lat", p.lat}, {"lon", p.lon}};
  j["value"] = e ? json(e->value) : json(nullptr);  // null: outside the forest
  j["bound"] = e ? json(e->bound) : json(nullptr);
  if (e) j["level"] = e->level;
  return j;
}

// A point of the body: [lat, lon], both finite numbers in range; `i` names it in the message.
LatLon body_point(const json& p, size_t i) {
  const std::string where = "points[" + std::to_string(i) + "]";
  if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
    throw bad_request("bad_body", where + ": expected [lat, lon], two numbers");
  }
  const double lat = p[0].get<double>(), lon = p[1].get<double>();
  if (!(lat >= -90 && lat <= 90))
    throw bad_request("bad_body", where + ": latitude outside [-90, 90]");
  if (!(lon >= -180 && lon <= 180)) {
    throw bad_request("bad_body", where + ": longitude outside [-180, 180]");
  }
  return {lat, lon};
}

// The values at `points`, with the largest bound, as JSON: the work the CPU pool does.
void answer(Reply& reply, bool gzip, const ForestService& service,
            const std::vector<LatLon>& points, double e, json head, const std::vector<double>* at) {
  const auto found = service.elevations(points, e);
  json results = json::array();
  double bound = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    json p = point_json(points[i], found[i]);
    if (at) p["distance"] = (*at)[i];
    if (found[i]) bound = std::max(bound, found[i]->bound);
    results.push_back(std::move(p));
  }
  head["bound"] = bound;
  head["units"] = service.header().units;
  head["results"] = std::move(results);
  set_body(reply, kJson, dump(head));
  if (gzip && reply.response.body().size() > kGzipMin) {
    reply.response.set(http::field::content_encoding, "gzip");
    reply.response.body() = gzip_compress(reply.response.body());
  }
}

}  // namespace

Reply elevation_batch(const Scope& scope, const Request& req) {
  const json body = json::parse(req.body(), nullptr, false);
  if (body.is_discarded()) throw bad_request("bad_json", "the request body is not valid JSON");
  if (!body.is_object()) throw bad_request("bad_body", "expected an object {\"points\": [...]}");
  for (const auto& [key, value] : body.items()) {
    if (key != "points" && key != "max_error") {
      throw bad_request("bad_body", "unknown field \"" + key + "\" (points, max_error)");
    }
  }
  if (!body.contains("points") || !body["points"].is_array()) {
    throw bad_request("bad_body", "\"points\": expected an array of [lat, lon]");
  }
  const json& list = body["points"];
  if (list.size() > scope.state.options.max_points) {
    throw ApiError(413, "too_many_points",
                   std::to_string(list.size()) + " points: at most " +
                       std::to_string(scope.state.options.max_points) + " in one request");
  }
  double e = 0;
  if (body.contains("max_error")) {
    const json& m = body["max_error"];
    if (!m.is_number() || !(m.get<double>() >= 0) || !std::isfinite(m.get<double>())) {
      throw bad_request("bad_body", "\"max_error\": expected a finite number >= 0");
    }
    e = m.get<double>();
  }
  std::vector<LatLon> points;
  points.reserve(list.size());
  for (size_t i = 0; i < list.size(); ++i) points.push_back(body_point(list[i], i));
  Reply reply = make_reply(req, Endpoint::kElevation, http::status::ok);
  reply.response.set(http::field::cache_control, "no-store");
  reply.response.set(http::field::vary, "Accept-Encoding");
  reply.finish = [service = scope.forest->service, points = std::move(points), e,
                  gzip = accepts_gzip(header(req, http::field::accept_encoding))](Reply& r) {
    answer(r, gzip, *service, points, e, json{{"max_error", e}}, nullptr);
  };
  return reply;
}

Reply profile(const Scope& scope, const Request& req, const QueryParams& params) {
  params.allow_only({"path", "samples", "max_error"});
  std::vector<LatLon> path;
  std::string_view text = params.require("path");
  while (true) {
    const size_t semi = text.find(';');
    const std::string_view pair = text.substr(0, semi);
    const size_t comma = pair.find(',');
    if (comma == std::string_view::npos) {
      throw bad_request("bad_parameter", "path: expected lat,lon;lat,lon;...");
    }
    path.push_back(
        {parse_latitude(pair.substr(0, comma)), parse_longitude(pair.substr(comma + 1))});
    if (path.size() > scope.state.options.max_samples) {
      throw bad_request(
          "bad_parameter",
          "path: at most " + std::to_string(scope.state.options.max_samples) + " points");
    }
    if (semi == std::string_view::npos) break;
    text.remove_prefix(semi + 1);
  }
  if (const auto why = check_path(path)) throw bad_request("bad_parameter", "path: " + *why);
  const auto samples = static_cast<int>(
      parse_count(params.require("samples"), "samples", 2, scope.state.options.max_samples));
  double e = 0;
  if (const std::string* m = params.find("max_error")) e = parse_max_error(*m, "max_error");
  Reply reply = make_reply(req, Endpoint::kElevation, http::status::ok);
  reply.response.set(http::field::cache_control, bsv(cache_life(scope, kRevalidate)));
  reply.response.set(http::field::vary, "Accept-Encoding");
  reply.finish = [service = scope.forest->service, path = std::move(path), samples, e,
                  gzip = accepts_gzip(header(req, http::field::accept_encoding))](Reply& r) {
    const std::vector<PathSample> along = great_circle_samples(path, samples);
    std::vector<LatLon> points;
    std::vector<double> metres;
    for (const PathSample& s : along) {
      points.push_back(s.at);
      metres.push_back(s.distance * service->header().radius);
    }
    answer(r, gzip, *service, points, e,
           json{{"max_error", e}, {"samples", samples}, {"length", metres.back()}}, &metres);
  };
  return reply;
}

}  // namespace spherelet::server
