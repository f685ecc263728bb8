#include "spherelet/server/wire.h"

#include <google/protobuf/util/json_util.h>

#include <nlohmann/json.hpp>

namespace spherelet::server {

spherelet::v1::Patch to_proto(const PatchView& patch, double quantum) {
  spherelet::v1::Patch p;
  p.set_id(patch.id.raw());
  p.set_name(patch.id.to_string());
  p.set_first_level(patch.first_level);
  p.set_last_level(patch.last_level);
  p.set_coefficient_count(patch.coefficient_count);
  p.set_quantum(quantum);
  p.set_bound(patch.bound);
  p.set_coefficients(patch.coefficients.data(), patch.coefficients.size());
  p.set_child_bounds(patch.child_bounds.data(), patch.child_bounds.size());
  return p;
}

std::optional<spherelet::v1::Patch> patch_message(const ForestService& service, TriangleId id) {
  const std::optional<PatchView> view = service.patch(id);
  if (!view) return std::nullopt;
  return to_proto(*view, service.header().quantum);
}

spherelet::v1::Info make_info(const ForestHeader& header, const std::vector<int>& patch_levels,
                              const std::string& digest) {
  spherelet::v1::Info info;
  info.set_api_version("spherelet.v1");
  info.set_forest_version(digest);
  info.set_format_version(header.version);
  info.set_dataset(header.source);
  info.set_shape(std::string(shape_name(header.shape)));
  info.set_basis(std::string(basis_name(header.basis)));
  info.set_lifting_integrals(std::string(lifting_integrals_name(header.lifting)));
  info.set_level(header.level);
  info.set_band(header.band);
  for (int level : patch_levels) info.add_patch_levels(level);
  info.set_units(header.units);
  info.set_min_value(header.min_value);
  info.set_max_value(header.max_value);
  auto* error = info.mutable_representation_error();
  error->set_max(header.representation_error.max);
  error->set_rms(header.representation_error.rms);
  error->set_relative_l1(header.representation_error.relative_l1);
  info.set_quantum(header.quantum);
  // Every coefficient of the store sent gives the full-resolution representation itself (the
  // stop bound at level L is 0, forest_store.h), so any E >= 0 can be honoured.
  info.set_min_max_error(0);
  info.set_coefficient_count(header.coefficient_count);
  info.set_nonzero_count(header.nonzero_count);
  for (double lambda : header.root_lambda) info.add_root_lambda(lambda);
  return info;
}

void append_delimited(std::string_view message_bytes, std::string& out) {
  uint64_t n = message_bytes.size();
  while (n >= 0x80) {
    out += static_cast<char>((n & 0x7f) | 0x80);
    n >>= 7;
  }
  out += static_cast<char>(n);
  out.append(message_bytes);
}

bool read_delimited(std::string_view& stream, std::string_view& record) {
  uint64_t n = 0;
  size_t i = 0;
  for (int shift = 0;; shift += 7) {
    if (i >= stream.size() || shift > 56) return false;
    const auto byte = static_cast<uint8_t>(stream[i++]);
    n |= uint64_t{byte & 0x7fu} << shift;
    if ((byte & 0x80) == 0) break;
  }
  if (n > stream.size() - i) return false;
  record = stream.substr(i, n);
  stream.remove_prefix(i + n);
  return true;
}

std::string to_json(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  std::string out;
  // Printing a well-formed message cannot fail (no Any, no unknown types).
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

std::string error_json(std::string_view code, std::string_view message) {
  nlohmann::json body = {{"error", {{"code", code}, {"message", message}}}};
  // Messages quote client input, which may be invalid UTF-8: replace, never throw.
  return body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace spherelet::server
