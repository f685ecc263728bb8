#include "spherelet/server/query.h"

#include <charconv>
#include <cmath>
#include <string>

#include "spherelet/server/api_error.h"

namespace spherelet::server {
namespace {

constexpr double kMaxLatitude = 90;    // degrees north and south
constexpr double kMaxLongitude = 180;  // degrees east and west

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Shortens what we echo back so that a megabyte of garbage is not mirrored in the error body.
std::string quoted(std::string_view text) {
  constexpr size_t kMax = 40;
  std::string out = "'";
  for (char c : text.substr(0, kMax)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f && c != '\'') ? c : '?';
  }
  if (text.size() > kMax) out += "...";
  return out + "'";
}

ApiError bad_parameter(std::string_view what, const std::string& why) {
  return bad_request("bad_parameter", std::string(what) + ": " + why);
}

}  // namespace

std::optional<std::string> percent_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hex_value(text[i + 1]), lo = hex_value(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    }
    if (c == '\0') return std::nullopt;
    out += c;
  }
  return out;
}

Target split_target(std::string_view target) {
  if (target.empty() || target.front() != '/') {
    throw bad_request("bad_target", "the request target must be a path starting with '/'");
  }
  const size_t q = target.find('?');
  if (q == std::string_view::npos) return {target, {}};
  return {target.substr(0, q), target.substr(q + 1)};
}

QueryParams QueryParams::parse(std::string_view query) {
  QueryParams params;
  while (!query.empty()) {
    const size_t amp = query.find('&');
    const std::string_view segment = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    if (segment.empty()) continue;
    const size_t eq = segment.find('=');
    if (eq == std::string_view::npos) {
      throw bad_request("bad_parameter", "parameter " + quoted(segment) + " has no '=value'");
    }
    auto name = percent_decode(segment.substr(0, eq));
    auto value = percent_decode(segment.substr(eq + 1));
    if (!name || !value) {
      throw bad_request("bad_parameter",
                        "malformed percent-escape in parameter " + quoted(segment));
    }
    if (name->empty()) throw bad_request("bad_parameter", "a parameter has an empty name");
    if (params.find(*name) != nullptr) {
      throw bad_request("duplicate_parameter", "parameter " + quoted(*name) + " is given twice");
    }
    params.params_.emplace_back(std::move(*name), std::move(*value));
  }
  return params;
}

void QueryParams::allow_only(std::initializer_list<std::string_view> allowed) const {
  for (const auto& [name, value] : params_) {
    bool known = false;
    for (std::string_view a : allowed) known = known || a == name;
    if (!known) {
      throw bad_request("unknown_parameter", "unknown parameter " + quoted(name));
    }
  }
}

const std::string* QueryParams::find(std::string_view name) const {
  for (const auto& [n, value] : params_) {
    if (n == name) return &value;
  }
  return nullptr;
}

const std::string& QueryParams::require(std::string_view name) const {
  const std::string* value = find(name);
  if (value == nullptr) {
    throw bad_request("missing_parameter", "parameter '" + std::string(name) + "' is required");
  }
  return *value;
}

double parse_finite(std::string_view text, std::string_view what) {
  if (text.empty()) throw bad_parameter(what, "empty value");
  // from_chars also reads "nan", "inf" and "infinity": refused below as not finite. It never
  // skips whitespace nor reads hex without std::chars_format::hex, and a leading '+' fails.
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec == std::errc::result_out_of_range) {
    throw bad_parameter(what, "out of range: " + quoted(text));
  }
  if (ec != std::errc() || ptr != end) {
    throw bad_parameter(what, "not a number: " + quoted(text));
  }
  if (!std::isfinite(value)) throw bad_parameter(what, "not finite: " + quoted(text));
  return value;
}

uint64_t parse_count(std::string_view text, std::string_view what, uint64_t min, uint64_t max) {
  if (text.empty()) throw bad_parameter(what, "empty value");
  uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && ptr == end && value > max)) {
    throw bad_parameter(what, "at most " + std::to_string(max) + ", got " + quoted(text));
  }
  if (ec != std::errc() || ptr != end) {
    throw bad_parameter(what, "not a whole number: " + quoted(text));
  }
  if (value < min) {
    throw bad_parameter(what, "at least " + std::to_string(min) + ", got " + quoted(text));
  }
  return value;
}

double parse_max_error(std::string_view text, std::string_view what) {
  const double value = parse_finite(text, what);
  if (value < 0) throw bad_parameter(what, "must be >= 0, got " + quoted(text));
  return value;
}

bool parse_flag(std::string_view text, std::string_view what) {
  if (text == "0" || text == "1") return text == "1";
  throw bad_parameter(what, "must be 0 or 1, got " + quoted(text));
}

double parse_latitude(std::string_view text) {
  const double lat = parse_finite(text, "lat");
  if (lat < -kMaxLatitude || lat > kMaxLatitude) {
    throw bad_parameter("lat", "outside [-90, 90]: " + quoted(text));
  }
  return lat;
}

double parse_longitude(std::string_view text) {
  const double lon = parse_finite(text, "lon");
  if (lon < -kMaxLongitude || lon > kMaxLongitude) {
    throw bad_parameter("lon", "outside [-180, 180]: " + quoted(text));
  }
  return lon;
}

LatLonBox parse_bbox(std::string_view text) {
  constexpr int kNumbers = 4;  // west,south,east,north
  double v[kNumbers];
  static constexpr const char* kNames[kNumbers] = {"bbox west", "bbox south", "bbox east",
                                                   "bbox north"};
  for (int i = 0; i < kNumbers; ++i) {
    const bool last = i == kNumbers - 1;
    const size_t comma = text.find(',');
    if (last == (comma != std::string_view::npos)) {
      throw bad_parameter("bbox", "expected four numbers west,south,east,north");
    }
    v[i] = parse_finite(text.substr(0, comma), kNames[i]);
    text = last ? std::string_view{} : text.substr(comma + 1);
  }
  LatLonBox box{v[0], v[1], v[2], v[3]};
  for (double lon : {box.west, box.east}) {
    if (lon < -kMaxLongitude || lon > kMaxLongitude) {
      throw bad_parameter("bbox", "longitude outside [-180, 180]");
    }
  }
  for (double lat : {box.south, box.north}) {
    if (lat < -kMaxLatitude || lat > kMaxLatitude) {
      throw bad_parameter("bbox", "latitude outside [-90, 90]");
    }
  }
  if (box.south > box.north) throw bad_parameter("bbox", "south > north");
  return box;
}

}  // namespace spherelet::server
