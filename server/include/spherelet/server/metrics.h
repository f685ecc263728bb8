#pragma once

// Metrics: counters for /metrics in the Prometheus text format (version 0.0.4): requests by
// endpoint and status, a latency histogram per endpoint, bytes sent, patch-cache hits and misses,
// connections. Lock-free (relaxed atomics): recording costs a few adds on the request path.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace spherelet::server {

enum class Endpoint : uint8_t {
  kInfo,
  kPatch,
  kRegion,
  kElevation,  // one point, many (POST), or a profile
  kTile,       // map tiles and their TileJSON
  kGrid,
  kHealthz,
  kMetrics,
  kStatic,
  kOther,  // unknown paths, refused methods, unreadable requests
};
inline constexpr size_t kEndpointCount = 10;
std::string_view endpoint_name(Endpoint e);

class Metrics {
 public:
  // The statuses the server sends, each with its own counter; anything else counts as "other".
  static constexpr std::array<unsigned, 13> kStatuses = {200, 204, 304, 400, 404, 405, 408,
                                                         413, 414, 431, 500, 503, 0};
  // Upper bounds of the latency buckets, seconds (+Inf is implied).
  static constexpr std::array<double, 14> kBuckets = {
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 5};

  void record(Endpoint endpoint, unsigned status, uint64_t bytes_sent,
              std::chrono::microseconds latency);
  void patch_cache_hit() { cache_hits_.fetch_add(1, std::memory_order_relaxed); }
  void patch_cache_miss() { cache_misses_.fetch_add(1, std::memory_order_relaxed); }
  void connection_opened() { connections_.fetch_add(1, std::memory_order_relaxed); }
  void connection_closed() { connections_.fetch_sub(1, std::memory_order_relaxed); }
  void connection_rejected() { rejected_.fetch_add(1, std::memory_order_relaxed); }

  uint64_t requests(Endpoint endpoint, unsigned status) const;
  uint64_t cache_hits() const { return cache_hits_.load(std::memory_order_relaxed); }
  int64_t open_connections() const { return connections_.load(std::memory_order_relaxed); }

  // The exposition text.
  std::string render() const;

 private:
  static size_t status_index(unsigned status);
  struct PerEndpoint {
    std::array<std::atomic<uint64_t>, kStatuses.size()> requests{};
    std::array<std::atomic<uint64_t>, kBuckets.size() + 1> buckets{};  // not cumulative
    std::atomic<uint64_t> latency_us_sum{0};
    std::atomic<uint64_t> bytes{0};
  };
  std::array<PerEndpoint, kEndpointCount> endpoints_{};
  std::atomic<uint64_t> cache_hits_{0}, cache_misses_{0}, rejected_{0};
  std::atomic<int64_t> connections_{0};
};

}  // namespace spherelet::server
