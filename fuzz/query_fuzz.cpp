// Fuzzes the strict parsing of request targets and query strings (server/.../query.h): the
// target split, percent-decoding, the parameter list, and the numbers, boxes and coordinates in
// it. Malformed text may only throw ApiError (a 400); what is accepted must meet the contract.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "spherelet/server/api_error.h"
#include "spherelet/server/query.h"

namespace s = spherelet::server;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

void parse_one(uint8_t which, std::string_view text) {
  switch (which % 7) {
    case 0: {
      const auto d = s::percent_decode(text);
      if (d) check(d->find('\0') == std::string::npos && d->size() <= text.size());
      break;
    }
    case 1: {
      const s::Target t = s::split_target(text);
      check(!t.path.empty() && t.path.front() == '/' && t.path.find('?') == std::string::npos);
      break;
    }
    case 2: {
      const auto params = s::QueryParams::parse(text);
      check(params.size() <= text.size());
      if (const std::string* v = params.find("max_error")) s::parse_max_error(*v, "max_error");
      if (const std::string* v = params.find("bbox")) s::parse_bbox(*v);
      params.allow_only({"bbox", "max_error", "have"});
      break;
    }
    case 3:
      check(std::isfinite(s::parse_finite(text, "x")));
      break;
    case 4: {
      const double e = s::parse_max_error(text, "max_error");
      check(std::isfinite(e) && e >= 0);
      break;
    }
    case 5: {
      const auto box = s::parse_bbox(text);
      check(box.south >= -90 && box.north <= 90 && box.south <= box.north);
      check(box.west >= -180 && box.west <= 180 && box.east >= -180 && box.east <= 180);
      break;
    }
    default: {
      const double lat = s::parse_latitude(text);
      check(lat >= -90 && lat <= 90);
      const double lon = s::parse_longitude(text);
      check(lon >= -180 && lon <= 180);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    parse_one(data[0], text);
  } catch (const s::ApiError& e) {
    check(e.status() == 400 && !e.code().empty());
  }
  return 0;
}
