#pragma once

// PatchCache: serialized patch bodies (protobuf, and their gzip form) kept in memory, so that a
// popular patch is cut from the store and encoded once; the server keeps its map tiles in a
// second one (tile_service.cpp), with the headers each was made with. Least recently used entries
// go first once the bytes held exceed the capacity; sharded by key so that I/O threads rarely meet
// on one lock. Entries are immutable and shared: a body being written stays alive after eviction.

#include <cassert>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace spherelet::server {

class PatchCache {
 public:
  struct Entry {
    std::string body;
    bool gzip = false;  // body is gzip-encoded
    // Response headers the body was made with and a reply from the cache must carry (a tile's
    // X-Spherelet-Bound); none for patches.
    std::vector<std::pair<std::string, std::string>> headers;
  };
  using Value = std::shared_ptr<const Entry>;

  // capacity_bytes = 0 keeps nothing (every find misses).
  explicit PatchCache(size_t capacity_bytes, size_t shards = 16);

  // Keys: see key() below.
  Value find(uint64_t key);
  // Inserts (or replaces) the value; evicts the least recently used entries of its shard while
  // the shard holds more than its share of the capacity. A value bigger than that share is not
  // kept.
  void insert(uint64_t key, Value value);

  // The cache key of one representation of patch `raw_id`: identity or gzip. Below level 29 an
  // id's lowest bit is 0 (it ends in the sentinel bit and zeros), so the flag can take it.
  // REQUIRES: raw_id is a triangle id of level < 29.
  static uint64_t key(uint64_t raw_id, bool gzip) {
    assert((raw_id & 1) == 0);
    return raw_id | (gzip ? 1 : 0);
  }

  size_t bytes() const;
  size_t entries() const;

 private:
  struct Shard {
    mutable std::mutex mutex;
    std::list<std::pair<uint64_t, Value>> lru;  // most recent first
    std::unordered_map<uint64_t, std::list<std::pair<uint64_t, Value>>::iterator> index;
    size_t bytes = 0;
  };
  // Fibonacci hashing (2^64 / the golden ratio): ids differ mostly in their high bits.
  static constexpr uint64_t kFibonacci = 0x9e3779b97f4a7c15ull;
  Shard& shard(uint64_t key) { return shards_[(key * kFibonacci >> 32) % shards_.size()]; }
  // What an entry costs besides its body: the Entry, its shared_ptr's control block, the list
  // node and the index's (an estimate).
  static constexpr size_t kEntryOverhead = 96;
  static size_t cost(const Value& v) {
    size_t c = v->body.size() + kEntryOverhead;
    for (const auto& [name, value] : v->headers) c += name.size() + value.size() + 64;
    return c;
  }

  size_t shard_capacity_;
  std::vector<Shard> shards_;
};

}  // namespace spherelet::server
