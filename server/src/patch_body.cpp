#include "spherelet/server/patch_body.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "spherelet/server/gzip.h"
#include "spherelet/server/wire.h"

namespace spherelet::server {
namespace {

// The level of a patch's gzip form (zlib's usual default).
constexpr int kPatchGzipLevel = 6;
// Packed varints compress little: the gzip form is kept only where it saves at least
// 1/kGzipSavingDivisor of the bytes (otherwise the identity body is sent, without the
// Content-Encoding a client would have to undo).
constexpr size_t kGzipSavingDivisor = 20;

}  // namespace

PatchCache::Value patch_body(const ForestService& service, TriangleId id, bool gzip,
                             PatchCache& cache, Metrics& metrics) {
  const uint64_t key = PatchCache::key(id.raw(), gzip);
  if (auto hit = cache.find(key)) {
    metrics.patch_cache_hit();
    return hit;
  }
  metrics.patch_cache_miss();
  PatchCache::Value identity = gzip ? cache.find(PatchCache::key(id.raw(), false)) : nullptr;
  if (identity == nullptr) {
    const std::optional<spherelet::v1::Patch> message = patch_message(service, id);
    if (!message) return nullptr;
    auto entry = std::make_shared<PatchCache::Entry>();
    entry->body = message->SerializeAsString();
    identity = entry;
    cache.insert(PatchCache::key(id.raw(), false), identity);
    if (!gzip) return identity;
  }
  std::string gz = gzip_compress(identity->body, kPatchGzipLevel);
  PatchCache::Value value = identity;
  if (gz.size() * kGzipSavingDivisor < identity->body.size() * (kGzipSavingDivisor - 1)) {
    value = std::make_shared<const PatchCache::Entry>(PatchCache::Entry{std::move(gz), true, {}});
  }
  cache.insert(key, value);
  return value;
}

}  // namespace spherelet::server
