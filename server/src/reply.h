#pragma once

// What every endpoint's reply is made of (docs/http.md, "Caching", "Compression"): the status
// and framing from the request, validators (ETag from the forest's digest, If-None-Match, 304),
// a body with its type, and gzip when the client accepts it.

#include <string>
#include <string_view>

#include "router.h"
#include "spherelet/server/query.h"

namespace spherelet::server {

inline constexpr std::string_view kJson = "application/json";
inline constexpr std::string_view kImmutable = "public, max-age=31536000, immutable";  // a year
// What the unversioned routes (bare /v1/ and /v1/forests/{name}/) may be kept before a cache
// asks again: a minute, then revalidated by ETag, since a reload may change the forest under them.
inline constexpr std::string_view kRevalidate = "public, max-age=60, must-revalidate";
inline constexpr size_t kGzipMin = 1024;  // smaller bodies are not worth a gzip header

// A reply to `req` with `status`, its version, keep-alive and HEAD-ness.
Reply make_reply(const Request& req, Endpoint endpoint, http::status status);

// The request's field `f`, or empty.
std::string_view header(const Request& req, http::field f);

// If-None-Match (RFC 9110 13.1.2) names `etag` (weakly) or is "*".
bool none_match(const Request& req, std::string_view etag);

// 64-bit FNV-1a of `text` in 16 hex digits: a validator for an answer made of many values.
std::string fnv_hex(std::string_view text);

// The entity tag of `what` in `forest`: "<digest>-<what>".
std::string etag(const ServedForest& forest, std::string_view what);

// The Cache-Control of an answer derived from the request's forest: immutable for a year under a
// versioned path, `unversioned` otherwise.
std::string_view cache_life(const Scope& scope, std::string_view unversioned);

// 304 Not Modified with the validators a 200 would carry (RFC 9110 15.4.5).
Reply not_modified(const Request& req, Endpoint endpoint, const std::string& tag,
                   std::string_view cache_control);

void set_body(Reply& reply, std::string_view content_type, std::string body);

// A bound for X-Spherelet-Bound: metres to the millimetre, rounded up, so that the stated bound is
// never below the one met.
std::string bound_text(double bound);

// The cache life of a map tile, which may also name its version as `?v=` (older TileJSON and
// layer.json): immutable for a year under a versioned path or when `v` names the forest's version,
// revalidated ("no-cache") otherwise. Throws 404 unknown_version for another version, so that no
// cache keeps one forest's answer under another's name.
std::string_view versioned_cache_life(const Scope& scope, const QueryParams& params);

// gzip for a body that may be large: inline when small, on the CPU pool when big.
void maybe_gzip(Reply& reply, const Request& req);

}  // namespace spherelet::server
