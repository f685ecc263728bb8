#include "region_stream.h"

#include <stdexcept>

#include "spherelet/server/wire.h"

namespace spherelet::server {

PatchCache::Value patch_body(SharedState& state, TriangleId id, bool gzip) {
  const uint64_t key = PatchCache::key(id.raw(), gzip);
  if (auto hit = state.cache.find(key)) {
    state.metrics.patch_cache_hit();
    return hit;
  }
  state.metrics.patch_cache_miss();
  PatchCache::Value identity = gzip ? state.cache.find(PatchCache::key(id.raw(), false)) : nullptr;
  if (identity == nullptr) {
    const std::optional<PatchView> view = state.service->patch(id);
    if (!view) return nullptr;
    auto entry = std::make_shared<PatchCache::Entry>();
    entry->body = to_proto(*view, state.service->header().quantum).SerializeAsString();
    identity = entry;
    state.cache.insert(PatchCache::key(id.raw(), false), identity);
    if (!gzip) return identity;
  }
  // Packed varints compress little: keep the gzip form only where it saves a twentieth.
  std::string gz = gzip_compress(identity->body, 6);
  PatchCache::Value value = identity;
  if (gz.size() * 20 < identity->body.size() * 19) {
    value = std::make_shared<const PatchCache::Entry>(PatchCache::Entry{std::move(gz), true});
  }
  state.cache.insert(key, value);
  return value;
}

RegionStream::RegionStream(std::shared_ptr<SharedState> state, LatLonBox box, double max_error,
                           std::optional<double> have, bool gzip)
    : state_(std::move(state)), box_(box), max_error_(max_error), have_(have) {
  if (gzip) gzip_ = std::make_unique<GzipStream>(1);
}

void RegionStream::prepare(Response& head) {
  // A client holding the stream of a bound no larger than max_error lacks nothing (a smaller bound
  // selects a superset, byte for byte); RegionWalk is then empty at once.
  walk_ = std::make_unique<RegionWalk>(*state_->service, box_, max_error_, have_);
  head.set(http::field::trailer, "X-Spherelet-Patch-Count");
}

bool RegionStream::next(std::string& chunk) {
  chunk.clear();
  if (done_) return false;
  // A small first chunk gets the coarse patches to the client soonest.
  const size_t target =
      first_ ? state_->options.region_chunk_bytes / 8 : state_->options.region_chunk_bytes;
  first_ = false;
  std::string raw;
  while (raw.size() < target) {
    if (next_ == ids_.size()) {
      ids_.clear();
      next_ = 0;
      if (!walk_->next(ids_)) break;  // the next level is chosen only when it is needed
    }
    const PatchCache::Value body = patch_body(*state_, ids_[next_++], false);
    if (body == nullptr) throw std::logic_error("region selected a triangle without a patch");
    append_delimited(body->body, raw);
    ++sent_;
  }
  done_ = raw.size() < target;
  if (!gzip_) {
    chunk = std::move(raw);
  } else {
    chunk = gzip_->write(raw);
    if (done_) chunk += gzip_->finish();
  }
  return !chunk.empty();
}

std::string RegionStream::trailer() const {
  return "X-Spherelet-Patch-Count: " + std::to_string(sent_) + "\r\n";
}

}  // namespace spherelet::server
