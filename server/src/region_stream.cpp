#include "region_stream.h"

#include <algorithm>
#include <stdexcept>

#include "services.h"
#include "spherelet/server/patch_body.h"
#include "spherelet/server/wire.h"

namespace spherelet::server {

RegionStream::RegionStream(const Scope& scope, LatLonBox box, double max_error,
                           std::optional<double> have, bool deep, bool gzip)
    : state_(scope.owner),
      forest_(scope.forest),
      box_(box),
      max_error_(max_error),
      have_(have),
      deep_(deep) {
  if (gzip) gzip_ = std::make_unique<GzipStream>(kGzipLevel);
}

void RegionStream::prepare(Response& head) {
  // A client holding the stream of a bound no larger than max_error lacks nothing (a smaller bound
  // selects a superset, byte for byte); RegionWalk is then empty at once.
  walk_ = std::make_unique<RegionWalk>(*forest_->service, box_, max_error_, have_, deep_);
  head.set(http::field::trailer, "X-Spherelet-Patch-Count");
  // The bound the stream meets (docs/http.md): max_error, or the tolerance when it is larger (the
  // base's, or with the deep patches the whole forest's).
  const ForestHeader& h = forest_->service->header();
  head.set("X-Spherelet-Bound", format_bound(forest_->service->region_bound(max_error_, deep_)));
  head.set("X-Spherelet-Bound-Kind", h.bounds_against_source() ? "source" : "representation");
  // How much of the box has data: "none" (the stream is empty) outside a regional forest's
  // footprint, "part" across its edge, else "all" (docs/http.md, "Regional forests").
  const ForestService& service = *forest_->service;
  head.set("X-Spherelet-Coverage", !service.meets(box_)                       ? "none"
                                   : !h.footprint || h.footprint->holds(box_) ? "all"
                                                                              : "part");
  if (h.footprint) head.set("X-Spherelet-Footprint", footprint_text(h));
}

bool RegionStream::next(std::string& chunk) {
  chunk.clear();
  if (done_) return false;
  // A small first chunk gets the coarse patches to the client soonest.
  const size_t target = first_ ? state_->options.region_chunk_bytes / kFirstChunkDivisor
                               : state_->options.region_chunk_bytes;
  first_ = false;
  std::string raw;
  while (raw.size() < target) {
    if (next_ == ids_.size()) {
      ids_.clear();
      next_ = 0;
      if (!walk_->next(ids_)) break;  // the next level is chosen only when it is needed
    }
    const PatchCache::Value body =
        patch_body(*forest_->service, ids_[next_++], false, forest_->cache, state_->metrics);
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
