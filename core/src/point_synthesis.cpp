#include "spherelet/core/point_synthesis.h"

#include <algorithm>
#include <cassert>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "spherelet/core/face_transform.h"
#include "spherelet/core/hashing.h"
#include "spherelet/core/id_geometry.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/lifting_integrals.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {

std::array<double, 3> CoefficientSource::face_gammas(TriangleId) const {
  return {0, 0, 0};
}

std::optional<std::array<double, 2>> CoefficientSource::lifting_weights(TriangleId, int) const {
  return std::nullopt;
}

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
    Entry& e = slot_[fibonacci_slot(position_hash(p) ^ static_cast<uint64_t>(level), kBits)];
    if (e.level != level || !same_bits(e.p, p)) e = {p, level, local_integral(g, v)};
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

// I_{j,v} by the refined local rule (lifting_integrals.h), one engine per thread, shape and
// predictor, made on first use; it memoises in caches of fixed size (5.3 MB), and reads the
// levels up to `table` from the process's dense table of them.
RefinedIntegrals& refined_integrals(const BaseShape& shape, Predictor kind, int table) {
  thread_local std::array<std::array<std::unique_ptr<RefinedIntegrals>, 4>, 4> engine;
  auto& e = engine[static_cast<size_t>(shape.kind)][static_cast<size_t>(kind)];
  if (!e || e->table_level() != std::max(table, e->table_level())) {
    e = std::make_unique<RefinedIntegrals>(shape, kind, 15, table);
  }
  return *e;
}

// The levels whose refined integrals a walk on a forest of `level` reads from the process's
// dense table (lifting_integrals.h): down to level - 2, at most 8 (about a second to make, once).
// Where that is no finer than the rule's own floor - depth (5 for Butterfly: forests of level 7
// and below, as the tests' are), the walk reads the rule's own table only.
int table_level(int level) {
  return std::min(level - 2, 8);
}

// The sets of one query, level by level: entries [begin, end) of a flat array.
struct Range {
  size_t begin = 0, end = 0;
};

// A vertex of level j as a corner of a level-j triangle id, with what its lambda_j is made of:
// an old vertex copies its lambda_{j-1} (deps[0]); a new one adds its gamma (owned by `owner`)
// to the prediction from its sites (deps[0..prediction.count)).
struct Node {
  Corner at;
  Vec3 position;
  bool old = false;
  uint32_t deps = 0;  // into VertexWalk::deps_
  IdEdge owner;
  SitePrediction prediction;
};

// The memoised local synthesis of one query (section 3.2, SynthesisI/II). sets_[j] holds S_j, the
// vertices of level j whose lambda_j the answer needs (at the top level the triangle's three
// corners, in its slot order); lambda_[i] is the value of nodes_[i] at its level. Each vertex of
// S_{j+1} lists the entries of S_j it is computed from in deps_: itself when it is old, its
// prediction sites when it is new.
class VertexWalk {
 public:
  VertexWalk(const BaseShape& shape, Basis basis, LiftingIntegrals lifting, int forest_level,
             const CoefficientSource& c, int cut, PointSynthesisCount* count)
      : shape_(shape),
        kind_(predictor(basis)),
        lifted_(is_lifted(basis)),
        lifting_(lifting),
        c_(c),
        g_(geometry(shape)),
        integrals_(integrals(shape)),
        cut_(cut),
        integral_table_(table_level(forest_level)),
        count_(count) {}

  // lambda_{top.level()} at the corners of `top`.
  std::array<double, 3> run(TriangleId top);
  // The same for each of `tops`, all of one level, in one walk: the sets S_j of neighbouring
  // triangles overlap (their corners, their stencils' sites), and each vertex is computed once.
  std::vector<std::array<double, 3>> run(std::span<const TriangleId> tops);
  const std::array<Vec3, 3>& corners() const { return corners_; }

 private:
  void collect(int j);
  void add_dependencies(Node& n);
  void merge(uint32_t base);
  void synthesise_level(int j);
  double lifted(const Node& n, double lambda);
  double integral(Corner v, const Vec3& position);
  double gamma(const IdEdge& owner);

  const BaseShape& shape_;
  Predictor kind_;
  bool lifted_;
  LiftingIntegrals lifting_;
  const CoefficientSource& c_;
  IdGeometryCache& g_;
  IntegralCache& integrals_;
  int cut_;
  int integral_table_;  // the refined rule's integrals up to this level come from its dense table
  PointSynthesisCount* count_;
  std::array<Vec3, 3> corners_;
  std::vector<Node> nodes_;
  std::vector<Range> sets_;
  std::vector<Node> candidates_;  // one level's dependencies, in deps_ order
  std::vector<uint32_t> deps_;
  std::vector<double> lambda_;
  std::vector<uint64_t> table_;
};

std::array<double, 3> VertexWalk::run(TriangleId top_face) {
  corners_ = g_.corners(top_face);
  return run(std::span<const TriangleId>(&top_face, 1))[0];
}

std::vector<std::array<double, 3>> VertexWalk::run(std::span<const TriangleId> tops) {
  const int top = tops.front().level();
  sets_.assign(size_t(top) + 1, Range{});
  nodes_.clear();
  deps_.clear();
  nodes_.reserve(32 * size_t(top + 1) + 3 * tops.size());
  deps_.reserve(128 * size_t(top + 1) + 3 * tops.size());
  // S_top: the tops' corners, each vertex once (merge), their slots in deps_[0, 3 * tops).
  candidates_.clear();
  for (TriangleId f : tops) {
    assert(f.level() == top);
    const std::array<Vec3, 3> c = g_.corners(f);
    for (int s = 0; s < 3; ++s) {
      Node n;
      n.at = {f, s};
      n.position = c[static_cast<size_t>(s)];
      candidates_.push_back(n);
    }
  }
  deps_.resize(candidates_.size());
  merge(0);
  const std::vector<uint32_t> slot(deps_.begin(), deps_.end());
  sets_[top] = {0, nodes_.size()};
  for (int j = top - 1; j >= 0; --j) collect(j);

  lambda_.assign(nodes_.size(), 0.0);
  for (size_t i = sets_[0].begin; i < sets_[0].end; ++i) {
    const Corner& c = nodes_[i].at;
    lambda_[i] = c_.base_lambda(shape_.faces[c.face.root_index()][static_cast<size_t>(c.slot)]);
  }
  if (count_ != nullptr) {
    count_->lambdas += nodes_.size();
    count_->coefficients += sets_[0].end - sets_[0].begin;
  }
  for (int j = 0; j < top; ++j) synthesise_level(j);
  std::vector<std::array<double, 3>> out(tops.size());
  for (size_t k = 0; k < tops.size(); ++k) {
    for (size_t s = 0; s < 3; ++s) out[k][s] = lambda_[slot[3 * k + s]];
  }
  return out;
}

// S_{j+1} -> S_j: an old vertex needs its own lambda_j, a new one the sites of its stencil.
void VertexWalk::collect(int j) {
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
void VertexWalk::add_dependencies(Node& n) {
  const TriangleId f = n.at.face;
  const TriangleId parent = f.parent();
  const int c = f.child_position(f.level());
  const int s = n.at.slot;
  if (c != 0 && s == c - 1) {
    n.old = true;
    Node d;
    d.at = {parent, s};
    d.position = n.position;
    candidates_.push_back(d);
    return;
  }
  const auto across = [&](TriangleId t, int e) { return g_.across(t, e); };
  n.owner = edge_owner_with(parent, c == 0 ? s : 3 - s - (c - 1), across);
  const EdgeStencil st = edge_stencil_with(n.owner.id, n.owner.edge, across);
  std::array<Vec3, 8> site{};
  for (int k = 0; k < 8; ++k) {
    if (st.site[k].valid()) site[k] = g_.corners(st.site[k].face)[st.site[k].slot];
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
// to nodes_ once and points every candidate's deps_ entry at it, through an open-addressing table
// (the sets hold a few dozen vertices, so this is cheaper than sorting).
void VertexWalk::merge(uint32_t base) {
  constexpr uint64_t kEmpty = UINT64_MAX;
  int bits = 6;
  while ((size_t{1} << bits) < 2 * candidates_.size()) ++bits;
  const uint64_t mask = (uint64_t{1} << bits) - 1;
  table_.assign(size_t{1} << bits, kEmpty);  // entry in nodes_
  for (size_t k = 0; k < candidates_.size(); ++k) {
    const Vec3& p = candidates_[k].position;
    uint64_t h = position_hash(p) & mask;
    while (table_[h] != kEmpty && !same_bits(nodes_[table_[h]].position, p)) h = (h + 1) & mask;
    if (table_[h] == kEmpty) {
      table_[h] = nodes_.size();
      nodes_.push_back(candidates_[k]);
    }
    deps_[base + k] = static_cast<uint32_t>(table_[h]);
  }
}

// lambda_j -> lambda_{j+1} on S_j (SynthesisI, in place; the unlifted bases keep the old
// vertices' values), then S_{j+1} from it (SynthesisII), with the arithmetic of
// VertexTransform::update and predict (prediction.h), so that both agree to rounding.
void VertexWalk::synthesise_level(int j) {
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
    const double g = j + 1 <= cut_ ? gamma(n.owner) : 0.0;
    lambda_[i] = g + predicted_value(n.prediction, v);
  }
}

// SynthesisI at a vertex u of level j (section 3.5), from lambda = lambda_{j,u}:
//   lambda_{j+1,u} = lambda_{j,u} - sum_m s_{j,u,m} gamma_{j,m},
// over the vertices m new at level j+1 on u's edges, with the source's weights or, by the local
// rule, s_{j,u,m} = I_{j+1,m} / (2 I_{j,u}) (every integral a ring of ids, present in the source
// or not). The terms are taken in the order of the dense forest's midpoint numbers (their owners'
// indices, then the owners' edges: GeodesicForest::subdivide), the order VertexTransform::update
// meets them in.
double VertexWalk::lifted(const Node& n, double lambda) {
  const CornerRing ring = corner_ring(g_, n.at);
  std::array<IdEdge, 2 * kMaxRing> edge;
  int count = 0;
  for (int k = 0; k < ring.count; ++k) {
    const Corner& c = ring.corner[k];
    for (int e : {(c.slot + 1) % 3, (c.slot + 2) % 3}) {  // the two edges of c.face at u
      const IdEdge o =
          edge_owner_with(c.face, e, [&](TriangleId t, int x) { return g_.across(t, x); });
      bool seen = false;
      for (int i = 0; i < count && !seen; ++i) {
        seen =
            edge[static_cast<size_t>(i)].id == o.id && edge[static_cast<size_t>(i)].edge == o.edge;
      }
      if (!seen) edge[static_cast<size_t>(count++)] = o;
    }
  }
  std::sort(edge.begin(), edge.begin() + count, [](const IdEdge& a, const IdEdge& b) {
    return a.id.index() != b.id.index() ? a.id.index() < b.id.index() : a.edge < b.edge;
  });
  double twice_iu = 0;  // 2 I_{j,u}, by the local rule, when a weight needs it
  for (int k = 0; k < count; ++k) {
    double s;
    if (const auto w = c_.lifting_weights(edge[k].id, edge[k].edge)) {
      const Vec3 v1 = g_.corners(edge[k].id)[static_cast<size_t>((edge[k].edge + 1) % 3)];
      s = same_bits(v1, n.position) ? (*w)[0] : (*w)[1];
    } else if (lifting_ == LiftingIntegrals::kFinest) {
      throw std::logic_error(
          "point synthesis with the paper's lifting rule needs the source's lifting weights");
    } else {
      if (twice_iu == 0) twice_iu = 2 * integral(n.at, n.position);
      const Corner m{edge[k].id.child(0), edge[k].edge};  // the central child's corner e
      s = integral(m, g_.corners(m.face)[static_cast<size_t>(m.slot)]) / twice_iu;
    }
    lambda -= s * gamma(edge[k]);
  }
  return lambda;
}

// I_{j,v} by the source-free rule the walk was made with: kLocal's one-point rule or
// kLocalRefined's (basis.h).
double VertexWalk::integral(Corner v, const Vec3& position) {
  if (lifting_ == LiftingIntegrals::kLocalRefined) {
    return refined_integrals(shape_, kind_, integral_table_).at(v, position);
  }
  return integrals_.at(g_, v, position);
}

double VertexWalk::gamma(const IdEdge& owner) {
  if (count_ != nullptr) ++count_->coefficients;
  return c_.vertex_gamma(owner.id, owner.edge);
}

// The same for a face basis, on the dense forest: S_j holds the level-j faces the answer needs,
// sorted.
class FaceWalk {
 public:
  FaceWalk(const FaceTransform& t, const CoefficientSource& c, int cut, PointSynthesisCount* count)
      : t_(t), forest_(t.forest()), c_(c), cut_(cut), count_(count) {}

  double run(uint32_t face);

 private:
  void collect(int j);
  double child_lambda(int j, uint32_t child);
  double lambda_of(int j, uint32_t face) const;

  const FaceTransform& t_;
  const GeodesicForest& forest_;
  const CoefficientSource& c_;
  int cut_;
  PointSynthesisCount* count_;
  std::vector<uint32_t> faces_;
  std::vector<double> lambda_;
  std::vector<Range> sets_;
};

double FaceWalk::run(uint32_t face) {
  const int top = forest_.level();
  sets_.resize(top + 1);
  faces_.reserve(16 * size_t(top + 1));
  faces_.push_back(face);
  sets_[top] = {0, 1};
  for (int j = top - 1; j >= 0; --j) collect(j);
  lambda_.assign(faces_.size(), 0.0);
  for (size_t i = sets_[0].begin; i < sets_[0].end; ++i) lambda_[i] = c_.base_lambda(faces_[i]);
  if (count_ != nullptr) {
    count_->lambdas += faces_.size();
    count_->coefficients += sets_[0].end - sets_[0].begin;
  }
  for (int j = 0; j < top; ++j) {
    const Range next = sets_[j + 1];
    for (size_t i = next.begin; i < next.end; ++i) lambda_[i] = child_lambda(j, faces_[i]);
  }
  return lambda_[0];
}

// S_{j+1} -> S_j: a face needs its parent and, for lifted Bio-Haar, the parent's aunts.
void FaceWalk::collect(int j) {
  const size_t begin = faces_.size();
  const Range next = sets_[j + 1];
  const bool lifted = is_lifted(t_.basis());
  for (size_t i = next.begin; i < next.end; ++i) {
    const uint32_t parent = faces_[i] >> 2;
    faces_.push_back(parent);
    if (!lifted) continue;
    const auto sites = t_.lifting_sites(j, parent);
    faces_.insert(faces_.end(), sites.begin() + 1, sites.end());
  }
  std::sort(faces_.begin() + static_cast<std::ptrdiff_t>(begin), faces_.end());
  faces_.erase(std::unique(faces_.begin() + static_cast<std::ptrdiff_t>(begin), faces_.end()),
               faces_.end());
  sets_[j] = {begin, faces_.size()};
}

// lambda_{j+1} of one child from its parent's lambda_j and gammas (section 3.6), with the same
// arithmetic as FaceTransform::synthesise_level. The transform's child areas are sums of the
// finest level's; here they are the children's own spherical areas, equal up to round-off.
double FaceWalk::child_lambda(int j, uint32_t child) {
  const uint32_t parent = child >> 2;
  const double l = lambda_of(j, parent);
  std::array<double, 3> g{};
  if (j < cut_) {
    g = c_.face_gammas(TriangleId::from_index(j, parent));
    if (count_ != nullptr) count_->coefficients += 3;
  }
  if (is_lifted(t_.basis())) {
    // SynthesisI: gamma_{j,m} += sum_k s~_{j,k,m} (lambda_k - lambda_*) over the aunts k.
    const auto sites = t_.lifting_sites(j, parent);
    const auto s = t_.lifting_weights(j, parent);
    const double d1 = lambda_of(j, sites[1]) - l, d2 = lambda_of(j, sites[2]) - l,
                 d3 = lambda_of(j, sites[3]) - l;
    g[0] += s[0] * d1 + s[1] * d2 + s[2] * d3;
    g[1] += s[3] * d1 + s[4] * d2 + s[5] * d3;
    g[2] += s[6] * d1 + s[7] * d2 + s[8] * d3;
  }
  const uint32_t c = child & 3;
  if (c != 0) return l + 2 * g[c - 1];
  const double c1 = l + 2 * g[0], c2 = l + 2 * g[1], c3 = l + 2 * g[2];
  const auto pos = forest_.positions();
  std::array<double, 4> w{};
  for (uint32_t k = 0; k < 4; ++k) {
    const Triangle& t = forest_.faces(j + 1)[4 * size_t{parent} + k];
    w[k] = spherical_triangle_area(pos[t[0]], pos[t[1]], pos[t[2]]);
  }
  // The parent's average fixes the central child: a lambda_* = sum_i a_i lambda_i.
  return ((w[0] + w[1] + w[2] + w[3]) * l - (w[1] * c1 + w[2] * c2 + w[3] * c3)) / w[0];
}

double FaceWalk::lambda_of(int j, uint32_t face) const {
  const Range r = sets_[j];
  const auto* begin = faces_.data() + r.begin;
  const auto* end = faces_.data() + r.end;
  const auto* at = std::lower_bound(begin, end, face);
  assert(at != end && *at == face);
  return lambda_[static_cast<size_t>(at - faces_.data())];
}

void check_cut_of(int cut_level, int level) {
  if (cut_level < 0 || cut_level > level) {
    throw std::invalid_argument("cut level " + std::to_string(cut_level) +
                                " outside the forest's 0.." + std::to_string(level));
  }
}

}  // namespace

// --- PointSynthesis ----------------------------------------------------------------------------

PointSynthesis::PointSynthesis(ShapeKind shape, Basis basis, LiftingIntegrals lifting, int level)
    : shape_(&base_shape(shape)), basis_(basis), lifting_(lifting), level_(level) {
  if (!is_vertex_basis(basis)) {
    throw std::invalid_argument("point synthesis on ids walks the vertex bases, not " +
                                std::string(basis_name(basis)));
  }
  if (level < 0 || level > TriangleId::kMaxLevel) {
    throw std::invalid_argument("level " + std::to_string(level) + " outside 0..29");
  }
}

void PointSynthesis::prepare() const {
  if (is_lifted(basis_) && lifting_ == LiftingIntegrals::kLocalRefined) {
    make_refined_table(shape_->kind, predictor(basis_), table_level(level_));
  }
}

void PointSynthesis::check_cut(int cut_level) const {
  check_cut_of(cut_level, level_);
}

std::optional<double> PointSynthesis::value_at(const CoefficientSource& c, LatLon p, int cut_level,
                                               PointSynthesisCount* count) const {
  check_cut(cut_level);
  if (!std::isfinite(p.lat) || !std::isfinite(p.lon)) return std::nullopt;
  return value_at_unit(c, to_unit_vector(p), cut_level, count);
}

std::optional<double> PointSynthesis::value_at(const CoefficientSource& c, const Vec3& p,
                                               int cut_level, PointSynthesisCount* count) const {
  check_cut(cut_level);
  const auto q = unit_direction(p);
  if (!q) return std::nullopt;
  return value_at_unit(c, *q, cut_level, count);
}

std::optional<double> PointSynthesis::value_at_unit(const CoefficientSource& c, const Vec3& q,
                                                    int cut_level,
                                                    PointSynthesisCount* count) const {
  const auto id = locate(*shape_, q, level_);
  if (!id) return std::nullopt;
  VertexWalk walk(*shape_, basis_, lifting_, level_, c, cut_level, count);
  const auto l = walk.run(*id);
  const auto& t = walk.corners();
  return interpolate_gnomonic(q, t[0], t[1], t[2], l[0], l[1], l[2]);
}

std::array<double, 3> PointSynthesis::corner_values(const CoefficientSource& c, TriangleId t,
                                                    int cut_level,
                                                    PointSynthesisCount* count) const {
  check_cut(cut_level);
  if (!belongs_to(*shape_, t) || t.level() > level_) {
    throw std::invalid_argument("corner_values of a triangle outside the shape or below its level");
  }
  return VertexWalk(*shape_, basis_, lifting_, level_, c, cut_level, count).run(t);
}

std::vector<std::array<double, 3>> PointSynthesis::corner_values(const CoefficientSource& c,
                                                                 std::span<const TriangleId> tops,
                                                                 int cut_level,
                                                                 PointSynthesisCount* count) const {
  check_cut(cut_level);
  if (tops.empty()) return {};
  for (TriangleId t : tops) {
    if (!belongs_to(*shape_, t) || t.level() != tops.front().level() || t.level() > level_) {
      throw std::invalid_argument(
          "corner_values of triangles outside the shape, below its level or of several levels");
    }
  }
  return VertexWalk(*shape_, basis_, lifting_, level_, c, cut_level, count).run(tops);
}

// --- DenseCoefficients -------------------------------------------------------------------------

DenseCoefficients::DenseCoefficients(const WaveletTransform& transform, std::span<const double> c)
    : transform_(&transform), forest_(&transform.forest()), c_(c) {
  const size_t needed = transform.coefficient_count(forest_->level());
  if (c.size() < needed) {
    throw std::invalid_argument("coefficient array of " + std::to_string(c.size()) +
                                " entries, the forest's level " + std::to_string(forest_->level()) +
                                " needs " + std::to_string(needed));
  }
}

// The midpoint of edge e of a face of level j is corner e of its central child (base_shape.h).
uint32_t DenseCoefficients::midpoint(TriangleId owner, int edge) const {
  assert(owner.level() < forest_->level());
  return forest_->faces(owner.level() + 1)[4 * static_cast<size_t>(owner.index())][edge];
}

double DenseCoefficients::vertex_gamma(TriangleId owner, int edge) const {
  return c_[midpoint(owner, edge)];
}

std::array<double, 3> DenseCoefficients::face_gammas(TriangleId face) const {
  const size_t at =
      size_t{forest_->face_count(face.level())} + 3 * static_cast<size_t>(face.index());
  return {c_[at], c_[at + 1], c_[at + 2]};
}

std::optional<std::array<double, 2>> DenseCoefficients::lifting_weights(TriangleId owner,
                                                                        int edge) const {
  const auto* v = dynamic_cast<const VertexTransform*>(transform_);
  const int j = owner.level();
  if (v == nullptr || v->lift_v1(j).empty()) return std::nullopt;
  const size_t i = midpoint(owner, edge) - forest_->vertex_count(j);
  return std::array<double, 2>{v->lift_v1(j)[i], v->lift_v2(j)[i]};
}

// --- synthesise_at -----------------------------------------------------------------------------

namespace {

std::optional<double> dense_value(const WaveletTransform& t, const CoefficientSource& c,
                                  const Vec3& q, int cut_level, PointSynthesisCount* count) {
  if (const auto* f = dynamic_cast<const FaceTransform*>(&t)) {
    const auto id = locate(t.forest().shape(), q, t.forest().level());
    if (!id) return std::nullopt;
    return FaceWalk(*f, c, cut_level, count).run(static_cast<uint32_t>(id->index()));
  }
  const PointSynthesis walk(t.forest().shape_kind(), t.basis(), t.lifting_integrals(),
                            t.forest().level());
  return walk.value_at_unit(c, q, cut_level, count);
}

}  // namespace

std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    LatLon p, int cut_level, PointSynthesisCount* count) {
  check_cut_of(cut_level, transform.forest().level());
  if (!std::isfinite(p.lat) || !std::isfinite(p.lon)) return std::nullopt;
  return dense_value(transform, c, to_unit_vector(p), cut_level, count);
}

std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    const Vec3& p, int cut_level, PointSynthesisCount* count) {
  check_cut_of(cut_level, transform.forest().level());
  const auto q = unit_direction(p);
  if (!q) return std::nullopt;
  return dense_value(transform, c, *q, cut_level, count);
}

std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    LatLon p) {
  return synthesise_at(transform, c, p, transform.forest().level());
}

}  // namespace spherelet
