#pragma once

// patch_body: the encoded body of one patch, the one way the server makes it. /v1/patch sends it
// as its body; /v1/region frames it, length-delimited, into its stream (wire.h). Made through the
// patch cache (patch_cache.h), so that a popular patch is cut from the store and encoded once.

#include "spherelet/core/triangle_id.h"
#include "spherelet/server/metrics.h"
#include "spherelet/server/patch_cache.h"
#include "spherelet/service/forest_service.h"

namespace spherelet::server {

// The Patch message of `id` (wire.h's patch_message) serialized: protobuf bytes; with `gzip`,
// their gzip form instead where that is smaller by at least a twentieth (Entry::gzip says which).
// Each form is looked up in `cache` first (PatchCache::key) and kept there once made; every call
// counts one hit or one miss in `metrics`. nullptr if `id` is not a patch triangle of `service`.
PatchCache::Value patch_body(const ForestService& service, TriangleId id, bool gzip,
                             PatchCache& cache, Metrics& metrics);

}  // namespace spherelet::server
