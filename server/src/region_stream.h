#pragma once

// RegionStream: the body of /v1/region: the patches that ForestService::region selects,
// coarse to fine, each as a length-delimited Patch message (wire.h). Both the choice (RegionWalk,
// one patch level at a time) and the cutting from the store (or the patch cache) go a chunk at a
// time, so the first chunk leaves before the finer levels are even chosen, and a slow or vanished
// client costs no more than one chunk of work. The patch count, known only at the end, is a
// trailer field. Optionally gzip-encoded as one gzip stream flushed at every chunk.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "router.h"
#include "spherelet/core/region.h"
#include "spherelet/server/gzip.h"
#include "spherelet/service/forest_service.h"

namespace spherelet::server {

class RegionStream : public ChunkSource {
 public:
  // Streams from scope.forest, the version the request was routed to, to its end.
  RegionStream(const Scope& scope, LatLonBox box, double max_error, std::optional<double> have,
               bool deep, bool gzip);

  void prepare(Response& head) override;
  bool next(std::string& chunk) override;
  std::string trailer() const override;

 private:
  std::shared_ptr<SharedState> state_;
  std::shared_ptr<const ServedForest> forest_;
  LatLonBox box_;
  double max_error_;
  std::optional<double> have_;
  bool deep_;  // with the deep patches below the base level (ForestService::region)
  // zlib's fastest level: a region stream is compressed as it is sent, for every request.
  static constexpr int kGzipLevel = 1;
  // The first chunk's share of region_chunk_bytes: 1/kFirstChunkDivisor.
  static constexpr size_t kFirstChunkDivisor = 8;

  std::unique_ptr<GzipStream> gzip_;
  std::unique_ptr<RegionWalk> walk_;
  std::vector<TriangleId> ids_;  // the levels chosen so far, not yet all sent
  size_t next_ = 0;
  size_t sent_ = 0;
  bool done_ = false;
  bool first_ = true;
};

}  // namespace spherelet::server
