#include "spherelet/server/metrics.h"

#include <algorithm>
#include <cstdio>

namespace spherelet::server {
namespace {

constexpr double kSecondsPerMicrosecond = 1e-6;

void append_line(std::string& out, const char* format, auto... args) {
  char line[256];
  const int n = std::snprintf(line, sizeof line, format, args...);
  if (n > 0) out.append(line, std::min(static_cast<size_t>(n), sizeof line - 1));
}

}  // namespace

std::string_view endpoint_name(Endpoint e) {
  switch (e) {
    case Endpoint::kInfo:
      return "info";
    case Endpoint::kPatch:
      return "patch";
    case Endpoint::kRegion:
      return "region";
    case Endpoint::kElevation:
      return "elevation";
    case Endpoint::kTile:
      return "tile";
    case Endpoint::kGrid:
      return "grid";
    case Endpoint::kHealthz:
      return "healthz";
    case Endpoint::kMetrics:
      return "metrics";
    case Endpoint::kStatic:
      return "static";
    case Endpoint::kOther:
      return "other";
  }
  return "other";
}

size_t Metrics::status_index(unsigned status) {
  for (size_t i = 0; i + 1 < kStatuses.size(); ++i) {
    if (kStatuses[i] == status) return i;
  }
  return kStatuses.size() - 1;
}

void Metrics::record(Endpoint endpoint, unsigned status, uint64_t bytes_sent,
                     std::chrono::microseconds latency) {
  PerEndpoint& e = endpoints_[static_cast<size_t>(endpoint)];
  constexpr auto kRelaxed = std::memory_order_relaxed;
  e.requests[status_index(status)].fetch_add(1, kRelaxed);
  const double seconds = static_cast<double>(latency.count()) * kSecondsPerMicrosecond;
  size_t bucket = 0;
  while (bucket < kBuckets.size() && seconds > kBuckets[bucket]) ++bucket;
  e.buckets[bucket].fetch_add(1, kRelaxed);
  e.latency_us_sum.fetch_add(static_cast<uint64_t>(latency.count()), kRelaxed);
  e.bytes.fetch_add(bytes_sent, kRelaxed);
}

uint64_t Metrics::requests(Endpoint endpoint, unsigned status) const {
  return endpoints_[static_cast<size_t>(endpoint)].requests[status_index(status)].load(
      std::memory_order_relaxed);
}

std::string Metrics::render() const {
  constexpr auto kRelaxed = std::memory_order_relaxed;
  std::string out;
  out += "# HELP spherelet_http_requests_total HTTP requests answered, by endpoint and status.\n";
  out += "# TYPE spherelet_http_requests_total counter\n";
  for (size_t i = 0; i < kEndpointCount; ++i) {
    const std::string name(endpoint_name(static_cast<Endpoint>(i)));
    for (size_t s = 0; s < kStatuses.size(); ++s) {
      const uint64_t n = endpoints_[i].requests[s].load(kRelaxed);
      if (n == 0) continue;
      const std::string status = kStatuses[s] == 0 ? "other" : std::to_string(kStatuses[s]);
      append_line(out, "spherelet_http_requests_total{endpoint=\"%s\",status=\"%s\"} %llu\n",
                  name.c_str(), status.c_str(), static_cast<unsigned long long>(n));
    }
  }
  out += "# HELP spherelet_http_request_duration_seconds From request read to response sent.\n";
  out += "# TYPE spherelet_http_request_duration_seconds histogram\n";
  for (size_t i = 0; i < kEndpointCount; ++i) {
    const std::string name(endpoint_name(static_cast<Endpoint>(i)));
    uint64_t cumulative = 0;
    for (size_t b = 0; b <= kBuckets.size(); ++b) {
      cumulative += endpoints_[i].buckets[b].load(kRelaxed);
      char le[32];
      if (b < kBuckets.size()) {
        std::snprintf(le, sizeof le, "%g", kBuckets[b]);
      } else {
        std::snprintf(le, sizeof le, "+Inf");
      }
      append_line(out,
                  "spherelet_http_request_duration_seconds_bucket{endpoint=\"%s\",le=\"%s\"} "
                  "%llu\n",
                  name.c_str(), le, static_cast<unsigned long long>(cumulative));
    }
    append_line(
        out, "spherelet_http_request_duration_seconds_sum{endpoint=\"%s\"} %.6f\n", name.c_str(),
        static_cast<double>(endpoints_[i].latency_us_sum.load(kRelaxed)) * kSecondsPerMicrosecond);
    append_line(out, "spherelet_http_request_duration_seconds_count{endpoint=\"%s\"} %llu\n",
                name.c_str(), static_cast<unsigned long long>(cumulative));
  }
  out += "# HELP spherelet_http_response_bytes_total Bytes written for responses, headers too.\n";
  out += "# TYPE spherelet_http_response_bytes_total counter\n";
  for (size_t i = 0; i < kEndpointCount; ++i) {
    append_line(out, "spherelet_http_response_bytes_total{endpoint=\"%s\"} %llu\n",
                std::string(endpoint_name(static_cast<Endpoint>(i))).c_str(),
                static_cast<unsigned long long>(endpoints_[i].bytes.load(kRelaxed)));
  }
  out += "# HELP spherelet_patch_cache_hits_total Serialized patches found in the cache.\n";
  out += "# TYPE spherelet_patch_cache_hits_total counter\n";
  append_line(out, "spherelet_patch_cache_hits_total %llu\n",
              static_cast<unsigned long long>(cache_hits_.load(kRelaxed)));
  out += "# HELP spherelet_patch_cache_misses_total Patches serialized from the store.\n";
  out += "# TYPE spherelet_patch_cache_misses_total counter\n";
  append_line(out, "spherelet_patch_cache_misses_total %llu\n",
              static_cast<unsigned long long>(cache_misses_.load(kRelaxed)));
  out += "# HELP spherelet_http_connections Open client connections.\n";
  out += "# TYPE spherelet_http_connections gauge\n";
  append_line(out, "spherelet_http_connections %lld\n",
              static_cast<long long>(connections_.load(kRelaxed)));
  out += "# HELP spherelet_http_connections_rejected_total Connections refused at the limit.\n";
  out += "# TYPE spherelet_http_connections_rejected_total counter\n";
  append_line(out, "spherelet_http_connections_rejected_total %llu\n",
              static_cast<unsigned long long>(rejected_.load(kRelaxed)));
  return out;
}

}  // namespace spherelet::server
