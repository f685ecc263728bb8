#include "spherelet/core/deep_patch.h"

#include <algorithm>
#include <cassert>
#include <set>
#include <utility>

#include "spherelet/core/id_stencil.h"

namespace spherelet {
namespace {

// The midpoints of the subdivided faces in order, each once (edge_owner's names).
std::vector<IdEdge> midpoints_in_order(const BaseShape& shape,
                                       std::span<const TriangleId> subdivided) {
  std::vector<IdEdge> out;
  std::set<std::pair<uint64_t, int>> seen;
  for (const TriangleId f : subdivided) {
    for (int e = 0; e < 3; ++e) {
      const IdEdge o = edge_owner(shape, f, e);
      if (seen.insert({o.id.raw(), o.edge}).second) out.push_back(o);
    }
  }
  return out;
}

}  // namespace

std::optional<int64_t> DeepPatch::gamma_of(IdEdge owner) const {
  for (size_t k = 0; k < midpoint.size(); ++k) {
    if (midpoint[k].id == owner.id && midpoint[k].edge == owner.edge) return gamma[k];
  }
  return std::nullopt;
}

bool DeepPatch::is_subdivided(TriangleId f) const {
  return std::find(subdivided.begin(), subdivided.end(), f) != subdivided.end();
}

size_t deep_mask_bytes(size_t faces_with_bits) {
  return (4 * faces_with_bits + 7) / 8;
}

void encode_deep_patch(const BaseShape& shape, TriangleId id, int band,
                       const std::function<bool(TriangleId)>& subdivided,
                       const std::function<int64_t(IdEdge)>& gamma, std::vector<uint8_t>& mask,
                       std::vector<int64_t>& gammas) {
  assert(band >= 1 && subdivided(id));
  // The deepest level whose subdivision is here; no face of level 29 has children.
  const int last = std::min(id.level() + band - 1, TriangleId::kMaxLevel - 1);
  std::vector<TriangleId> order;
  std::vector<bool> bits;
  auto visit = [&](auto& self, TriangleId f) -> void {
    order.push_back(f);
    if (f.level() >= last) return;
    std::array<bool, 4> sub{};
    for (int c = 0; c < 4; ++c) bits.push_back(sub[c] = subdivided(f.child(c)));
    for (int c = 0; c < 4; ++c)
      if (sub[c]) self(self, f.child(c));
  };
  visit(visit, id);
  mask.assign((bits.size() + 7) / 8, 0);
  for (size_t i = 0; i < bits.size(); ++i)
    if (bits[i]) mask[i / 8] |= static_cast<uint8_t>(1u << (i % 8));
  gammas.clear();
  for (const IdEdge m : midpoints_in_order(shape, order)) gammas.push_back(gamma(m));
}

std::optional<DeepPatch> decode_deep_patch(const BaseShape& shape, TriangleId id, int band,
                                           std::span<const uint8_t> mask,
                                           std::span<const int64_t> gammas, std::string* error) {
  assert(band >= 1);
  auto fail = [&](const char* why) -> std::optional<DeepPatch> {
    if (error) *error = why;
    return std::nullopt;
  };
  DeepPatch p;
  p.id = id;
  p.band = band;
  const int last = std::min(id.level() + band - 1, TriangleId::kMaxLevel - 1);
  size_t bit = 0;
  bool short_mask = false;
  auto read = [&]() {
    if (bit / 8 >= mask.size()) {
      short_mask = true;
      return false;
    }
    const bool b = (mask[bit / 8] >> (bit % 8)) & 1u;
    ++bit;
    return b;
  };
  auto visit = [&](auto& self, TriangleId f) -> void {
    p.subdivided.push_back(f);
    if (f.level() >= last || short_mask) return;
    std::array<bool, 4> sub{};
    for (int c = 0; c < 4; ++c) sub[c] = read();
    for (int c = 0; c < 4; ++c)
      if (sub[c]) self(self, f.child(c));
  };
  visit(visit, id);
  if (short_mask) return fail("a deep patch's mask is shorter than its tree");
  if (deep_mask_bytes(bit / 4) != mask.size())
    return fail("a deep patch's mask is longer than its tree");
  for (size_t b = bit; b < 8 * mask.size(); ++b)
    if ((mask[b / 8] >> (b % 8)) & 1u) return fail("a deep patch's mask sets bits past its tree");
  p.midpoint = midpoints_in_order(shape, p.subdivided);
  if (p.midpoint.size() != gammas.size())
    return fail("a deep patch's gamma count does not match its mask");
  p.gamma.assign(gammas.begin(), gammas.end());
  return p;
}

}  // namespace spherelet
