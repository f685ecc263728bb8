#include "spherelet/core/lifting_integrals.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "spherelet/core/hashing.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/parallel.h"
#include "spherelet/core/prediction.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/subdivision.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {

// --- The rule ------------------------------------------------------------------------------------

namespace {

// The smallest depths that hold every wavelet's integral to 1 % of its mass, measured with
// bench/lifting_integrals_bench.cpp (docs/core.md): a deeper level costs 4x per vertex. Linear's
// hats need none (their one-point rule errs by O(h^2) only); Butterfly's errors around the base
// vertices shrink 4x per level, one level and one Richardson step (1/4) take them below 0.1 %;
// Quadratic's bands near the coordinate planes need three and two steps (1/4, 1/8: errors of
// order h^2 and h^3). The floor keeps every level's depth at least 6 - level.
constexpr RefinedRule kLinearRule{.depth = 0, .floor = 6, .extrapolations = 1, .ratio = {0.0625}};
constexpr RefinedRule kButterflyRule{.depth = 1, .floor = 6, .extrapolations = 1, .ratio = {0.25}};
constexpr RefinedRule kQuadraticRule{
    .depth = 3, .floor = 6, .extrapolations = 2, .ratio = {0.25, 0.125}};

}  // namespace

const RefinedRule& refined_rule(Predictor kind) {
  switch (kind) {
    case Predictor::kLinear:
      return kLinearRule;
    case Predictor::kButterfly:
      return kButterflyRule;
    case Predictor::kQuadratic:
      return kQuadraticRule;
    case Predictor::kLazy:
      break;
  }
  throw std::invalid_argument("the Lazy wavelet is not lifted");
}

int refined_start(const RefinedRule& rule, int level) {
  return std::max(level + rule.depth, rule.floor);
}

double refined_estimate(const RefinedRule& rule, int level, int start,
                        const std::array<double, 3>& fold) {
  const int steps = std::min(rule.extrapolations, start - level);
  if (steps <= 0) return fold[0];
  const double a = rule.ratio[0];
  const double r0 = (fold[0] - a * fold[1]) / (1 - a);
  if (steps == 1) return r0;
  const double r1 = (fold[1] - a * fold[2]) / (1 - a);
  const double b = rule.ratio[1];
  return (r0 - b * r1) / (1 - b);
}

double indexed_one_point(IdGeometryCache& geometry, Corner v) {
  const CornerRing r = corner_ring(geometry, v);
  std::array<std::pair<uint64_t, double>, kMaxRing> face;
  for (int k = 0; k < r.count; ++k) {
    const Corners c = geometry.corners(r.corner[k].face);
    face[static_cast<size_t>(k)] = {r.corner[k].face.raw(),  // at one level: index order
                                    spherical_triangle_area(c[0], c[1], c[2])};
  }
  std::sort(face.begin(), face.begin() + r.count,
            [](const auto& a, const auto& b) { return a.first < b.first; });
  double sum = 0;
  for (int k = 0; k < r.count; ++k) sum += face[static_cast<size_t>(k)].second / 3;
  return sum;
}

// --- The dense engine ----------------------------------------------------------------------------

namespace {

Basis unlifted(Predictor kind) {
  switch (kind) {
    case Predictor::kLinear:
      return Basis::kLinear;
    case Predictor::kQuadratic:
      return Basis::kQuadratic;
    case Predictor::kButterfly:
      return Basis::kButterfly;
    case Predictor::kLazy:
      break;
  }
  return Basis::kLazy;
}

// J_start(j, .) in acc[0, first_vertex) from J_start(j + 1, .) in acc: the scatter meets every
// term of a vertex's bracket in the rule's order; `terms` is scratch.
void coarsen(std::span<double> acc, const PredictionStencil& p, FlatVector<double>& terms) {
  terms.assign(p.first_vertex, 0.0);
  for (size_t i = 0; i < p.count; ++i) {
    const double im = acc[p.first_vertex + i];
    for (int k = 0; k < p.sites; ++k) terms[p.site[k][i]] += p.weight_of(k, i) * im;
  }
  for (size_t v = 0; v < p.first_vertex; ++v) acc[v] = terms[v] + acc[v];
}

// A_s on the levels of one run, kept while a level at or above the current one may read them.
class AreaCache {
 public:
  explicit AreaCache(const GeodesicForest& f) : f_(f) {}
  const FlatVector<double>& at(int level) {
    auto it = kept_.find(level);
    if (it == kept_.end()) it = kept_.emplace(level, vertex_areas(f_, level)).first;
    return it->second;
  }
  void drop_below(int level) { kept_.erase(kept_.begin(), kept_.lower_bound(level)); }

 private:
  const GeodesicForest& f_;
  std::map<int, FlatVector<double>> kept_;
};

// J_start(level, .) on a forest of level >= start.
FlatVector<double> fold_dense(const GeodesicForest& f, std::span<const PredictionStencil> p,
                              AreaCache& areas, int start, int level) {
  const FlatVector<double>& a = areas.at(start);
  FlatVector<double> acc(a.begin(), a.end()), terms;
  for (int j = start - 1; j >= level; --j) coarsen(acc, p[j], terms);
  acc.resize(f.vertex_count(level));
  return acc;
}

// What the virtual level needs of a level-L face: its neighbours and its children's areas.
struct FaceData {
  std::array<FaceEdge, 3> across;
  std::array<double, 4> area;  // of children 0..3
};

FaceData face_data(const GeodesicForest& f, size_t face) {
  const int L = f.level();
  const auto pos = f.positions();
  const Triangle& t = f.faces(L)[face];
  const Corners a = {pos[t[0]], pos[t[1]], pos[t[2]]}, m = midpoints(a);
  FaceData d;
  for (int e = 0; e < 3; ++e) d.across[e] = f.across(L, static_cast<uint32_t>(face), e);
  for (int c = 0; c < 4; ++c) {
    const Corners k = child_of(a, m, c);
    d.area[c] = spherical_triangle_area(k[0], k[1], k[2]);
  }
  return d;
}

// The vertex new at level L+1 on edge e of a level-L face, as the rule reads it: A_{L+1} and its
// prediction, sites by vertex number.
struct VirtualVertex {
  double area;  // A_{L+1}
  int count;
  std::array<uint32_t, 8> site;  // [0, count) set
  std::array<double, 8> weight;
};

// The children of a face that touch the midpoint of its edge e, in the order of their numbers:
// the central one and the corner children at the edge's other corners.
constexpr std::array<std::array<int, 3>, 3> kChildrenAtMidpoint = {
    {{0, 2, 3}, {0, 1, 3}, {0, 1, 2}}};

// `data(g)` gives face g's FaceData (from the block when it is there).
template <typename Data>
VirtualVertex virtual_vertex(const GeodesicForest& f, Predictor kind, uint32_t face, int e,
                             const FaceData& own, Data data) {
  const auto faces = f.faces(f.level());
  VirtualVertex out;  // NOLINT: every field is set below
  const FaceEdge b = own.across[e];
  double sum = 0;
  for (int c : kChildrenAtMidpoint[e]) sum += own.area[c] / 3;
  // Figure 5's sites (GeodesicForest::record_stencils), then the boundary rules and weights of
  // site_prediction.
  std::array<uint32_t, 8> number;
  unsigned present = 0;
  auto set = [&](int k, uint32_t v) {
    number[k] = v;
    present |= 1u << k;
  };
  auto far_corner = [&](const FaceData& d, int k, int slot) {
    const FaceEdge x = d.across[k];
    if (x.valid()) set(slot, faces[x.face][x.edge]);
  };
  const Triangle& t = faces[face];
  set(0, t[(e + 1) % 3]);
  set(1, t[(e + 2) % 3]);
  set(2, t[e]);
  far_corner(own, (e + 1) % 3, 4);
  far_corner(own, (e + 2) % 3, 5);
  if (b.valid()) {
    const FaceData& other = data(b.face);
    for (int c : kChildrenAtMidpoint[b.edge]) sum += other.area[c] / 3;
    set(3, faces[b.face][b.edge]);
    far_corner(other, (b.edge + 1) % 3, 6);
    far_corner(other, (b.edge + 2) % 3, 7);
  }
  out.area = sum;
  SitePrediction sp;
  if (kind == Predictor::kQuadratic) {  // the only one to read the sites' positions
    const auto pos = f.positions();
    std::array<Vec3, 8> at;
    for (int k = 0; k < 8; ++k) {
      if (present >> k & 1) at[k] = pos[number[k]];
    }
    sp = site_prediction(kind, present, at);
  } else {
    static const std::array<Vec3, 8> kUnread{};
    sp = site_prediction(kind, present, kUnread);
  }
  out.count = sp.count;
  for (int k = 0; k < sp.count; ++k) {
    out.site[k] = number[sp.raw[k]];
    out.weight[k] = sp.weight[k];
  }
  return out;
}

// J_{L+1}(level, .) on a forest of level L: the one virtual level L+1 made from the level-L faces
// (their children's areas and the stencils of their edges' midpoints), then the forest's arrays.
// One sweep over the faces a block at a time (areas and stencils over the cores, the sums in
// order): a face's children are the old vertices' rings in the order of their numbers, and its
// edges' midpoints are the new vertices in theirs.
FlatVector<double> fold_virtual(const GeodesicForest& f, Predictor kind,
                                std::span<const PredictionStencil> p, int level) {
  const int L = f.level();
  const auto faces = f.faces(L);
  FlatVector<double> own(f.vertex_count(L), 0.0), terms(f.vertex_count(L), 0.0);
  constexpr size_t kBlock = size_t{1} << 15;
  std::vector<FaceData> data(std::min(kBlock, faces.size()));
  std::vector<std::array<VirtualVertex, 3>> made(data.size());
  std::vector<uint8_t> owned(data.size());
  for (size_t first = 0; first < faces.size(); first += kBlock) {
    const size_t n = std::min(kBlock, faces.size() - first);
    parallel_for(n, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) data[i] = face_data(f, first + i);
    });
    parallel_for(n, [&](size_t begin, size_t end) {
      FaceData outside;
      const auto in_block = [&](uint64_t g) -> const FaceData& {
        if (g >= first && g < first + n) return data[g - first];
        outside = face_data(f, g);
        return outside;
      };
      for (size_t i = begin; i < end; ++i) {
        const auto face = static_cast<uint32_t>(first + i);
        uint8_t mask = 0;
        for (int e = 0; e < 3; ++e) {
          const FaceEdge b = data[i].across[e];
          if (b.valid() && b.face < face) continue;
          mask |= static_cast<uint8_t>(1u << e);
          made[i][e] = virtual_vertex(f, kind, face, e, data[i], in_block);
        }
        owned[i] = mask;
      }
    });
    for (size_t i = 0; i < n; ++i) {
      const Triangle& t = faces[first + i];
      for (int s = 0; s < 3; ++s) own[t[s]] += data[i].area[s + 1] / 3;  // corner child s+1
      for (int e = 0; e < 3; ++e) {
        if (!(owned[i] >> e & 1)) continue;
        const VirtualVertex& m = made[i][e];
        for (int k = 0; k < m.count; ++k) terms[m.site[k]] += m.weight[k] * m.area;
      }
    }
  }
  for (size_t v = 0; v < own.size(); ++v) own[v] = terms[v] + own[v];
  terms = FlatVector<double>();
  for (int j = L - 1; j >= level; --j) coarsen(own, p[j], terms);
  own.resize(f.vertex_count(level));
  return own;
}

// J_start(level, .) on ids, vertex by vertex: one corner of each vertex of the level.
FlatVector<double> fold_on_ids(const GeodesicForest& f, RefinedIntegrals& ids, int start,
                               int level) {
  const auto faces = f.faces(level);
  const auto pos = f.positions();
  FlatVector<uint64_t> corner(f.vertex_count(level));
  for (size_t k = 0; k < faces.size(); ++k) {
    for (uint64_t s = 0; s < 3; ++s) corner[faces[k][s]] = k << 2 | s;
  }
  FlatVector<double> out(corner.size());
  for (size_t v = 0; v < out.size(); ++v) {
    const Corner c{TriangleId::from_index(level, corner[v] >> 2), static_cast<int>(corner[v] & 3)};
    out[v] = ids.fold(start, c, pos[v]);
  }
  return out;
}

// The rule on forest f for its levels 0..top (top <= f.level()).
void run_dense(const GeodesicForest& f, Predictor kind, std::span<const PredictionStencil> p,
               int top, const std::function<void(int, std::span<const double>)>& visit) {
  const RefinedRule& rule = refined_rule(kind);
  std::unique_ptr<RefinedIntegrals> ids;
  AreaCache areas(f);
  for (int l = 0; l <= top; ++l) {
    areas.drop_below(l);
    const int n = refined_start(rule, l);
    const int steps = std::min(rule.extrapolations, n - l);
    std::array<FlatVector<double>, 3> fold;
    std::array<const double*, 3> at{};
    for (int i = 0; i <= steps; ++i) {
      const int s = n - i;
      if (s == l) {
        at[i] = areas.at(l).data();  // J_l(l, .) = A_l: read in place
        continue;
      }
      if (s <= f.level()) {
        fold[i] = fold_dense(f, p, areas, s, l);
      } else if (s == f.level() + 1) {
        fold[i] = fold_virtual(f, kind, p, l);
      } else {
        if (!ids) ids = std::make_unique<RefinedIntegrals>(f.shape(), kind, 18);
        fold[i] = fold_on_ids(f, *ids, s, l);
      }
      at[i] = fold[i].data();
    }
    FlatVector<double>& out = fold[0];  // in place of J_n, when it is not A_l itself
    if (out.empty()) out.resize(f.vertex_count(l));
    for (size_t v = 0; v < f.vertex_count(l); ++v) {
      std::array<double, 3> j{};
      for (int i = 0; i <= steps; ++i) j[i] = at[i][v];
      out[v] = refined_estimate(rule, l, n, j);
    }
    visit(l, std::span<const double>(out.data(), f.vertex_count(l)));
  }
}

uint64_t vertex_count_at(const BaseShape& s, int level) {
  const uint64_t faces = uint64_t{s.root_count()} << (2 * level);
  return s.closed() ? 2 + faces / 2 : 1 + (faces + (uint64_t{4} << level)) / 2;
}

}  // namespace

void refined_integrals(const GeodesicForest& forest, Predictor kind,
                       std::span<const PredictionStencil> prediction,
                       const std::function<void(int, std::span<const double>)>& visit,
                       uint64_t temporary_vertices) {
  const RefinedRule& rule = refined_rule(kind);
  const int top = forest.level();
  const int deepest = refined_start(rule, top);
  if (deepest > top && deepest <= GeodesicForest::kMaxLevel &&
      vertex_count_at(forest.shape(), deepest) <= temporary_vertices) {
    const GeodesicForest deep(forest.shape_kind(), deepest);
    const VertexTransform t(deep, unlifted(kind), LiftingIntegrals::kFinest,
                            StencilLayout::kShared);
    run_dense(deep, kind, t.predictions(), top, visit);
    return;
  }
  run_dense(forest, kind, prediction, top, visit);
}

// --- The engine on ids ---------------------------------------------------------------------------

namespace {

// I_{l,.} for the levels l <= top: from a dense forest of level top, once per process, shape,
// predictor and top. The rule's own top is floor - depth, the levels whose start is the floor (a
// few ten thousand vertices); a caller may ask for more levels (RefinedIntegrals' table_level).
struct CoarseTable {
  std::vector<FlatVector<double>> level;  // I_{l,v} by the dense vertex number v
  struct Hash {
    size_t operator()(const Vec3& p) const { return position_hash(p); }
  };
  struct Same {
    bool operator()(const Vec3& a, const Vec3& b) const { return same_bits(a, b); }
  };
  std::unordered_map<Vec3, uint32_t, Hash, Same> number;
};

const CoarseTable& coarse_table(ShapeKind shape, Predictor kind, int top) {
  static std::mutex mutex;
  static auto* tables =
      new std::map<std::tuple<ShapeKind, Predictor, int>, std::unique_ptr<CoarseTable>>();
  const std::lock_guard lock(mutex);
  auto& slot = (*tables)[{shape, kind, top}];
  if (slot) return *slot;
  auto table = std::make_unique<CoarseTable>();
  const GeodesicForest forest(shape, top);
  const VertexTransform t(forest, unlifted(kind), LiftingIntegrals::kFinest,
                          StencilLayout::kShared);
  refined_integrals(forest, kind, t.predictions(), [&](int, std::span<const double> values) {
    table->level.emplace_back(values.begin(), values.end());
  });
  const auto pos = forest.positions();
  for (uint32_t v = 0; v < pos.size(); ++v) table->number.emplace(pos[v], v);
  slot = std::move(table);
  return *slot;
}

constexpr int kMaxTerms = 64;

// One term (m, k) of a fold's sum: m the midpoint of `edge` of `owner` (level l), k its slot.
struct Term {
  TriangleId owner;
  int edge = 0;
  double weight = 0;
  Vec3 position;  // m's
};

}  // namespace

struct RefinedIntegrals::Impl {
  Impl(const BaseShape& s, Predictor k, int bits, int table)
      : shape(s),
        kind(k),
        rule(refined_rule(k)),
        geometry(s, bits - 1),
        fold_bits(bits),
        folds(size_t{1} << bits),
        estimates(size_t{1} << (bits - 2)),
        reverses(size_t{1} << (bits - 8)),
        predictions(size_t{1} << (bits - 3)),
        table_top(std::max(table, rule.floor - rule.depth)) {}

  struct FoldEntry {
    Vec3 p;
    int16_t start = -1, level = -1;
    double value = 0;
  };
  struct ReverseEntry {
    Vec3 p;
    int level = -1;
    int count = 0;
    std::array<Term, kMaxTerms> term;
  };
  struct PredictionEntry {
    uint64_t key = UINT64_MAX;
    int count = 0;
    Vec3 midpoint;  // the vertex predicted: edge_midpoint(v1, v2), its ids' bits
    std::array<Vec3, 8> site;
    std::array<double, 8> weight;
  };

  const BaseShape& shape;
  Predictor kind;
  const RefinedRule& rule;
  IdGeometryCache geometry;
  int fold_bits;
  std::vector<FoldEntry> folds;      // J_start(level, v)
  std::vector<FoldEntry> estimates;  // I_{level, v} (start unused)
  std::vector<ReverseEntry> reverses;
  std::vector<PredictionEntry> predictions;
  int table_top;  // levels <= table_top: from the process's dense table of them
  const CoarseTable* coarse = nullptr;

  static uint64_t key_of(const Vec3& p, int start, int level) {
    return position_hash(p) ^
           mix64(static_cast<uint64_t>(start) << 8 | static_cast<uint64_t>(level));
  }
  int bits_of(size_t slots) const { return std::countr_zero(slots); }

  auto across() {
    return [this](TriangleId t, int e) { return geometry.across(t, e); };
  }

  const PredictionEntry& prediction(const IdEdge& owner) {
    const uint64_t key = owner.id.raw() | static_cast<uint64_t>(owner.edge);
    PredictionEntry& p = predictions[fibonacci_slot(key, bits_of(predictions.size()))];
    if (p.key == key) return p;
    const EdgeStencil s = edge_stencil_with(owner.id, owner.edge, across());
    std::array<Vec3, 8> pos{};
    for (int k = 0; k < 8; ++k) {
      if (s.site[k].valid()) pos[k] = geometry.corners(s.site[k].face)[s.site[k].slot];
    }
    const SitePrediction sp = site_prediction(kind, s, pos);
    p.key = key;
    p.count = sp.count;
    p.midpoint = edge_midpoint(pos[0], pos[1]);
    for (int k = 0; k < sp.count; ++k) {
      p.site[k] = pos[sp.raw[k]];
      p.weight[k] = sp.weight[k];
    }
    return p;
  }

  // Every term (m, k) whose site is v, in the rule's order. Such an m lies on an edge of a face
  // around v (v an end of the edge or a face's opposite corner) or, for Butterfly and Quadratic,
  // on an edge of the face X across a face N around v from v (v then the far corner of X across
  // that edge: Figure 5's e1..e4, which the hemisphere's boundary rules substitute among
  // themselves, v1, v2 and f1).
  const ReverseEntry& reverse(Corner v, const Vec3& p) {
    const int level = v.face.level();
    ReverseEntry& r = reverses[fibonacci_slot(key_of(p, 0, level), bits_of(reverses.size()))];
    if (r.level == level && same_bits(r.p, p)) return r;
    const CornerRing ring = corner_ring(geometry, v);
    std::array<IdEdge, 5 * kMaxRing> edge;
    int ne = 0;
    for (int k = 0; k < ring.count; ++k) {
      const Corner& c = ring.corner[k];
      for (int e = 0; e < 3; ++e) {
        if (kind == Predictor::kLinear && e == c.slot) continue;  // Linear reads the ends only
        edge[ne++] = edge_owner_with(c.face, e, across());
      }
      if (kind == Predictor::kLinear) continue;
      if (const auto x = geometry.across(c.face, c.slot)) {
        for (int e : {(x->edge + 1) % 3, (x->edge + 2) % 3}) {
          edge[ne++] = edge_owner_with(x->id, e, across());
        }
      }
    }
    std::sort(edge.begin(), edge.begin() + ne, [](const IdEdge& a, const IdEdge& b) {
      return a.id.raw() != b.id.raw() ? a.id.raw() < b.id.raw() : a.edge < b.edge;
    });
    r.p = p;
    r.level = level;
    r.count = 0;
    for (int i = 0; i < ne; ++i) {
      if (i > 0 && edge[i].id == edge[i - 1].id && edge[i].edge == edge[i - 1].edge) continue;
      const PredictionEntry& pr = prediction(edge[i]);
      for (int k = 0; k < pr.count; ++k) {
        if (!same_bits(pr.site[k], p)) continue;
        if (r.count == kMaxTerms) throw std::logic_error("a vertex in too many stencils");
        r.term[r.count++] = {edge[i].id, edge[i].edge, pr.weight[k], pr.midpoint};
      }
    }
    // In the order of the owners' numbers (at one level, their ids' order), edges, slots: the
    // edges were sorted so, and slots come in order.
    return r;
  }

  double fold(int start, Corner v, const Vec3& p) {
    const int level = v.face.level();
    FoldEntry& slot = folds[fibonacci_slot(key_of(p, start, level), fold_bits)];
    if (slot.start == start && slot.level == level && same_bits(slot.p, p)) return slot.value;
    double value;
    if (level == start) {
      value = indexed_one_point(geometry, v);
    } else {
      // A copy: the recursion below may reuse the entry's slot.
      const ReverseEntry& r = reverse(v, p);
      const int count = r.count;
      std::array<Term, kMaxTerms> terms;
      std::copy_n(r.term.begin(), count, terms.begin());
      double sum = 0;
      for (int i = 0; i < count; ++i) {
        const Term& t = terms[static_cast<size_t>(i)];
        const Corner m{t.owner.child(0), t.edge};  // the central child's corner e
        sum += t.weight * fold(start, m, t.position);
      }
      value = sum + fold(start, {v.face.child(v.slot + 1), v.slot}, p);  // child c+1 keeps c
    }
    FoldEntry& again = folds[fibonacci_slot(key_of(p, start, level), fold_bits)];
    again = {p, static_cast<int16_t>(start), static_cast<int16_t>(level), value};
    return value;
  }

  double at(Corner v, const Vec3& p) {
    const int level = v.face.level();
    if (level <= table_top) {
      if (!coarse) coarse = &coarse_table(shape.kind, kind, table_top);
      const auto it = coarse->number.find(p);
      assert(it != coarse->number.end());
      return coarse->level[static_cast<size_t>(level)][it->second];
    }
    FoldEntry& slot = estimates[fibonacci_slot(key_of(p, 0, level), bits_of(estimates.size()))];
    if (slot.level == level && same_bits(slot.p, p)) return slot.value;
    const int n = refined_start(rule, level);
    const int steps = std::min(rule.extrapolations, n - level);
    std::array<double, 3> j{};
    for (int i = 0; i <= steps; ++i) j[i] = fold(n - i, v, p);
    const double value = refined_estimate(rule, level, n, j);
    FoldEntry& again = estimates[fibonacci_slot(key_of(p, 0, level), bits_of(estimates.size()))];
    again = {p, 0, static_cast<int16_t>(level), value};
    return value;
  }
};

RefinedIntegrals::RefinedIntegrals(const BaseShape& shape, Predictor kind, int log2_slots,
                                   int table_level)
    : impl_(std::make_unique<Impl>(shape, kind, std::max(log2_slots, 8), table_level)) {}

int RefinedIntegrals::table_level() const {
  return impl_->table_top;
}

RefinedIntegrals::~RefinedIntegrals() = default;

void make_refined_table(ShapeKind shape, Predictor kind, int table_level) {
  const RefinedRule& rule = refined_rule(kind);
  coarse_table(shape, kind, std::max(table_level, rule.floor - rule.depth));
}

double RefinedIntegrals::at(Corner v) {
  return impl_->at(v, impl_->geometry.corners(v.face)[static_cast<size_t>(v.slot)]);
}

double RefinedIntegrals::at(Corner v, const Vec3& position) {
  return impl_->at(v, position);
}

double RefinedIntegrals::fold(int start, Corner v, const Vec3& position) {
  return impl_->fold(start, v, position);
}

IdGeometryCache& RefinedIntegrals::geometry() {
  return impl_->geometry;
}

size_t RefinedIntegrals::memory_bytes() const {
  const Impl& i = *impl_;
  return i.geometry.memory_bytes() + i.folds.capacity() * sizeof(Impl::FoldEntry) +
         i.estimates.capacity() * sizeof(Impl::FoldEntry) +
         i.reverses.capacity() * sizeof(Impl::ReverseEntry) +
         i.predictions.capacity() * sizeof(Impl::PredictionEntry);
}

}  // namespace spherelet
