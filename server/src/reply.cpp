#include "reply.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>

#include "spherelet/server/api_error.h"
#include "spherelet/server/gzip.h"

namespace spherelet::server {

Reply make_reply(const Request& req, Endpoint endpoint, http::status status) {
  Reply reply;
  reply.endpoint = endpoint;
  reply.response.result(status);
  reply.response.version(req.version());
  reply.response.keep_alive(req.keep_alive());
  reply.head_only = req.method() == http::verb::head;
  return reply;
}

std::string_view header(const Request& req, http::field f) {
  const auto it = req.find(f);
  return it == req.end() ? std::string_view{} : sv(it->value());
}

namespace {

constexpr size_t kGzipInline = 64 << 10;  // bigger ones are compressed on the CPU pool

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

// If-None-Match (RFC 9110 13.1.2): "*" or a list of entity tags, compared weakly.
bool none_match(const Request& req, std::string_view etag) {
  std::string_view list = header(req, http::field::if_none_match);
  while (!list.empty()) {
    const size_t comma = list.find(',');
    std::string_view tag = trim(list.substr(0, comma));
    list = comma == std::string_view::npos ? std::string_view{} : list.substr(comma + 1);
    if (tag.starts_with("W/")) tag.remove_prefix(2);
    if (tag == "*" || tag == etag) return true;
  }
  return false;
}

std::string fnv_hex(std::string_view text) {
  // FNV-1a, 64 bits: the offset basis and the prime.
  uint64_t h = 1469598103934665603ull;
  for (const char c : text) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ull;
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016" PRIx64, h);
  return hex;
}

std::string etag(const ServedForest& forest, std::string_view what) {
  return "\"" + forest.digest + "-" + std::string(what) + "\"";
}

std::string_view cache_life(const Scope& scope, std::string_view unversioned) {
  return scope.versioned ? kImmutable : unversioned;
}

// 304 Not Modified with the validators a 200 would carry (RFC 9110 15.4.5).
Reply not_modified(const Request& req, Endpoint endpoint, const std::string& tag,
                   std::string_view cache_control) {
  Reply reply = make_reply(req, endpoint, http::status::not_modified);
  reply.response.set(http::field::etag, tag);
  reply.response.set(http::field::cache_control, bsv(cache_control));
  reply.response.set(http::field::vary, "Accept-Encoding");
  return reply;
}

void set_body(Reply& reply, std::string_view content_type, std::string body) {
  reply.response.set(http::field::content_type, bsv(content_type));
  reply.response.body() = std::move(body);
}

// gzip for a body that may be large: inline when small, on the CPU pool when big.
void maybe_gzip(Reply& reply, const Request& req) {
  reply.response.set(http::field::vary, "Accept-Encoding");
  if (reply.response.body().size() < kGzipMin) return;
  if (!accepts_gzip(header(req, http::field::accept_encoding))) return;
  reply.response.set(http::field::content_encoding, "gzip");
  if (reply.response.body().size() <= kGzipInline) {
    reply.response.body() = gzip_compress(reply.response.body());
    return;
  }
  reply.finish = [](Reply& r) { r.response.body() = gzip_compress(r.response.body()); };
}

std::string bound_text(double bound) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", std::ceil(bound * 1000) / 1000);
  return text;
}

std::string_view versioned_cache_life(const Scope& scope, const QueryParams& params) {
  const std::string* v = params.find("v");
  if (v == nullptr) return cache_life(scope, "no-cache");
  const std::string& digest = scope.forest->digest;
  if (*v != digest) {
    throw ApiError(404, "unknown_version",
                   "this server holds version " + digest + " of forest '" + scope.forest->name +
                       "', not " + *v);
  }
  return kImmutable;
}

}  // namespace spherelet::server
