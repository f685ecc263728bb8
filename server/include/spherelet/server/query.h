#pragma once

// Strict parsing of request targets and query parameters. Everything here reads untrusted text:
// malformed input throws ApiError (400), never crashes, and nothing is guessed: unknown or
// repeated parameters, empty values, NaN, infinities, hex floats, trailing garbage and
// out-of-range coordinates are all refused with a message that names the parameter.

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "spherelet/core/region.h"

namespace spherelet::server {

// RFC 3986 percent-decoding ('+' stays '+'). Nullopt on a malformed escape ("%4", "%zz") or a
// decoded NUL byte.
std::optional<std::string> percent_decode(std::string_view text);

// An origin-form request target split at the first '?': the path as sent (still encoded) and
// the query after it (empty when there is none). Throws 400 bad_target unless it starts with '/'.
struct Target {
  std::string_view path;
  std::string_view query;
};
Target split_target(std::string_view target);

// The parameters of one query string, decoded, in order.
class QueryParams {
 public:
  // "a=1&b=2". Empty segments ("a=1&&b=2", a trailing '&') are skipped. Throws 400 on a segment
  // without '=', an empty name, a malformed escape, or a name given twice (duplicate_parameter).
  static QueryParams parse(std::string_view query);

  // Throws 400 unknown_parameter naming the first parameter not in `allowed`.
  void allow_only(std::initializer_list<std::string_view> allowed) const;
  // The value of `name`, or nullptr.
  const std::string* find(std::string_view name) const;
  // Throws 400 missing_parameter when absent.
  const std::string& require(std::string_view name) const;
  size_t size() const { return params_.size(); }

 private:
  std::vector<std::pair<std::string, std::string>> params_;
};

// A finite decimal number, the whole of `text` ("12", "-0.5", "1e3"; not "", " 1", "1x", "nan",
// "inf", "0x10"). `what` names the parameter in the message. Throws 400 bad_parameter.
double parse_finite(std::string_view text, std::string_view what);
// A max_error (or have) in the forest's units: finite and >= 0.
double parse_max_error(std::string_view text, std::string_view what);
// "west,south,east,north" in degrees: four finite numbers, longitudes in [-180, 180], latitudes
// in [-90, 90], south <= north; west > east crosses the antimeridian (core/region.h).
LatLonBox parse_bbox(std::string_view text);
// A whole number in [min, max], decimal digits only ("12"; not "", "+1", "1.0", "012" is 12).
// Throws 400 bad_parameter; beyond max, the message names the limit.
uint64_t parse_count(std::string_view text, std::string_view what, uint64_t min, uint64_t max);
// A flag: "0" or "1" (false, true), nothing else. Throws 400 bad_parameter.
bool parse_flag(std::string_view text, std::string_view what);
// A latitude in [-90, 90] / longitude in [-180, 180].
double parse_latitude(std::string_view text);
double parse_longitude(std::string_view text);

}  // namespace spherelet::server
