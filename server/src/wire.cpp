#include "spherelet/server/wire.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cassert>
#include <charconv>
#include <climits>
#include <nlohmann/json.hpp>

namespace spherelet::server {

spherelet::v1::Patch to_proto(const PatchView& patch, double quantum) {
  spherelet::v1::Patch p;
  p.set_id(patch.id.raw());
  p.set_first_level(patch.first_level);
  p.set_last_level(patch.last_level);
  p.set_coefficient_count(patch.coefficient_count);
  p.set_quantum(quantum);
  p.set_bound_code(encode_bound(patch.bound));
  p.set_coefficients(patch.coefficients.data(), patch.coefficients.size());
  p.set_children(patch.child_bounds.data(), patch.child_bounds.size());
  return p;
}

spherelet::v1::Patch to_proto(const DeepPatchView& patch, int deep_band, double quantum) {
  spherelet::v1::Patch p;
  p.set_id(patch.id.raw());
  p.set_first_level(patch.id.level() + 1);
  p.set_last_level(patch.id.level() + deep_band);
  p.set_coefficient_count(patch.coefficient_count);
  p.set_quantum(quantum);
  p.set_bound_code(encode_bound(patch.applied_bound));
  p.set_coefficients(patch.coefficients.data(), patch.coefficients.size());
  p.set_mask(patch.mask.data(), patch.mask.size());
  return p;
}

std::optional<spherelet::v1::Patch> patch_message(const ForestService& service, TriangleId id) {
  const ForestHeader& h = service.header();
  if (id.valid() && id.level() >= h.level) {
    const std::optional<DeepPatchView> deep = service.deep_patch(id);
    if (!deep) return std::nullopt;
    return to_proto(*deep, h.deep_band, h.quantum);
  }
  const std::optional<PatchView> view = service.patch(id);
  if (!view) return std::nullopt;
  return to_proto(*view, h.quantum);
}

namespace {

size_t hole_runs(const HoleMask& m) {
  size_t n = 0;
  for (int r = 0; r < m.grid().height; ++r) n += m.row(r).size();
  return n;
}

}  // namespace

spherelet::v1::Info make_info(const ForestHeader& header, const std::vector<int>& patch_levels,
                              const std::string& digest, uint64_t deep_patches) {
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
  // Against the source, a smaller bound than the tolerance cannot be met; against the
  // representation, every coefficient sent gives the representation itself.
  const bool source = header.bounds_against_source();
  info.set_min_max_error(source ? header.base_tolerance : 0);
  info.set_bound_kind(source ? "source" : "representation");
  info.set_tolerance(source ? header.tolerance : 0);
  info.set_base_tolerance(source ? header.base_tolerance : 0);
  info.set_max_level(header.has_deep_levels() ? header.deep_level : header.level);
  info.set_deep_patches(deep_patches);
  info.set_deep_band(header.has_deep_levels() ? header.deep_band : 0);
  info.set_source_samples(header.source_samples);
  info.set_coefficient_count(header.coefficient_count);
  info.set_nonzero_count(header.nonzero_count);
  for (double lambda : header.root_lambda) info.add_root_lambda(lambda);
  info.set_body(header.body);
  info.set_radius(header.radius);
  if (const auto& box = header.footprint) {
    auto* f = info.mutable_footprint();
    f->set_west(box->west);
    f->set_south(box->south);
    f->set_east(box->east);
    f->set_north(box->north);
  }
  info.set_hole_samples(header.holes ? header.holes->hole_count() : 0);
  if (const auto& holes = header.holes; holes && hole_runs(*holes) <= kMaxInfoHoleRuns) {
    const HoleMask::Grid& g = holes->grid();
    auto* m = info.mutable_holes();
    m->set_lon0(g.lon0);
    m->set_lat0(g.lat0);
    m->set_dlon(g.dlon);
    m->set_dlat(g.dlat);
    m->set_width(static_cast<uint32_t>(g.width));
    m->set_height(static_cast<uint32_t>(g.height));
    for (int r = 0; r < g.height; ++r) {
      for (const auto& [begin, end] : holes->row(r)) {
        m->add_runs(static_cast<uint32_t>(r));
        m->add_runs(begin);
        m->add_runs(end);
      }
    }
  }
  return info;
}

void append_delimited(std::string_view message_bytes, std::string& out) {
  using google::protobuf::io::CodedOutputStream;
  // SerializeDelimitedToCodedStream's framing: WriteVarint32 of the size, then the message.
  assert(message_bytes.size() <= INT_MAX);  // protobuf's bound on one message
  const auto size = static_cast<uint32_t>(message_bytes.size());
  const size_t at = out.size();
  out.resize(at + CodedOutputStream::VarintSize32(size));
  CodedOutputStream::WriteVarint32ToArray(size, reinterpret_cast<uint8_t*>(out.data() + at));
  out.append(message_bytes);
}

bool read_delimited(std::string_view& stream, google::protobuf::MessageLite& message) {
  message.Clear();
  google::protobuf::io::ArrayInputStream input(
      stream.data(), static_cast<int>(std::min<size_t>(stream.size(), INT_MAX)));
  if (!google::protobuf::util::ParseDelimitedFromZeroCopyStream(&message, &input, nullptr)) {
    return false;
  }
  // ParseDelimitedFromZeroCopyStream's CodedInputStream, gone, has backed `input` up to the
  // first byte it did not use: the record's end.
  stream.remove_prefix(static_cast<size_t>(input.ByteCount()));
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

std::string format_bound(double bound) {
  char text[32];
  const auto r = std::to_chars(text, text + sizeof text, bound);
  return std::string(text, r.ptr);
}

}  // namespace spherelet::server
