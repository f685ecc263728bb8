#include "spherelet/core/sparse_forest.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "spherelet/core/face_transform.h"
#include "spherelet/core/moment_system.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/subdivision.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {
namespace {

constexpr uint32_t kEmpty = UINT32_MAX;

// Butterfly weights (section 3.4), as vertex_transform.cpp: 1/2, 1/8, -1/16.
constexpr std::array<double, 8> kButterflyWeights = {0.5,     0.5,     0.125,   0.125,
                                                     -0.0625, -0.0625, -0.0625, -0.0625};

uint64_t mix(uint64_t x) {  // splitmix64's finaliser
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t hash_position(const Vec3& p) {
  return mix(std::bit_cast<uint64_t>(p.x) ^
             mix(std::bit_cast<uint64_t>(p.y) ^ mix(std::bit_cast<uint64_t>(p.z))));
}

// Bitwise equality: the same vertex has the same bits wherever it is computed.
bool same_bits(const Vec3& a, const Vec3& b) {
  return std::bit_cast<uint64_t>(a.x) == std::bit_cast<uint64_t>(b.x) &&
         std::bit_cast<uint64_t>(a.y) == std::bit_cast<uint64_t>(b.y) &&
         std::bit_cast<uint64_t>(a.z) == std::bit_cast<uint64_t>(b.z);
}

// The corners of id from those of its ancestor at level `from`.
Corners descend(Corners t, TriangleId id, int from) {
  for (int k = from + 1; k <= id.level(); ++k) t = child_of(t, midpoints(t), id.child_position(k));
  return t;
}

std::optional<IdEdge> across(const BaseShape& shape, TriangleId id, int edge) {
  return edge_neighbour(shape, id, edge);
}

// The lower-numbered of the two faces sharing an edge owns it (as in the dense forest).
IdEdge owner_of(const BaseShape& shape, TriangleId face, int edge) {
  const auto b = across(shape, face, edge);
  if (b && b->id.index() < face.index()) return *b;
  return {face, edge};
}

std::array<double, 3> square_difference(const Vec3& p, const Vec3& m) {
  // As vertex_transform.cpp: x_p^2 - x_m^2 = (x_p - x_m)(x_p + x_m), without the cancellation.
  return {(p.x - m.x) * (p.x + m.x), (p.y - m.y) * (p.y + m.y), (p.z - m.z) * (p.z + m.z)};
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
    const auto n = across(shape, id, e);
    if (!n) continue;
    add(n->id);
    for (int k = 0; k < 3; ++k) {
      if (k == n->edge) continue;
      if (const auto nn = across(shape, n->id, k)) add(nn->id);
    }
  }
  return r;
}

EdgeStencil edge_stencil(const BaseShape& shape, TriangleId face, int edge) {
  assert(belongs_to(shape, face) && edge >= 0 && edge <= 2);
  return edge_stencil_with(face, edge, [&](TriangleId f, int k) { return across(shape, f, k); });
}

SitePrediction site_prediction(Predictor kind, const EdgeStencil& s,
                               const std::array<Vec3, 8>& position) {
  SitePrediction p;
  p.kind = kind;
  auto has = [&](int k) { return s.site[k].valid(); };
  switch (kind) {
    case Predictor::kLazy:
      break;
    case Predictor::kLinear:
      p.count = 2;
      p.raw = {0, 1};
      p.weight = {0.5, 0.5};
      break;
    case Predictor::kButterfly: {
      // Section 4.2: missing faces are reflected across the boundary (vertex_transform.cpp).
      p.count = 8;
      const bool no_b = !has(3);
      const uint8_t e1 = has(4) ? 4 : 0, e2 = has(5) ? 5 : 1;
      const uint8_t e3 = has(6) ? 6 : (no_b ? e2 : 1), e4 = has(7) ? 7 : (no_b ? e1 : 0);
      p.raw = {0, 1, 2, static_cast<uint8_t>(no_b ? 2 : 3), e1, e2, e3, e4};
      p.weight = kButterflyWeights;
      break;
    }
    case Predictor::kQuadratic: {
      // Section 4.2: a missing f2 is replaced by the further neighbour e1.
      p.count = 4;
      p.raw = {0, 1, 2, static_cast<uint8_t>(has(3) ? 3 : 4)};
      const Vec3 m = normalized(position[0] + position[1]);
      std::array<MomentColumn, 4> d;
      for (int k = 0; k < 4; ++k) d[k] = square_difference(position[p.raw[k]], m);
      const auto w = min_norm_moment_weights(d, 1.0, {0, 0, 0});
      std::copy(w.begin(), w.end(), p.weight.begin());
      break;
    }
  }
  return p;
}

double predicted_value(const SitePrediction& p, const std::array<double, 8>& v) {
  switch (p.kind) {
    case Predictor::kLazy:
      return 0;
    case Predictor::kLinear:
      return 0.5 * (v[0] + v[1]);
    case Predictor::kQuadratic:
      return p.weight[0] * v[0] + p.weight[1] * v[1] + p.weight[2] * v[2] + p.weight[3] * v[3];
    case Predictor::kButterfly: {
      const double near = v[0] + v[1];
      const double opposite = v[2] + v[3];
      const double far = v[4] + v[5] + v[6] + v[7];
      return 0.5 * near + 0.125 * opposite - 0.0625 * far;
    }
  }
  return 0;
}

std::array<TriangleId, 3> face_aunts(const BaseShape& shape, TriangleId f) {
  std::array<TriangleId, 3> aunt{};
  int missing = -1;
  for (int e = 0; e < 3; ++e) {
    if (const auto n = across(shape, f, e)) {
      aunt[e] = n->id;
    } else {
      missing = e;
    }
  }
  if (missing < 0) return aunt;
  // Section 4.2: the first neighbour of the other aunts that is neither f nor an aunt.
  for (int k = 1; k <= 2; ++k) {
    const TriangleId other = aunt[(missing + k) % 3];
    for (int e = 0; e < 3; ++e) {
      const auto g = across(shape, other, e);
      if (g && g->id != f && g->id != aunt[(missing + 1) % 3] && g->id != aunt[(missing + 2) % 3]) {
        aunt[missing] = g->id;
        return aunt;
      }
    }
  }
  assert(false && "a hemisphere face always has a further neighbour");
  return aunt;
}

// ---------------------------------------------------------------------------------------------
// SparseForest

SparseForest::SparseForest(ShapeKind shape, Restriction rule)
    : shape_(&base_shape(shape)), rule_(rule) {
  for (const Vec3& p : shape_->vertices) {
    const auto v = static_cast<uint32_t>(positions_.size());
    positions_.push_back(p);
    origin_.emplace_back();
    origin_edge_.push_back(0);
    table_insert(vertex_table_.slot, vertex_table_.size, v,
                 [this](uint32_t k) { return hash_position(positions_[k]); });
  }
  for (uint32_t r = 0; r < shape_->root_count(); ++r)
    add_node(TriangleId::root(r), shape_->faces[r]);
}

std::optional<uint32_t> SparseForest::find(TriangleId id) const {
  if (!id.valid()) return std::nullopt;
  const uint32_t t =
      table_find(node_table_.slot, mix(id.raw()), [&](uint32_t k) { return nodes_[k].id == id; });
  if (t == kEmpty) return std::nullopt;
  return t;
}

std::optional<uint32_t> SparseForest::find_vertex(const Vec3& p) const {
  const uint32_t v = table_find(vertex_table_.slot, hash_position(p),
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
               [this](uint32_t k) { return mix(nodes_[k].id.raw()); });
}

uint32_t SparseForest::vertex_for(const Vec3& p, TriangleId face, int edge) {
  if (const auto v = find_vertex(p)) return *v;
  const auto v = static_cast<uint32_t>(positions_.size());
  const IdEdge owner = owner_of(*shape_, face, edge);
  positions_.push_back(p);
  origin_.push_back(owner.id);
  origin_edge_.push_back(static_cast<uint8_t>(owner.edge));
  table_insert(vertex_table_.slot, vertex_table_.size, v,
               [this](uint32_t k) { return hash_position(positions_[k]); });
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

// ---------------------------------------------------------------------------------------------
// IdGeometryCache

IdGeometryCache::IdGeometryCache(const BaseShape& shape, int log2_slots)
    : shape_(&shape), shift_(64 - log2_slots), slot_(size_t{1} << log2_slots) {}

const IdGeometryCache::Entry& IdGeometryCache::entry(TriangleId id) {
  Entry& slot = slot_[(id.raw() * 0x9e3779b97f4a7c15ULL) >> shift_];
  if (slot.id == id) return slot;
  Entry e;
  e.id = id;
  if (id.level() == 0) {
    const Triangle& f = shape_->faces[id.root_index()];
    e.corners = {shape_->vertices[f[0]], shape_->vertices[f[1]], shape_->vertices[f[2]]};
    e.across = shape_->across[id.root_index()];
  } else {
    const TriangleId parent = id.parent();
    const Entry p = entry(parent);  // a copy: its slot may be the one reused below
    const int c = id.child_position(id.level());
    e.corners = child_of(p.corners, midpoints(p.corners), c);
    for (int k = 0; k < 3; ++k) {
      e.across[k] = child_across(parent.index(), c, k, [&](int i) { return p.across[i]; });
    }
  }
  slot = e;
  return slot;
}

std::optional<IdEdge> IdGeometryCache::across(TriangleId id, int edge) {
  const FaceEdge fe = entry(id).across[edge];
  if (!fe.valid()) return std::nullopt;
  return IdEdge{TriangleId::from_index(id.level(), fe.face), fe.edge};
}

size_t IdGeometryCache::memory_bytes() const {
  return slot_.capacity() * sizeof(Entry);
}

namespace {

struct GeometryPool {
  std::mutex mutex;
  std::vector<std::pair<const BaseShape*, std::unique_ptr<IdGeometryCache>>> kept;
};

// Never destroyed, so that a handle outliving static destruction (a detached thread's walk at
// exit) still has a pool to return to.
GeometryPool& geometry_pool() {
  static auto* pool = new GeometryPool;
  return *pool;
}

size_t kept_locked(const GeometryPool& pool, const BaseShape* shape) {
  return static_cast<size_t>(std::count_if(pool.kept.begin(), pool.kept.end(),
                                           [&](const auto& k) { return k.first == shape; }));
}

}  // namespace

PooledGeometryCache::PooledGeometryCache(const BaseShape& shape) : shape_(&shape) {
  GeometryPool& pool = geometry_pool();
  {
    const std::lock_guard lock(pool.mutex);
    for (auto it = pool.kept.rbegin(); it != pool.kept.rend(); ++it) {
      if (it->first == shape_) {
        cache_ = std::move(it->second);
        pool.kept.erase(std::next(it).base());
        return;
      }
    }
  }
  cache_ = std::make_unique<IdGeometryCache>(shape);  // outside the lock: it zeroes 850 KB
}

PooledGeometryCache::~PooledGeometryCache() {
  GeometryPool& pool = geometry_pool();
  const std::lock_guard lock(pool.mutex);
  if (kept_locked(pool, shape_) < kKept) pool.kept.emplace_back(shape_, std::move(cache_));
}

size_t PooledGeometryCache::kept(const BaseShape& shape) {
  GeometryPool& pool = geometry_pool();
  const std::lock_guard lock(pool.mutex);
  return kept_locked(pool, &shape);
}

CornerRing corner_ring(IdGeometryCache& geometry, Corner v) {
  CornerRing r;
  r.corner[r.count++] = v;
  const auto push = [&](Corner c) {
    if (r.count == static_cast<int>(kMaxRing)) {
      throw std::logic_error("a vertex with more faces than a ring holds");
    }
    r.corner[r.count++] = c;
  };
  Corner at = v;
  for (;;) {
    const auto n = geometry.across(at.face, (at.slot + 1) % 3);
    if (!n) break;
    if (n->id == v.face) return r;
    at = {n->id, (n->edge + 1) % 3};  // shared edges run opposite ways
    push(at);
  }
  at = v;
  for (;;) {
    const auto n = geometry.across(at.face, (at.slot + 2) % 3);
    if (!n) return r;
    at = {n->id, (n->edge + 2) % 3};
    push(at);
  }
}

double local_integral(IdGeometryCache& geometry, Corner v) {
  const CornerRing r = corner_ring(geometry, v);
  std::array<double, kMaxRing> area;
  for (int k = 0; k < r.count; ++k) {
    const Corners c = geometry.corners(r.corner[k].face);
    area[static_cast<size_t>(k)] = spherical_triangle_area(c[0], c[1], c[2]);
  }
  return ring_weight(std::span<const double>(area.data(), static_cast<size_t>(r.count)));
}

// ---------------------------------------------------------------------------------------------
// Integrals of the vertex scaling functions (section 3.5), I_{j,v}, by the refinement relation
//   phi_{j,v} = phi_{j+1,v} + sum_m s~_{j,v,m} phi_{j+1,m}
// over every vertex m of level j+1 whose stencil holds v, present or not, down to a stopping level
// where the one-point rule (a third of the areas of the faces around v) applies. The dense
// transform stops at its finest level; here either at a fixed level (SparseQuadrature) or where
// the forest stops refining around v. A vertex at level j is a corner (face, slot) of that level.

namespace {

class StencilGeometry {
 public:
  StencilGeometry(const BaseShape& shape, Predictor kind)
      : geometry_(shape), kind_(kind), predictions_(kPredictionSlots) {}

  Vec3 position(Corner v) { return geometry_.corners(v.face)[v.slot]; }

  // The faces around corner v (corner_ring).
  std::vector<TriangleId> ring(Corner v) {
    const CornerRing r = corner_ring(geometry_, v);
    std::vector<TriangleId> faces(static_cast<size_t>(r.count));
    for (int k = 0; k < r.count; ++k) faces[static_cast<size_t>(k)] = r.corner[k].face;
    return faces;
  }

  // The one-point rule of quadrature.h's vertex_areas, summed as ring_weight sums it (so the
  // local lifting rule has the dense transform's bits).
  double one_point(Corner v) { return local_integral(geometry_, v); }

  // Every vertex m of the next level whose stencil holds v, with the sum of v's weights in it.
  // Such an m lies on an edge of a face around v or of a neighbour of one (Figure 5's sites are
  // corners of A, B and their neighbours).
  std::vector<std::pair<Corner, double>> reverse_stencil(Corner v, const Vec3& p) {
    std::vector<TriangleId> faces = ring(v);
    const size_t around = faces.size();
    for (size_t i = 0; i < around; ++i) {
      for (int e = 0; e < 3; ++e) {
        const auto n = geometry_.across(faces[i], e);
        if (n && std::find(faces.begin(), faces.end(), n->id) == faces.end()) {
          faces.push_back(n->id);
        }
      }
    }
    std::vector<uint64_t> seen;
    std::vector<std::pair<Corner, double>> out;
    for (TriangleId f : faces) {
      for (int e = 0; e < 3; ++e) {
        const auto b = geometry_.across(f, e);
        const IdEdge owner = b && b->id.index() < f.index() ? *b : IdEdge{f, e};
        const uint64_t key = owner.id.raw() | static_cast<uint64_t>(owner.edge);
        if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
        seen.push_back(key);
        const Prediction& pr = prediction(owner, key);
        double w = 0;
        bool holds = false;
        for (int k = 0; k < pr.count; ++k) {
          if (same_bits(pr.site[k], p)) {
            w += pr.weight[k];
            holds = true;
          }
        }
        if (holds) out.push_back({Corner{owner.id.child(0), owner.edge}, w});
      }
    }
    return out;
  }

 private:
  static constexpr size_t kPredictionSlots = size_t{1} << 12;
  struct Prediction {
    uint64_t key = 0;
    int count = 0;
    std::array<Vec3, 8> site;
    std::array<double, 8> weight;
  };

  // Direct-mapped: neighbouring vertices share most of their candidate edges.
  const Prediction& prediction(IdEdge owner, uint64_t key) {
    Prediction& p = predictions_[(key * 0x9e3779b97f4a7c15ULL) >> 52];
    if (p.key == key) return p;
    const EdgeStencil s = edge_stencil_with(
        owner.id, owner.edge, [this](TriangleId f, int k) { return geometry_.across(f, k); });
    std::array<Vec3, 8> pos{};
    for (int k = 0; k < 8; ++k) {
      if (s.site[k].valid()) pos[k] = position(s.site[k]);
    }
    const SitePrediction sp = site_prediction(kind_, s, pos);
    p.key = key;
    p.count = sp.count;
    for (int k = 0; k < sp.count; ++k) {
      p.site[k] = pos[sp.raw[k]];
      p.weight[k] = sp.weight[k];
    }
    return p;
  }

  IdGeometryCache geometry_;
  Predictor kind_;
  std::vector<Prediction> predictions_;
};

struct LevelPosition {
  int level;
  Vec3 p;
  bool operator==(const LevelPosition& o) const { return level == o.level && same_bits(p, o.p); }
};
struct LevelPositionHash {
  size_t operator()(const LevelPosition& k) const {
    return hash_position(k.p) ^ mix(static_cast<uint64_t>(k.level));
  }
};

// The dense forest's integrals at a fixed level, by the refinement relation over virtual
// vertices down to that level, memoised: time and memory grow as 4^level near coarse vertices.
class FixedLevelIntegrals {
 public:
  FixedLevelIntegrals(const BaseShape& shape, Predictor kind, int stop_level)
      : stencils_(shape, kind), stop_level_(stop_level) {}

  double at(int j, Corner v) { return at(j, v, stencils_.position(v)); }

 private:
  double at(int j, Corner v, const Vec3& p) {
    const LevelPosition key{j, p};
    if (const auto it = memo_.find(key); it != memo_.end()) return it->second;
    double value;
    if (j >= stop_level_) {
      value = stencils_.one_point(v);
    } else {
      value = at(j + 1, {v.face.child(v.slot + 1), v.slot}, p);  // child c+1 keeps corner c
      for (const auto& [m, w] : stencils_.reverse_stencil(v, p)) {
        value += w * at(j + 1, m, stencils_.position(m));
      }
    }
    memo_.emplace(key, value);
    return value;
  }

  StencilGeometry stencils_;
  int stop_level_;
  std::unordered_map<LevelPosition, double, LevelPositionHash> memo_;
};

struct FaceSums {
  double area = 0;
  std::array<double, 3> moment{};  // averages of x^2, y^2, z^2
};

// Area and square moments of a face from its descendants at level `stop` (or itself when it is
// at or below it), with the dense transform's rules and order of operations: exact areas summed
// over children, face-rule moments averaged by area (face_transform.cpp, quadrature.cpp).
FaceSums face_sums(const Corners& c, int level, int stop, bool moments) {
  FaceSums s;
  if (level >= stop) {
    s.area = spherical_triangle_area(c[0], c[1], c[2]);
    if (moments) {
      std::array<double, 3> sum{0, 0, 0};
      for (const Vec3& q : face_rule_points(c[0], c[1], c[2])) {
        sum[0] += q.x * q.x;
        sum[1] += q.y * q.y;
        sum[2] += q.z * q.z;
      }
      s.moment = {sum[0] / 3, sum[1] / 3, sum[2] / 3};
    }
    return s;
  }
  const Corners m = midpoints(c);
  std::array<FaceSums, 4> child;
  for (int k = 0; k < 4; ++k) child[k] = face_sums(child_of(c, m, k), level + 1, stop, moments);
  s.area = child[0].area + child[1].area + child[2].area + child[3].area;
  for (int i = 0; i < 3 && moments; ++i) {
    double sum = 0;
    for (int k = 0; k < 4; ++k) sum += child[k].area * child[k].moment[i];
    s.moment[i] = sum / s.area;
  }
  return s;
}

int predictor_sites(Predictor kind) {
  switch (kind) {
    case Predictor::kLinear:
      return 2;
    case Predictor::kQuadratic:
      return 4;
    case Predictor::kButterfly:
      return 8;
    default:
      return 0;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// SparseTransform

SparseTransform::SparseTransform(const SparseForest& forest, Basis basis,
                                 SparseQuadrature quadrature)
    : forest_(&forest),
      basis_(basis),
      quadrature_(quadrature),
      lifting_(is_face_basis(basis) ? LiftingIntegrals::kFinest : quadrature.lifting),
      triangles_(forest.triangle_count()),
      vertices_(forest.vertex_count()) {
  if (!satisfies(forest.restriction(), restriction_for(basis))) {
    throw std::invalid_argument(std::string(basis_name(basis)) +
                                " needs a forest restricted more strictly (section 4.1)");
  }
  if (quadrature.level >= 0 &&
      (quadrature.level < forest.level() || quadrature.level > SparseForest::kMaxLevel)) {
    throw std::invalid_argument("quadrature level " + std::to_string(quadrature.level) +
                                " outside the forest's " + std::to_string(forest.level()) + "..29");
  }
  if (is_face_basis(basis)) {
    build_face(quadrature);
  } else {
    build_vertex();
  }
}

void SparseTransform::extend() {
  const SparseForest& f = *forest_;
  if (f.triangle_count() == triangles_ && f.vertex_count() == vertices_) return;
  if (is_face_basis(basis_)) {
    *this = SparseTransform(f, basis_, quadrature_);
    return;
  }
  if (quadrature_.level >= 0 && quadrature_.level < f.level()) {
    throw std::invalid_argument("quadrature level " + std::to_string(quadrature_.level) +
                                " below the refined forest's " + std::to_string(f.level()));
  }
  const uint32_t first = vertices_;
  triangles_ = f.triangle_count();
  vertices_ = f.vertex_count();
  add_vertices(first);
}

namespace {

template <typename T>
bool same_bits_of(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace

bool SparseTransform::identical(const SparseTransform& o) const {
  if (forest_ != o.forest_ || basis_ != o.basis_ || lifting_ != o.lifting_ || sites_ != o.sites_ ||
      triangles_ != o.triangles_ || vertices_ != o.vertices_ ||
      vertex_levels_.size() != o.vertex_levels_.size() ||
      face_levels_.size() != o.face_levels_.size() || !same_bits_of(area_, o.area_) ||
      !same_bits_of(lift_index_, o.lift_index_)) {
    return false;
  }
  for (size_t j = 0; j < vertex_levels_.size(); ++j) {
    const VertexLevel &a = vertex_levels_[j], &b = o.vertex_levels_[j];
    if (!same_bits_of(a.vertex, b.vertex) || !same_bits_of(a.site, b.site) ||
        !same_bits_of(a.weight, b.weight) || !same_bits_of(a.lift, b.lift)) {
      return false;
    }
  }
  for (size_t j = 0; j < face_levels_.size(); ++j) {
    const FaceLevel &a = face_levels_[j], &b = o.face_levels_[j];
    if (!same_bits_of(a.face, b.face) || !same_bits_of(a.aunt, b.aunt) ||
        !same_bits_of(a.lift, b.lift)) {
      return false;
    }
  }
  return true;
}

size_t SparseTransform::coefficient_count() const {
  return is_face_basis(basis_) ? triangles_ : vertices_;
}

void SparseTransform::build_vertex() {
  sites_ = predictor_sites(predictor(basis_));
  add_vertices(static_cast<uint32_t>(forest_->shape().vertices.size()));
}

// The filters of vertices first.. (every vertex made after those the transform holds), appended
// to their levels' lists, which keep the forest's numbering; extend() says why nothing held
// changes but the paper's lifting weights.
void SparseTransform::add_vertices(uint32_t first) {
  const SparseForest& f = *forest_;
  if (vertex_levels_.size() < static_cast<size_t>(f.level())) vertex_levels_.resize(f.level());
  lift_index_.resize(f.vertex_count(), kEmpty);
  std::vector<size_t> from(vertex_levels_.size());
  for (size_t j = 0; j < from.size(); ++j) from[j] = vertex_levels_[j].vertex.size();
  for (uint32_t v = first; v < f.vertex_count(); ++v) {
    auto& level = vertex_levels_[f.vertex_level(v) - 1];
    lift_index_[v] = static_cast<uint32_t>(level.vertex.size());
    level.vertex.push_back(v);
  }
  add_stencils(from);
  if (!is_lifted(basis_)) return;
  if (lifting_ == LiftingIntegrals::kLocal) {
    build_lifting_by_local_rule(from);
    return;
  }
  // The paper's rule: integrals at each vertex's finest present level, which new faces change.
  for (VertexLevel& level : vertex_levels_) level.lift.clear();
  if (quadrature_.level >= 0) {
    build_lifting_at_level(quadrature_.level);
  } else {
    build_lifting_locally();
  }
}

// Figure 5's stencil and the basis' prediction for the vertices from[j].. of each level j.
void SparseTransform::add_stencils(const std::vector<size_t>& from) {
  const SparseForest& f = *forest_;
  const Predictor kind = predictor(basis_);
  IdGeometryCache geometry(f.shape());
  for (size_t j = 0; j < vertex_levels_.size(); ++j) {
    VertexLevel& level = vertex_levels_[j];
    for (size_t i = from[j]; i < level.vertex.size(); ++i) {
      const IdEdge o = f.origin(level.vertex[i]);
      const EdgeStencil s = edge_stencil_with(
          o.id, o.edge, [&](TriangleId t, int k) { return geometry.across(t, k); });
      std::array<Vec3, 8> pos{};
      for (int k = 0; k < 8; ++k) {
        if (s.site[k].valid()) pos[k] = geometry.corners(s.site[k].face)[s.site[k].slot];
      }
      const SitePrediction p = site_prediction(kind, s, pos);
      for (int k = 0; k < p.count; ++k) {
        const auto v = f.find_vertex(pos[p.raw[k]]);
        if (!v) throw std::logic_error("a stencil site is missing from a restricted forest");
        level.site.push_back(*v);
      }
      if (kind == Predictor::kQuadratic) {
        level.weight.insert(level.weight.end(), p.weight.begin(), p.weight.begin() + 4);
      }
    }
  }
}

// Section 3.5: s_{j,k,m} = I_{j+1,m} / (2 I_{j,k}) for the two ends of m's edge.
void SparseTransform::build_lifting_at_level(int stop) {
  const SparseForest& f = *forest_;
  FixedLevelIntegrals integrals(f.shape(), predictor(basis_), stop);
  for (int j = 0; j < f.level(); ++j) {
    VertexLevel& level = vertex_levels_[j];
    for (uint32_t m : level.vertex) {
      const IdEdge o = f.origin(m);
      const double im = integrals.at(j + 1, {o.id.child(0), o.edge});
      level.lift.push_back(im / (2 * integrals.at(j, {o.id, (o.edge + 1) % 3})));
      level.lift.push_back(im / (2 * integrals.at(j, {o.id, (o.edge + 2) % 3})));
    }
  }
}

// The integrals at each vertex's finest present level, coarsened level by level over the present
// vertices and, one level down, the absent ones their stencils reach (which stop there at once):
// two arrays over the forest's vertices, whatever the depth.
void SparseTransform::build_lifting_locally() {
  const SparseForest& f = *forest_;
  const int top = f.level();
  const uint32_t n = f.vertex_count();
  std::vector<uint8_t> finest(n, 0);
  std::vector<std::vector<uint32_t>> by_level(top + 1);
  for (uint32_t t = 0; t < f.triangle_count(); ++t) {
    const int level = f.id(t).level();
    by_level[level].push_back(t);
    for (uint32_t v : f.corners(t)) finest[v] = std::max(finest[v], static_cast<uint8_t>(level));
  }
  StencilGeometry stencils(f.shape(), predictor(basis_));
  std::vector<double> fine(n, 0.0), coarse(n, 0.0);  // I_{j+1} and I_j
  std::vector<int8_t> stamp(n, -1);
  std::vector<std::pair<uint32_t, Corner>> present;
  for (int j = top; j >= 0; --j) {
    present.clear();
    for (uint32_t t : by_level[j]) {
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = f.corners(t)[k];
        if (stamp[v] == j) continue;
        stamp[v] = static_cast<int8_t>(j);
        present.push_back({v, Corner{f.id(t), k}});
      }
    }
    for (const auto& [v, corner] : present) {
      if (finest[v] == j) {
        coarse[v] = stencils.one_point(corner);
        continue;
      }
      double value = fine[v];
      for (const auto& [m, w] : stencils.reverse_stencil(corner, f.position(v))) {
        const auto k = f.find_vertex(stencils.position(m));
        value += w * (k ? fine[*k] : stencils.one_point(m));
      }
      coarse[v] = value;
    }
    if (j < top) {
      VertexLevel& level = vertex_levels_[j];
      for (size_t i = 0; i < level.vertex.size(); ++i) {
        const double im = fine[level.vertex[i]];
        level.lift.push_back(im / (2 * coarse[level.site[sites_ * i]]));
        level.lift.push_back(im / (2 * coarse[level.site[sites_ * i + 1]]));
      }
    }
    std::swap(fine, coarse);
  }
}

// LiftingIntegrals::kLocal (section 3.5's weights with basis.h's local rule): I_{j+1,m} and
// I_{j,v} by the one-point rule at their own levels, from the rings of ids around m, v1 and v2,
// present or not. Each I_{j,v} is computed once per level it is read at: time proportional to the
// forest, whatever its depth. For the vertices from[j].. of each level j: the others' weights are
// held already and do not change.
void SparseTransform::build_lifting_by_local_rule(const std::vector<size_t>& from) {
  const SparseForest& f = *forest_;
  StencilGeometry stencils(f.shape(), predictor(basis_));
  std::vector<double> coarse(f.vertex_count(), 0.0);
  std::vector<int8_t> stamp(f.vertex_count(), -1);
  auto integral = [&](uint32_t v, Corner corner, int j) {
    if (stamp[v] != j) {
      coarse[v] = stencils.one_point(corner);
      stamp[v] = static_cast<int8_t>(j);
    }
    return coarse[v];
  };
  for (int j = 0; j < f.level(); ++j) {
    VertexLevel& level = vertex_levels_[j];
    for (size_t i = from[j]; i < level.vertex.size(); ++i) {
      const IdEdge o = f.origin(level.vertex[i]);
      const double im = stencils.one_point({o.id.child(0), o.edge});
      const uint32_t* site = level.site.data() + sites_ * i;
      level.lift.push_back(im / (2 * integral(site[0], {o.id, (o.edge + 1) % 3}, j)));
      level.lift.push_back(im / (2 * integral(site[1], {o.id, (o.edge + 2) % 3}, j)));
    }
  }
}

void SparseTransform::build_face(SparseQuadrature q) {
  const SparseForest& f = *forest_;
  const int top = f.level();
  face_levels_.resize(top);
  std::vector<std::vector<uint32_t>> by_level(top + 1);
  for (uint32_t t = 0; t < f.triangle_count(); ++t) by_level[f.id(t).level()].push_back(t);
  for (int j = 0; j < top; ++j) {
    for (uint32_t t : by_level[j]) {
      if (f.subdivided(t)) face_levels_[j].face.push_back(t);
    }
  }
  const std::vector<std::array<double, 3>> moment = face_quadrature(by_level, q);
  if (is_lifted(basis_)) build_face_lifting(moment);
}

// Areas (and for lifted Bio-Haar the square moments) bottom-up: leaves by the chosen rule,
// subdivided faces from their children, as face_transform.cpp coarsens them.
std::vector<std::array<double, 3>> SparseTransform::face_quadrature(
    const std::vector<std::vector<uint32_t>>& by_level, SparseQuadrature q) {
  const SparseForest& f = *forest_;
  const bool lifted = is_lifted(basis_);
  area_.assign(f.triangle_count(), 0.0);
  std::vector<std::array<double, 3>> moment(lifted ? f.triangle_count() : 0);
  for (int j = static_cast<int>(by_level.size()) - 1; j >= 0; --j) {
    for (uint32_t t : by_level[j]) {
      if (!f.subdivided(t)) {
        const int stop = q.level >= 0 ? q.level : j;
        const FaceSums s = face_sums(f.corner_positions(f.id(t)), j, stop, lifted);
        area_[t] = s.area;
        if (lifted) moment[t] = s.moment;
        continue;
      }
      const uint32_t c = f.child(t, 0);
      area_[t] = area_[c] + area_[c + 1] + area_[c + 2] + area_[c + 3];
      for (int i = 0; i < 3 && lifted; ++i) {
        double sum = 0;
        for (uint32_t k = 0; k < 4; ++k) sum += area_[c + k] * moment[c + k][i];
        moment[t][i] = sum / area_[t];
      }
    }
  }
  return moment;
}

// Section 3.6: the s~ that kill x^2, y^2, z^2, solved as face_transform.cpp solves them.
void SparseTransform::build_face_lifting(const std::vector<std::array<double, 3>>& moment) {
  const SparseForest& f = *forest_;
  for (FaceLevel& level : face_levels_) {
    for (uint32_t t : level.face) {
      std::array<uint32_t, 3> aunt;
      const auto ids = face_aunts(f.shape(), f.id(t));
      for (int k = 0; k < 3; ++k) {
        const auto a = f.find(ids[k]);
        if (!a) throw std::logic_error("an aunt is missing from a restricted forest");
        aunt[k] = *a;
      }
      const std::array<uint32_t, 4> sites = {t, aunt[0], aunt[1], aunt[2]};
      std::array<MomentColumn, 4> d;
      for (int k = 0; k < 4; ++k) {
        for (int i = 0; i < 3; ++i) d[k][i] = moment[sites[k]][i] - moment[t][i];
      }
      std::array<double, 9> w;
      for (int m = 1; m <= 3; ++m) {
        MomentColumn r;
        const uint32_t c = f.child(t, m);
        for (int i = 0; i < 3; ++i) r[i] = 0.5 * (moment[c][i] - moment[t][i]);
        const auto s = min_norm_moment_weights(d, 0.0, r);
        std::copy(s.begin() + 1, s.end(), w.begin() + 3 * (m - 1));
      }
      level.aunt.push_back(aunt);
      level.lift.push_back(w);
    }
  }
}

void SparseTransform::check(std::span<const double> c) const {
  if (forest_->triangle_count() != triangles_ || forest_->vertex_count() != vertices_) {
    throw std::invalid_argument("the sparse forest was refined after its transform was made");
  }
  if (c.size() < coefficient_count()) {
    throw std::invalid_argument("coefficient array of " + std::to_string(c.size()) +
                                " entries, the sparse forest needs " +
                                std::to_string(coefficient_count()));
  }
}

// gamma_m = lambda_m - P(lambda) (sign -1) or lambda_m = gamma_m + P(lambda) (sign +1).
void SparseTransform::predict(std::span<double> c, int j, double sign) const {
  const VertexLevel& level = vertex_levels_[j];
  SitePrediction p;
  p.kind = predictor(basis_);
  p.count = sites_;
  if (p.kind == Predictor::kButterfly) p.weight = kButterflyWeights;
  std::array<double, 8> value{};
  for (size_t i = 0; i < level.vertex.size(); ++i) {
    const uint32_t* site = level.site.data() + sites_ * i;
    for (int k = 0; k < sites_; ++k) value[k] = c[site[k]];
    if (p.kind == Predictor::kQuadratic) {
      std::copy_n(level.weight.begin() + static_cast<ptrdiff_t>(4 * i), 4, p.weight.begin());
    }
    c[level.vertex[i]] += sign * predicted_value(p, value);
  }
}

// lambda_v1 += s_v1 gamma_m (sign +1, AnalysisII) or -= (sign -1, SynthesisI).
void SparseTransform::update(std::span<double> c, int j, double sign) const {
  const VertexLevel& level = vertex_levels_[j];
  if (level.lift.empty()) return;
  for (size_t i = 0; i < level.vertex.size(); ++i) {
    const double gamma = c[level.vertex[i]];
    const uint32_t* site = level.site.data() + sites_ * i;
    c[site[0]] += sign * level.lift[2 * i] * gamma;
    c[site[1]] += sign * level.lift[2 * i + 1] * gamma;
  }
}

// Bio-Haar analysis of level j (section 3.6): the parent's average and three gammas.
void SparseTransform::face_average(std::span<double> c, int j) const {
  for (uint32_t t : face_levels_[j].face) {
    const uint32_t k = forest_->child(t, 0);
    const double* w = area_.data() + k;
    const double* child = c.data() + k;
    const double l = (w[0] * child[0] + w[1] * child[1] + w[2] * child[2] + w[3] * child[3]) /
                     (w[0] + w[1] + w[2] + w[3]);
    const double g1 = 0.5 * (child[1] - l), g2 = 0.5 * (child[2] - l), g3 = 0.5 * (child[3] - l);
    c[k] = 0;
    c[k + 1] = g1;
    c[k + 2] = g2;
    c[k + 3] = g3;
    c[t] = l;
  }
}

void SparseTransform::face_split(std::span<double> c, int j) const {
  for (uint32_t t : face_levels_[j].face) {
    const uint32_t k = forest_->child(t, 0);
    const double l = c[t];
    const double c1 = l + 2 * c[k + 1], c2 = l + 2 * c[k + 2], c3 = l + 2 * c[k + 3];
    const double* w = area_.data() + k;
    // The parent's average fixes the central child, as face_transform.cpp.
    c[k] = ((w[0] + w[1] + w[2] + w[3]) * l - (w[1] * c1 + w[2] * c2 + w[3] * c3)) / w[0];
    c[k + 1] = c1;
    c[k + 2] = c2;
    c[k + 3] = c3;
  }
}

// gamma_{j,m} -= sign sum_k s~_k (lambda_k - lambda_*), the aunts' lambdas of level j.
void SparseTransform::face_lift(std::span<double> c, int j, double sign) const {
  const FaceLevel& level = face_levels_[j];
  for (size_t i = 0; i < level.lift.size(); ++i) {
    const uint32_t t = level.face[i];
    const double own = c[t];
    const auto& a = level.aunt[i];
    const double d1 = c[a[0]] - own, d2 = c[a[1]] - own, d3 = c[a[2]] - own;
    const double* s = level.lift[i].data();
    double* g = c.data() + forest_->child(t, 1);
    g[0] -= sign * (s[0] * d1 + s[1] * d2 + s[2] * d3);
    g[1] -= sign * (s[3] * d1 + s[4] * d2 + s[5] * d3);
    g[2] -= sign * (s[6] * d1 + s[7] * d2 + s[8] * d3);
  }
}

void SparseTransform::analyse(std::span<double> c) const {
  check(c);
  const bool faces = is_face_basis(basis_);
  for (int j = forest_->level() - 1; j >= 0; --j) {
    if (faces) {
      face_average(c, j);
      face_lift(c, j, +1);
    } else {
      predict(c, j, -1);
      update(c, j, +1);
    }
  }
}

void SparseTransform::synthesise(std::span<double> c) const {
  check(c);
  const bool faces = is_face_basis(basis_);
  for (int j = 0; j < forest_->level(); ++j) {
    if (faces) {
      face_lift(c, j, -1);
      face_split(c, j);
    } else {
      update(c, j, -1);
      predict(c, j, +1);
    }
  }
}

std::array<double, 2> SparseTransform::lifting_weights(uint32_t m) const {
  if (is_face_basis(basis_) || m >= lift_index_.size() || lift_index_[m] == kEmpty) return {0, 0};
  const VertexLevel& level = vertex_levels_[forest_->vertex_level(m) - 1];
  if (level.lift.empty()) return {0, 0};
  const size_t i = lift_index_[m];
  return {level.lift[2 * i], level.lift[2 * i + 1]};
}

std::span<const double, 9> SparseTransform::face_lifting_weights(uint32_t t) const {
  static constexpr std::array<double, 9> kZero{};
  if (t >= triangles_) return kZero;
  const int j = forest_->id(t).level();
  if (!is_lifted(basis_) || j >= static_cast<int>(face_levels_.size())) return kZero;
  const FaceLevel& level = face_levels_[j];
  const auto it = std::lower_bound(level.face.begin(), level.face.end(), t);
  if (it == level.face.end() || *it != t) return kZero;
  return std::span<const double, 9>(level.lift[static_cast<size_t>(it - level.face.begin())]);
}

size_t SparseTransform::memory_bytes() const {
  size_t bytes = area_.capacity() * sizeof(double) + lift_index_.capacity() * sizeof(uint32_t);
  for (const VertexLevel& l : vertex_levels_) {
    bytes += l.vertex.capacity() * sizeof(uint32_t) + l.site.capacity() * sizeof(uint32_t) +
             (l.weight.capacity() + l.lift.capacity()) * sizeof(double);
  }
  for (const FaceLevel& l : face_levels_) {
    bytes += l.face.capacity() * sizeof(uint32_t) + l.aunt.capacity() * sizeof(l.aunt[0]) +
             l.lift.capacity() * sizeof(l.lift[0]);
  }
  return bytes;
}

FlatVector<double> SparseTransform::supports() const {
  const SparseForest& f = *forest_;
  FlatVector<double> out(coefficient_count(), 0.0);
  auto area = [&](TriangleId id) {
    const Corners c = f.corner_positions(id);
    return spherical_triangle_area(c[0], c[1], c[2]);
  };
  if (is_face_basis(basis_)) {
    // Face wavelets: their parent face (threshold.h).
    for (const FaceLevel& level : face_levels_) {
      for (uint32_t t : level.face) {
        const double root = std::sqrt(area(f.id(t)));
        for (int m = 1; m <= 3; ++m) out[f.child(t, m)] = root;
      }
    }
    return out;
  }
  // Vertex wavelets: the two faces on either side of the vertex's edge.
  for (uint32_t v = static_cast<uint32_t>(f.shape().vertices.size()); v < f.vertex_count(); ++v) {
    const IdEdge o = f.origin(v);
    const auto b = across(f.shape(), o.id, o.edge);
    out[v] = std::sqrt(area(o.id) + (b ? area(b->id) : 0.0));
  }
  return out;
}

ThresholdCount apply_threshold(const SparseTransform& t, std::span<double> c, double eps,
                               double range) {
  const SparseForest& f = t.forest();
  if (c.size() < t.coefficient_count()) {
    throw std::invalid_argument("coefficient array shorter than the sparse forest's");
  }
  const FlatVector<double> support = t.supports();
  const double bound = eps * range;
  const bool faces = is_face_basis(t.basis());
  const size_t roots = faces ? f.shape().root_count() : f.shape().vertices.size();
  ThresholdCount count{roots, faces ? roots + 3 * size_t{f.subdivided_count()} : f.vertex_count()};
  for (size_t i = 0; i < t.coefficient_count(); ++i) {
    if (support[i] == 0) continue;  // a scaling coefficient or a central child
    if (std::abs(c[i]) * support[i] < bound) {
      c[i] = 0;
    } else {
      ++count.kept;
    }
  }
  return count;
}

// ---------------------------------------------------------------------------------------------
// The sparse expansion on a dense forest.

namespace {

void dense_predict(const PredictionStencil& p, double* c) {
  SitePrediction sp;
  sp.kind = p.kind;
  sp.count = p.sites;
  std::array<double, 8> value{};
  for (size_t i = 0; i < p.count; ++i) {
    for (int k = 0; k < p.sites; ++k) {
      value[k] = c[p.site[k][i]];
      sp.weight[k] = p.weight_of(k, i);
    }
    c[p.first_vertex + i] += predicted_value(sp, value);
  }
}

}  // namespace

FlatVector<double> synthesise_on_dense(const SparseTransform& t, std::span<const double> c,
                                       const GeodesicForest& dense) {
  const SparseForest& f = t.forest();
  if (dense.shape_kind() != f.shape_kind() || dense.level() < f.level()) {
    throw std::invalid_argument("the dense forest must be of the same shape and at least as deep");
  }
  if (c.size() < t.coefficient_count()) {
    throw std::invalid_argument("coefficient array shorter than the sparse forest's");
  }
  const int top = dense.level();
  if (!is_face_basis(t.basis())) {
    const VertexTransform dt(dense, t.basis(), t.lifting_integrals());
    // Dense numbers: the base vertices keep theirs; a midpoint is corner e of its owner's
    // central child (geodesic_forest.cpp's child 0 = {m0, m1, m2}).
    auto dense_index = [&](uint32_t v) -> uint32_t {
      if (f.vertex_level(v) == 0) return v;
      const IdEdge o = f.origin(v);
      return dense.faces(o.id.level() + 1)[4 * o.id.index()][o.edge];
    };
    FlatVector<double> out(dense.vertex_count(top), 0.0);
    for (uint32_t v = 0; v < f.vertex_count(); ++v) out[dense_index(v)] = c[v];
    for (int j = 0; j < top; ++j) {
      if (j < f.level() && is_lifted(t.basis())) {
        const auto& level = t.vertex_levels_[j];
        for (size_t i = 0; i < level.vertex.size(); ++i) {
          const double gamma = out[dense_index(level.vertex[i])];
          const uint32_t* site = level.site.data() + t.sites_ * i;
          out[dense_index(site[0])] -= level.lift[2 * i] * gamma;
          out[dense_index(site[1])] -= level.lift[2 * i + 1] * gamma;
        }
      }
      dense_predict(dt.prediction(j), out.data());
    }
    return out;
  }
  const FaceTransform dt(dense, t.basis());
  std::vector<FlatVector<double>> area(top + 1);
  area[top] = face_areas(dense, top);
  for (int j = top - 1; j >= 0; --j) {
    area[j].resize(dense.face_count(j));
    const double* a = area[j + 1].data();
    for (size_t k = 0; k < area[j].size(); ++k) {
      area[j][k] = a[4 * k] + a[4 * k + 1] + a[4 * k + 2] + a[4 * k + 3];
    }
  }
  FlatVector<double> out(dense.face_count(top), 0.0);
  for (uint32_t r = 0; r < f.shape().root_count(); ++r) out[r] = c[r];
  for (uint32_t k = 0; k < f.triangle_count(); ++k) {
    if (!f.subdivided(k)) continue;
    const TriangleId id = f.id(k);
    const size_t base = dense.face_count(id.level()) + 3 * id.index();
    for (int m = 1; m <= 3; ++m) out[base + m - 1] = c[f.child(k, m)];
  }
  FlatVector<double> lambda(dense.face_count(top > 0 ? top - 1 : 0));
  for (int j = 0; j < top; ++j) {
    const uint32_t n = dense.face_count(j);
    if (is_lifted(t.basis())) {
      for (uint32_t face = 0; face < n; ++face) {
        const auto k = f.find(TriangleId::from_index(j, face));
        const bool present = k && f.subdivided(*k);
        const auto s = present ? t.face_lifting_weights(*k) : dt.lifting_weights(j, face);
        const auto sites = dt.lifting_sites(j, face);
        const double own = out[face];
        const double d1 = out[sites[1]] - own, d2 = out[sites[2]] - own, d3 = out[sites[3]] - own;
        double* g = out.data() + n + 3 * size_t{face};
        g[0] += s[0] * d1 + s[1] * d2 + s[2] * d3;
        g[1] += s[3] * d1 + s[4] * d2 + s[5] * d3;
        g[2] += s[6] * d1 + s[7] * d2 + s[8] * d3;
      }
    }
    std::copy_n(out.begin(), n, lambda.begin());
    const double* a = area[j + 1].data();
    for (uint32_t face = 0; face < n; ++face) {
      const double l = lambda[face];
      const double* gamma = out.data() + n + 3 * size_t{face};
      const double c1 = l + 2 * gamma[0], c2 = l + 2 * gamma[1], c3 = l + 2 * gamma[2];
      const double* w = a + 4 * size_t{face};
      const double c0 =
          ((w[0] + w[1] + w[2] + w[3]) * l - (w[1] * c1 + w[2] * c2 + w[3] * c3)) / w[0];
      double* child = out.data() + 4 * size_t{face};
      child[0] = c0;
      child[1] = c1;
      child[2] = c2;
      child[3] = c3;
    }
  }
  return out;
}

}  // namespace spherelet
