// /v1/openapi.json (docs/http.md): the API's OpenAPI 3.1 description, server/openapi/openapi.json
// compiled in; it describes every route of routes.h (tests/server/server_openapi_test.cpp).

#include "openapi_document.h"
#include "reply.h"
#include "services.h"

namespace spherelet::server {

Reply openapi(SharedState& state, const Request& req, const QueryParams& params) {
  params.allow_only({});
  const std::string tag = etag(state, "openapi");
  if (none_match(req, tag)) return not_modified(req, Endpoint::kOther, tag, "no-cache");
  Reply reply = make_reply(req, Endpoint::kOther, http::status::ok);
  set_body(reply, kJson, std::string(kOpenApiDocument));
  reply.response.set(http::field::etag, tag);
  reply.response.set(http::field::cache_control, "no-cache");
  maybe_gzip(reply, req);
  return reply;
}

}  // namespace spherelet::server
