#include "spherelet/server/patch_cache.h"

#include <cassert>

namespace spherelet::server {

PatchCache::PatchCache(size_t capacity_bytes, size_t shards)
    : shard_capacity_(capacity_bytes / (shards == 0 ? 1 : shards)),
      shards_(shards == 0 ? 1 : shards) {}

PatchCache::Value PatchCache::find(uint64_t key) {
  Shard& s = shard(key);
  std::lock_guard lock(s.mutex);
  const auto it = s.index.find(key);
  if (it == s.index.end()) return nullptr;
  s.lru.splice(s.lru.begin(), s.lru, it->second);
  return it->second->second;
}

void PatchCache::insert(uint64_t key, Value value) {
  assert(value != nullptr);
  const size_t c = cost(value);
  if (c > shard_capacity_) return;
  Shard& s = shard(key);
  std::lock_guard lock(s.mutex);
  if (const auto it = s.index.find(key); it != s.index.end()) {
    s.bytes -= cost(it->second->second);
    s.lru.erase(it->second);
    s.index.erase(it);
  }
  s.lru.emplace_front(key, std::move(value));
  s.index[key] = s.lru.begin();
  s.bytes += c;
  while (s.bytes > shard_capacity_) {
    auto& [old_key, old_value] = s.lru.back();
    s.bytes -= cost(old_value);
    s.index.erase(old_key);
    s.lru.pop_back();
  }
}

size_t PatchCache::bytes() const {
  size_t total = 0;
  for (const Shard& s : shards_) {
    std::lock_guard lock(s.mutex);
    total += s.bytes;
  }
  return total;
}

size_t PatchCache::entries() const {
  size_t total = 0;
  for (const Shard& s : shards_) {
    std::lock_guard lock(s.mutex);
    total += s.index.size();
  }
  return total;
}

}  // namespace spherelet::server
