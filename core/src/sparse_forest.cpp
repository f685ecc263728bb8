#include "spherelet/core/sparse_forest.h"

#include <algorithm>
#include <cassert>

#include "spherelet/core/hashing.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {
namespace {

constexpr uint32_t kEmpty = UINT32_MAX;

// The corners of id from those of its ancestor at level `from`.
Corners descend(Corners t, TriangleId id, int from) {
  for (int k = from + 1; k <= id.level(); ++k) t = child_of(t, midpoints(t), id.child_position(k));
  return t;
}

template <typename Matches>
uint32_t table_find(const std::vector<uint32_t>& slot, uint64_t hash, Matches matches) {
  if (slot.empty()) return kEmpty;
  const size_t mask = slot.size() - 1;
  for (size_t i = hash & mask;; i = (i + 1) & mask) {
    if (slot[i] == kEmpty || matches(slot[i])) return slot[i];
  }
}

// Linear probing, kept at most half full.
template <typename HashOf>
void table_insert(std::vector<uint32_t>& slot, uint32_t& size, uint32_t index, HashOf hash_of) {
  if (2 * (size_t{size} + 1) > slot.size()) {
    std::vector<uint32_t> old = std::move(slot);
    slot.assign(std::max<size_t>(16, 2 * old.size()), kEmpty);
    size = 0;
    for (uint32_t k : old) {
      if (k != kEmpty) table_insert(slot, size, k, hash_of);
    }
  }
  const size_t mask = slot.size() - 1;
  size_t i = hash_of(index) & mask;
  while (slot[i] != kEmpty) i = (i + 1) & mask;
  slot[i] = index;
  ++size;
}

}  // namespace

Restriction restriction_for(Basis b) {
  switch (b) {
    case Basis::kQuadratic:
    case Basis::kLiftedQuadratic:
    case Basis::kLiftedBioHaar:
      return Restriction::kNeighbours;
    case Basis::kButterfly:
    case Basis::kLiftedButterfly:
      return Restriction::kTwoNeighbourhood;
    default:
      return Restriction::kNone;
  }
}

RequiredFaces required_faces(const BaseShape& shape, Restriction rule, TriangleId id) {
  assert(belongs_to(shape, id));
  RequiredFaces r;
  auto add = [&](TriangleId f) {
    if (f == id) return;
    for (int k = 0; k < r.count; ++k) {
      if (r.face[k] == f) return;
    }
    r.face[r.count++] = f;
  };
  if (rule == Restriction::kNone) return r;
  if (rule == Restriction::kNeighbours) {
    // The aunts of lifted Bio-Haar: the neighbours, and at the boundary a further one.
    for (TriangleId a : face_aunts(shape, id)) add(a);
    return r;
  }
  for (int e = 0; e < 3; ++e) {
    const auto n = edge_neighbour(shape, id, e);
    if (!n) continue;
    add(n->id);
    for (int k = 0; k < 3; ++k) {
      if (k == n->edge) continue;
      if (const auto nn = edge_neighbour(shape, n->id, k)) add(nn->id);
    }
  }
  return r;
}

SparseForest::SparseForest(ShapeKind shape, Restriction rule)
    : shape_(&base_shape(shape)), rule_(rule) {
  for (const Vec3& p : shape_->vertices) {
    const auto v = static_cast<uint32_t>(positions_.size());
    positions_.push_back(p);
    origin_.emplace_back();
    origin_edge_.push_back(0);
    table_insert(vertex_table_.slot, vertex_table_.size, v,
                 [this](uint32_t k) { return position_hash(positions_[k]); });
  }
  for (uint32_t r = 0; r < shape_->root_count(); ++r)
    add_node(TriangleId::root(r), shape_->faces[r]);
}

std::optional<uint32_t> SparseForest::find(TriangleId id) const {
  if (!id.valid()) return std::nullopt;
  const uint32_t t =
      table_find(node_table_.slot, mix64(id.raw()), [&](uint32_t k) { return nodes_[k].id == id; });
  if (t == kEmpty) return std::nullopt;
  return t;
}

std::optional<uint32_t> SparseForest::find_vertex(const Vec3& p) const {
  const uint32_t v = table_find(vertex_table_.slot, position_hash(p),
                                [&](uint32_t k) { return same_bits(positions_[k], p); });
  if (v == kEmpty) return std::nullopt;
  return v;
}

IdEdge SparseForest::origin(uint32_t v) const {
  assert(origin_[v].valid());
  return {origin_[v], origin_edge_[v]};
}

void SparseForest::add_node(TriangleId id, const std::array<uint32_t, 3>& corner) {
  const auto t = static_cast<uint32_t>(nodes_.size());
  nodes_.push_back({id, kNone, corner});
  table_insert(node_table_.slot, node_table_.size, t,
               [this](uint32_t k) { return mix64(nodes_[k].id.raw()); });
}

uint32_t SparseForest::vertex_for(const Vec3& p, TriangleId face, int edge) {
  if (const auto v = find_vertex(p)) return *v;
  const auto v = static_cast<uint32_t>(positions_.size());
  const IdEdge owner = edge_owner(*shape_, face, edge);
  positions_.push_back(p);
  origin_.push_back(owner.id);
  origin_edge_.push_back(static_cast<uint8_t>(owner.edge));
  table_insert(vertex_table_.slot, vertex_table_.size, v,
               [this](uint32_t k) { return position_hash(positions_[k]); });
  return v;
}

// Figure 1's step on one triangle, with the dense forest's child conventions.
void SparseForest::subdivide(uint32_t t) {
  const TriangleId id = nodes_[t].id;
  const std::array<uint32_t, 3> a = nodes_[t].corner;
  const Corners p = {positions_[a[0]], positions_[a[1]], positions_[a[2]]};
  const Corners mid = midpoints(p);
  std::array<uint32_t, 3> m;
  for (int e = 0; e < 3; ++e) m[e] = vertex_for(mid[e], id, e);
  nodes_[t].child = static_cast<uint32_t>(nodes_.size());
  add_node(id.child(0), {m[0], m[1], m[2]});
  add_node(id.child(1), {a[0], m[2], m[1]});
  add_node(id.child(2), {m[2], a[1], m[0]});
  add_node(id.child(3), {m[1], m[0], a[2]});
  level_ = std::max(level_, id.level() + 1);
  ++subdivided_;
}

void SparseForest::ensure_present(TriangleId id) {
  if (contains(id)) return;
  const TriangleId parent = id.parent();
  ensure_present(parent);
  refine(parent);
}

bool SparseForest::refine(TriangleId id) {
  const auto t = find(id);
  if (!t || id.level() >= kMaxLevel) return false;
  if (subdivided(*t)) return true;
  // Section 4.1: what the children's stencils read exists first. Making it present refines only
  // coarser triangles, so id stays a leaf meanwhile.
  const RequiredFaces need = required_faces(*shape_, rule_, id);
  for (int k = 0; k < need.count; ++k) ensure_present(need.face[k]);
  subdivide(*t);
  return true;
}

bool SparseForest::insert(TriangleId id) {
  if (!belongs_to(*shape_, id)) return false;
  ensure_present(id);
  return true;
}

std::array<Vec3, 3> SparseForest::corner_positions(TriangleId id) const {
  assert(belongs_to(*shape_, id));
  for (int k = id.level(); k >= 0; --k) {
    if (const auto t = find(id.parent(k))) {
      const auto& c = nodes_[*t].corner;
      return descend({positions_[c[0]], positions_[c[1]], positions_[c[2]]}, id, k);
    }
  }
  assert(false && "the roots are always present");
  return {};
}

size_t SparseForest::memory_bytes() const {
  return nodes_.capacity() * sizeof(Node) + node_table_.slot.capacity() * sizeof(uint32_t) +
         positions_.capacity() * sizeof(Vec3) + origin_.capacity() * sizeof(TriangleId) +
         origin_edge_.capacity() + vertex_table_.slot.capacity() * sizeof(uint32_t);
}
}  // namespace spherelet
