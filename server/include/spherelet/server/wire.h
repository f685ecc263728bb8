#pragma once

// The wire forms of the engine's answers (proto/spherelet/v1/*.proto): a stored patch as a Patch
// message, the forest's header as Info, the length-delimited framing of the region stream, and
// the JSON bodies (protobuf's canonical JSON mapping with the proto field names; errors as
// {"error":{"code":"...","message":"..."}}).

#include <google/protobuf/message_lite.h>

#include <optional>
#include <string>
#include <string_view>

#include "spherelet/service/forest_service.h"
#include "spherelet/v1/error.pb.h"
#include "spherelet/v1/info.pb.h"
#include "spherelet/v1/patch.pb.h"

namespace spherelet::server {

// The Patch message of one stored patch: its coefficient bytes and bound codes copied verbatim.
spherelet::v1::Patch to_proto(const PatchView& patch, double quantum);
// The Patch message of one deep patch (format version 4): its mask and gamma bytes verbatim, the
// bound once applied, levels id.level() + 1 .. + deep_band.
spherelet::v1::Patch to_proto(const DeepPatchView& patch, int deep_band, double quantum);
// The Patch message of patch `id` of `service` (a deep patch where id's level is L or finer),
// with the forest's quantum; nullopt if `id` has no patch. Both encodings of /v1/patch (protobuf
// through patch_body.h, JSON) start here.
std::optional<spherelet::v1::Patch> patch_message(const ForestService& service, TriangleId id);

// The most runs of hole samples Info carries (three numbers each: about 1 MB of JSON). A mask of
// more is left out (hole_samples still counts it): /v1/info is sent whole, and a mask that big
// wants a route of its own, not built yet (docs/http.md, "Regional forests").
inline constexpr size_t kMaxInfoHoleRuns = 65536;

// The Info message of a served forest (digest = ForestService::digest(); deep_patches =
// ForestStore::deep_patch_count()); with the hole mask when it has at most kMaxInfoHoleRuns runs.
spherelet::v1::Info make_info(const ForestHeader& header, const std::vector<int>& patch_levels,
                              const std::string& digest, uint64_t deep_patches = 0);

// Appends one record of the region stream: a message already serialized (`message_bytes`, as the
// patch cache holds it) behind its size as a varint, protobuf's length-delimited framing: the
// bytes util::SerializeDelimitedToZeroCopyStream writes for the message itself (and Java's
// writeDelimitedTo), without serializing it again. REQUIRES: message_bytes.size() <= INT_MAX.
void append_delimited(std::string_view message_bytes, std::string& out);
// Parses one record from the front of `stream` into `message` (cleared first), with protobuf's
// util::ParseDelimitedFromZeroCopyStream: on true `stream` starts after the record; false, with
// `stream` untouched and `message` unspecified, when the front of `stream` is not one whole record
// whose bytes parse as `message`. For tests and clients.
bool read_delimited(std::string_view& stream, google::protobuf::MessageLite& message);

// The canonical JSON mapping of `message`, field names as in the .proto, defaults included.
std::string to_json(const google::protobuf::Message& message);

// A bound in a header field (X-Spherelet-Bound): the shortest text that reads back as the same
// double.
std::string format_bound(double bound);

// {"error":{"code":"...","message":"..."}}
std::string error_json(std::string_view code, std::string_view message);

}  // namespace spherelet::server
