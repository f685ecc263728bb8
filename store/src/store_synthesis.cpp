#include "spherelet/store/store_synthesis.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/id_geometry.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/patch_order.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"

namespace spherelet {
namespace {

// One geometry cache per thread and shape: corners and neighbours of the ids near the point's
// path, each derived from its parent's in O(1). 2^11 slots (about 280 KB) hold a level-10 query's
// few hundred triangles and their ancestors.
IdGeometryCache& geometry(const BaseShape& shape) {
  thread_local std::array<std::unique_ptr<IdGeometryCache>, 4> cache;
  auto& c = cache[static_cast<size_t>(shape.kind)];
  if (!c) c = std::make_unique<IdGeometryCache>(shape, 11);
  return *c;
}

// I_{j,v} by the local lifting rule (local_integral), memoised per thread and shape by the
// vertex's position and level in a direct-mapped cache: the lifting of one level-j vertex reads
// I_{j+1} at the midpoints of its edges, which its neighbours' liftings read again, and nearby
// queries share most of them. 2^12 slots (160 KB) hold the integrals of a level-10 query.
class IntegralCache {
 public:
  double at(IdGeometryCache& g, Corner v, const Vec3& p) {
    const int level = v.face.level();
    uint64_t h = std::bit_cast<uint64_t>(p.x) * 0x9e3779b97f4a7c15ULL;
    h = (h ^ std::bit_cast<uint64_t>(p.y)) * 0x9e3779b97f4a7c15ULL;
    h = (h ^ std::bit_cast<uint64_t>(p.z) ^ static_cast<uint64_t>(level)) * 0x9e3779b97f4a7c15ULL;
    Entry& e = slot_[h >> (64 - kBits)];
    if (e.level != level || e.p.x != p.x || e.p.y != p.y || e.p.z != p.z) {
      e = {p, level, local_integral(g, v)};
    }
    return e.value;
  }

 private:
  static constexpr int kBits = 12;
  struct Entry {
    Vec3 p;
    int level = -1;
    double value = 0;
  };
  std::vector<Entry> slot_ = std::vector<Entry>(size_t{1} << kBits);
};

IntegralCache& integrals(const BaseShape& shape) {
  thread_local std::array<std::unique_ptr<IntegralCache>, 4> cache;
  auto& c = cache[static_cast<size_t>(shape.kind)];
  if (!c) c = std::make_unique<IntegralCache>();
  return *c;
}

// 4^n.
uint64_t quad(int n) {
  return uint64_t{1} << (2 * n);
}

// The patch layout's ownership (patch_layout.h): the face with the smaller quadtree index owns
// its edge's midpoint; a face on the hemisphere's rim owns the midpoints of its rim edges.
struct Owner {
  TriangleId face;
  int edge = 0;
};
Owner owner_of(IdGeometryCache& g, TriangleId f, int edge) {
  const auto n = g.across(f, edge);
  if (n && n->id < f) return {n->id, n->edge};
  return {f, edge};
}

}  // namespace

// --- StoreGammas -------------------------------------------------------------------------------

StoreGammas::StoreGammas(const ForestStore& store, size_t slots) : store_(&store) {
  int bits = 0;
  while ((size_t{1} << bits) < slots) ++bits;
  shift_ = 64 - bits;
  slot_.resize(size_t{1} << bits);
  const int L = store.header().level;
  patch_level_of_.assign(L + 1, 0);
  for (int l = 1; l <= L; ++l) {
    for (int a : store.patch_levels()) {
      if (a < l) patch_level_of_[l] = a;
    }
  }
}

std::shared_ptr<const StoreGammas::Decoded> StoreGammas::decode(TriangleId t) const {
  // Fibonacci hashing from the top bits: ids of one level differ only above their sentinel.
  const size_t h = shift_ == 64 ? 0 : (t.raw() * 0x9e3779b97f4a7c15ULL) >> shift_;
  {
    const std::lock_guard lock(mutex_);
    if (slot_[h] && slot_[h]->id == t) return slot_[h];
  }
  const auto p = store_->patch_coefficients(t);
  if (!p) throw std::runtime_error("the store has no patch " + t.to_string());
  std::vector<int64_t> q;
  std::string why;
  if (!decode_coefficients(p->coefficients, p->coefficient_count, q, &why)) {
    throw std::runtime_error("patch " + t.to_string() + " does not decode: " + why);
  }
  // The canonical order from ids (patch_order.h); the slots of edges a face does not own stay NaN.
  IdGeometryCache& g = geometry(base_shape(store_->header().shape));
  const std::vector<IdEdge> edges = patch_edges(g, t, p->last_level);
  if (edges.size() != q.size()) {
    throw std::runtime_error("patch " + t.to_string() + " has " + std::to_string(q.size()) +
                             " coefficients, its triangle " + std::to_string(edges.size()));
  }
  auto d = std::make_shared<Decoded>();
  d->id = t;
  const int a = t.level();
  d->value.assign(quad(p->last_level - a) - 1, std::nan(""));
  const double quantum = store_->header().quantum;
  for (size_t k = 0; k < edges.size(); ++k) {
    const TriangleId f = edges[k].id;
    const uint64_t per = quad(f.level() - a);
    const uint64_t local = f.index() - t.index() * per;
    d->value[per - 1 + 3 * local + static_cast<size_t>(edges[k].edge)] =
        static_cast<double>(q[k]) * quantum;
  }
  const std::lock_guard lock(mutex_);
  slot_[h] = d;
  ++decoded_;
  return d;
}

double StoreGammas::gamma(TriangleId owner, int edge) const {
  const int l = owner.level() + 1;
  assert(l >= 1 && l < static_cast<int>(patch_level_of_.size()));
  const int a = patch_level_of_[l];
  const TriangleId t = owner.parent(a);
  const uint64_t per = quad(l - 1 - a);
  const uint64_t local = owner.index() - t.index() * per;
  const auto d = decode(t);
  return d->value[per - 1 + 3 * local + static_cast<size_t>(edge)];
}

size_t StoreGammas::decoded_count() const {
  const std::lock_guard lock(mutex_);
  return decoded_;
}

size_t StoreGammas::memory_bytes() const {
  const std::lock_guard lock(mutex_);
  size_t bytes = slot_.capacity() * sizeof(slot_[0]);
  for (const auto& d : slot_) {
    if (d) bytes += sizeof(Decoded) + d->value.capacity() * sizeof(double);
  }
  return bytes;
}

// --- StoreSynthesis ----------------------------------------------------------------------------

namespace {

// A vertex of level j as a corner of a level-j triangle id, with what its lambda_j is made of:
// an old vertex copies its lambda_{j-1} (deps[0]); a new one adds its gamma (owned by face
// `owner`, edge `owner_edge`) to the prediction from its sites (deps[0..count)).
struct Node {
  Corner at;
  Vec3 position;
  bool old = false;
  uint32_t deps = 0;  // into IdSynthesis::deps_
  TriangleId owner;
  int owner_edge = 0;
  SitePrediction prediction;
};

struct Range {
  size_t begin = 0, end = 0;
};

uint64_t position_hash(const Vec3& p) {
  uint64_t h = std::bit_cast<uint64_t>(p.x);
  h = (h ^ std::bit_cast<uint64_t>(p.y)) * 0x9e3779b97f4a7c15ULL;
  h = (h ^ std::bit_cast<uint64_t>(p.z)) * 0x9e3779b97f4a7c15ULL;
  return h ^ (h >> 29);
}

bool same(const Vec3& a, const Vec3& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}

// The memoised local synthesis of one query (as point_synthesis.cpp's VertexSynthesis, with
// triangle ids for the dense forest's vertex numbers).
class IdSynthesis {
 public:
  IdSynthesis(const ForestStore& store, const StoreGammas& gammas, int cut)
      : store_(store),
        shape_(base_shape(store.header().shape)),
        kind_(predictor(store.header().basis)),
        lifted_(is_lifted(store.header().basis)),
        gammas_(gammas),
        g_(geometry(shape_)),
        integrals_(integrals(shape_)),
        cut_(cut) {}

  double run(TriangleId finest, const Vec3& q);

 private:
  void collect(int j);
  void add_dependencies(Node& n);
  void merge(uint32_t base);
  void synthesise_level(int j);
  double lifted(const Node& n, double lambda) const;

  const ForestStore& store_;
  const BaseShape& shape_;
  Predictor kind_;
  bool lifted_;
  const StoreGammas& gammas_;
  IdGeometryCache& g_;
  IntegralCache& integrals_;
  int cut_;
  std::vector<Node> nodes_;
  std::vector<Range> sets_;
  std::vector<Node> candidates_;  // one level's dependencies, in deps_ order
  std::vector<uint32_t> deps_;
  std::vector<double> lambda_;
  std::vector<uint64_t> table_;
};

double IdSynthesis::run(TriangleId finest, const Vec3& q) {
  const int top = finest.level();
  sets_.resize(top + 1);
  nodes_.reserve(32 * size_t(top + 1));
  deps_.reserve(128 * size_t(top + 1));
  const auto corners = g_.corners(finest);
  for (int s = 0; s < 3; ++s) {
    Node n;
    n.at = {finest, s};
    n.position = corners[s];
    nodes_.push_back(n);
  }
  sets_[top] = {0, 3};
  for (int j = top - 1; j >= 0; --j) collect(j);

  lambda_.assign(nodes_.size(), 0.0);
  const std::vector<double>& root_lambda = store_.header().root_lambda;
  for (size_t i = sets_[0].begin; i < sets_[0].end; ++i) {
    const Corner& c = nodes_[i].at;
    lambda_[i] = root_lambda.at(shape_.faces[c.face.root_index()][static_cast<size_t>(c.slot)]);
  }
  for (int j = 0; j < top; ++j) synthesise_level(j);
  return interpolate_gnomonic(q, corners[0], corners[1], corners[2], lambda_[0], lambda_[1],
                              lambda_[2]);
}

// S_{j+1} -> S_j: an old vertex needs its own lambda_j, a new one the sites of its stencil.
void IdSynthesis::collect(int j) {
  const Range next = sets_[j + 1];
  const auto base = static_cast<uint32_t>(deps_.size());
  candidates_.clear();
  for (size_t i = next.begin; i < next.end; ++i) {
    nodes_[i].deps = base + static_cast<uint32_t>(candidates_.size());
    add_dependencies(nodes_[i]);
  }
  deps_.resize(base + candidates_.size());
  const size_t begin = nodes_.size();
  merge(base);
  sets_[j] = {begin, nodes_.size()};
}

// A corner (F, s) of level j+1: old when F is the corner child that keeps its parent's vertex in
// slot s (base_shape.h: child c >= 1 keeps vertex c - 1 in its slot); otherwise the midpoint of
// the parent's edge 3 - s - (c - 1) (subdivision.h's child_of), or of edge s in the central child.
void IdSynthesis::add_dependencies(Node& n) {
  const TriangleId f = n.at.face;
  const TriangleId parent = f.parent();
  const int c = f.child_position(f.level());
  const int s = n.at.slot;
  const auto position = [&](const Corner& k) {
    return g_.corners(k.face)[static_cast<size_t>(k.slot)];
  };
  if (c != 0 && s == c - 1) {
    n.old = true;
    Node d;
    d.at = {parent, s};
    d.position = n.position;
    candidates_.push_back(d);
    return;
  }
  const int edge = c == 0 ? s : 3 - s - (c - 1);
  const Owner o = owner_of(g_, parent, edge);
  n.owner = o.face;
  n.owner_edge = o.edge;
  const EdgeStencil st =
      edge_stencil_with(o.face, o.edge, [&](TriangleId t, int e) { return g_.across(t, e); });
  std::array<Vec3, 8> site{};
  for (int k = 0; k < 8; ++k) {
    if (st.site[k].valid()) site[k] = position(st.site[k]);
  }
  n.prediction = site_prediction(kind_, st, site);
  for (int k = 0; k < n.prediction.count; ++k) {
    Node d;
    d.at = st.site[n.prediction.raw[k]];
    d.position = site[n.prediction.raw[k]];
    candidates_.push_back(d);
  }
}

// Appends each distinct candidate vertex (by its position's bits, which are the dense forest's)
// to nodes_ once and points every candidate's deps_ entry at it, through an open-addressing table.
void IdSynthesis::merge(uint32_t base) {
  constexpr uint64_t kEmpty = UINT64_MAX;
  int bits = 6;
  while ((size_t{1} << bits) < 2 * candidates_.size()) ++bits;
  const uint64_t mask = (uint64_t{1} << bits) - 1;
  table_.assign(size_t{1} << bits, kEmpty);  // entry in nodes_
  for (size_t k = 0; k < candidates_.size(); ++k) {
    const Vec3& p = candidates_[k].position;
    uint64_t h = position_hash(p) & mask;
    while (table_[h] != kEmpty && !same(nodes_[table_[h]].position, p)) h = (h + 1) & mask;
    if (table_[h] == kEmpty) {
      table_[h] = nodes_.size();
      nodes_.push_back(candidates_[k]);
    }
    deps_[base + k] = static_cast<uint32_t>(table_[h]);
  }
}

// lambda_j -> lambda_{j+1} on S_j (SynthesisI, in place; the unlifted bases keep the old
// vertices' values), then S_{j+1} from it (SynthesisII), with the arithmetic of
// VertexTransform::update and predict, so that both agree to the last bit.
void IdSynthesis::synthesise_level(int j) {
  // At levels >= cut the gammas are zero, and so are their lifting terms.
  if (lifted_ && j < cut_) {
    const Range old = sets_[j];
    for (size_t i = old.begin; i < old.end; ++i) lambda_[i] = lifted(nodes_[i], lambda_[i]);
  }
  const Range next = sets_[j + 1];
  for (size_t i = next.begin; i < next.end; ++i) {
    const Node& n = nodes_[i];
    const uint32_t* d = deps_.data() + n.deps;
    if (n.old) {
      lambda_[i] = lambda_[d[0]];
      continue;
    }
    std::array<double, 8> v{};
    for (int k = 0; k < n.prediction.count; ++k) v[k] = lambda_[d[k]];
    double out = j + 1 <= cut_ ? gammas_.gamma(n.owner, n.owner_edge) : 0.0;
    out += predicted_value(n.prediction, v);
    lambda_[i] = out;
  }
}

// SynthesisI at a vertex u of level j (section 3.5), from lambda = lambda_{j,u}:
//   lambda_{j+1,u} = lambda_{j,u} - sum_m s_{j,u,m} gamma_{j,m},
//   s_{j,u,m} = I_{j+1,m} / (2 I_{j,u}),
// over the vertices m new at level j+1 on u's edges, with the local rule's integrals (every one a
// ring of ids, present in the store or not). The terms are taken in the order of the dense forest's
// midpoint numbers (their owners' indices, then the owners' edges: GeodesicForest::subdivide), the
// order VertexTransform::update meets them in.
double IdSynthesis::lifted(const Node& n, double lambda) const {
  const CornerRing ring = corner_ring(g_, n.at);
  std::array<Owner, 2 * kMaxRing> edge;
  int count = 0;
  for (int k = 0; k < ring.count; ++k) {
    const Corner& c = ring.corner[k];
    for (int e : {(c.slot + 1) % 3, (c.slot + 2) % 3}) {  // the two edges of c.face at u
      const Owner o = owner_of(g_, c.face, e);
      bool seen = false;
      for (int i = 0; i < count && !seen; ++i) {
        seen = edge[static_cast<size_t>(i)].face == o.face &&
               edge[static_cast<size_t>(i)].edge == o.edge;
      }
      if (!seen) edge[static_cast<size_t>(count++)] = o;
    }
  }
  std::sort(edge.begin(), edge.begin() + count, [](const Owner& a, const Owner& b) {
    return a.face.index() != b.face.index() ? a.face.index() < b.face.index() : a.edge < b.edge;
  });
  const double twice_iu = 2 * integrals_.at(g_, n.at, n.position);
  for (int k = 0; k < count; ++k) {
    const Corner m{edge[k].face.child(0), edge[k].edge};  // the central child's corner e
    const double s =
        integrals_.at(g_, m, g_.corners(m.face)[static_cast<size_t>(m.slot)]) / twice_iu;
    lambda -= s * gammas_.gamma(edge[k].face, edge[k].edge);
  }
  return lambda;
}

// p scaled to unit length; nullopt when it has no direction (as point_location.cpp).
std::optional<Vec3> direction(const Vec3& p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return std::nullopt;
  const double m = std::fmax(std::fabs(p.x), std::fmax(std::fabs(p.y), std::fabs(p.z)));
  if (m == 0) return std::nullopt;
  return normalized({p.x / m, p.y / m, p.z / m});
}

}  // namespace

bool StoreSynthesis::supports(Basis basis, LiftingIntegrals lifting) {
  return is_vertex_basis(basis) && (!is_lifted(basis) || lifting == LiftingIntegrals::kLocal);
}

StoreSynthesis::StoreSynthesis(const ForestStore& store, size_t cache_slots)
    : store_(&store), gammas_(store, cache_slots) {
  const ForestHeader& h = store.header();
  if (!supports(h.basis, h.lifting)) {
    throw std::invalid_argument(
        "store synthesis serves the vertex bases, lifted ones with the local rule, not " +
        std::string(basis_name(h.basis)) + " with the " +
        std::string(lifting_integrals_name(h.lifting)) + " rule");
  }
}

// The answer at the unit vector q, located as point_synthesis.cpp locates it.
std::optional<double> StoreSynthesis::value_at_unit(const Vec3& q, int cut_level) const {
  const int L = store_->header().level;
  const auto id = locate(base_shape(store_->header().shape), q, L);
  if (!id) return std::nullopt;
  return IdSynthesis(*store_, gammas_, cut_level).run(*id, q);
}

void StoreSynthesis::check_cut(int cut_level) const {
  const int L = store_->header().level;
  if (cut_level < 0 || cut_level > L) {
    throw std::invalid_argument("cut level " + std::to_string(cut_level) +
                                " outside the forest's 0.." + std::to_string(L));
  }
}

std::optional<double> StoreSynthesis::value_at(LatLon p, int cut_level) const {
  check_cut(cut_level);
  return value_at_unit(to_unit_vector(p), cut_level);
}

std::optional<double> StoreSynthesis::value_at(const Vec3& p, int cut_level) const {
  check_cut(cut_level);
  const auto q = direction(p);
  if (!q) return std::nullopt;
  return value_at_unit(*q, cut_level);
}

}  // namespace spherelet
