// /v1/openapi.json (docs/http.md): the API's OpenAPI 3.1 description, server/openapi/openapi.json
// compiled in, with every route from a forest described again under /v1/forests/{forest}/ (its
// operation's id suffixed "_forest" and the Forest parameter first), as routes.h's table has it;
// tests/server/server_openapi_test.cpp compares the two.

#include <nlohmann/json.hpp>

#include "openapi_document.h"
#include "reply.h"
#include "services.h"
#include "spherelet/server/routes.h"

namespace spherelet::server {
namespace {

struct Described {
  std::string text, etag;
};

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

nlohmann::json expanded() {
  nlohmann::json doc = nlohmann::json::parse(kOpenApiDocument);
  nlohmann::json& paths = doc["paths"];
  for (const RouteSpec& r : routes()) {
    if (!r.from_forest || !r.path.starts_with(kForestPrefix)) continue;
    const std::string path(r.path), bare = "/v1" + path.substr(kForestPrefix.size());
    const std::string method = lower(r.method);
    nlohmann::json op = paths.at(bare).at(method);
    op["operationId"] = op["operationId"].get<std::string>() + "_forest";
    nlohmann::json parameters =
        nlohmann::json::array({{{"$ref", "#/components/parameters/Forest"}}});
    for (const auto& p : op.value("parameters", nlohmann::json::array())) parameters.push_back(p);
    op["parameters"] = parameters;
    paths[path][method] = op;
  }
  return doc;
}

const Described& described() {
  static const Described d = [] {
    // The document changes only with the program.
    Described out{expanded().dump(), {}};
    out.etag = "\"openapi-" + fnv_hex(out.text) + "\"";
    return out;
  }();
  return d;
}

}  // namespace

Reply openapi(const Request& req, const QueryParams& params) {
  params.allow_only({});
  const Described& d = described();
  if (none_match(req, d.etag)) return not_modified(req, Endpoint::kOther, d.etag, "no-cache");
  Reply reply = make_reply(req, Endpoint::kOther, http::status::ok);
  set_body(reply, kJson, d.text);
  reply.response.set(http::field::etag, d.etag);
  reply.response.set(http::field::cache_control, "no-cache");
  maybe_gzip(reply, req);
  return reply;
}

}  // namespace spherelet::server
