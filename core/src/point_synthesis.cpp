#include "spherelet/core/point_synthesis.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "spherelet/core/face_transform.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {

DenseCoefficients::DenseCoefficients(const WaveletTransform& transform, std::span<const double> c)
    : forest_(&transform.forest()), c_(c) {
  const size_t needed = transform.coefficient_count(forest_->level());
  if (c.size() < needed) {
    throw std::invalid_argument("coefficient array of " + std::to_string(c.size()) +
                                " entries, the forest's level " + std::to_string(forest_->level()) +
                                " needs " + std::to_string(needed));
  }
}

std::array<double, 3> DenseCoefficients::face_gammas(int j, uint32_t f) const {
  const size_t at = size_t{forest_->face_count(j)} + 3 * size_t{f};
  return {c_[at], c_[at + 1], c_[at + 2]};
}

namespace {

constexpr uint32_t kNone = VertexStencils::kNone;

// The sets of one query, level by level: entries [begin, end) of a flat array.
struct Range {
  size_t begin = 0, end = 0;
};

// A vertex of level j together with a level-j face that holds it, at corner `slot`: the face
// is where the walk around the vertex starts (its lifting terms) and where its parent-level
// face comes from (an old vertex sits in child slot + 1 at the same slot, base_shape.h).
// `deps` is where its dependencies on level j-1 start in VertexSynthesis::deps_.
struct Corner {
  uint32_t vertex = kNone;
  uint32_t face = 0;
  uint32_t slot = 0;
  uint32_t deps = 0;
};

// The memoised local synthesis of a vertex basis for one query (section 3.2, SynthesisI/II).
// sets_[j] holds S_j, the vertices of level j whose lambda_j the answer needs (at level L the
// finest triangle's three corners, in its order); lambda_[i] is the value of corners_[i] at its
// level. Each vertex of S_{j+1} lists the entries of S_j it is computed from
// in deps_: itself when it is old, its prediction sites when it is new.
class VertexSynthesis {
 public:
  VertexSynthesis(const VertexTransform& t, const CoefficientSource& c, int cut,
                  PointSynthesisCount* count)
      : t_(t), forest_(t.forest()), c_(c), cut_(cut), count_(count) {}

  double run(uint32_t face, const Vec3& q);

 private:
  void collect(int j);
  void push_sites(int j, uint32_t i);
  void merge_candidates(uint32_t base);
  Corner far_corner(int j, uint32_t face, int edge) const;
  void synthesise_level(int j);
  double lifted(int j, size_t index);
  int edge_midpoints(int j, const Corner& u, std::array<uint64_t, 8>& m) const;
  double predicted(int j, uint32_t m, const uint32_t* sites) const;
  double gamma(uint32_t m) const;

  const VertexTransform& t_;
  const GeodesicForest& forest_;
  const CoefficientSource& c_;
  int cut_;
  PointSynthesisCount* count_;
  std::vector<Corner> corners_;
  std::vector<double> lambda_;
  std::vector<Range> sets_;
  std::vector<uint32_t> deps_;
  std::vector<Corner> candidates_;  // one level's dependencies, in deps_ order
  std::vector<uint64_t> table_;     // merge_candidates' hash table
};

double VertexSynthesis::run(uint32_t face, const Vec3& q) {
  const int top = forest_.level();
  sets_.resize(top + 1);
  corners_.reserve(32 * size_t(top + 1));
  deps_.reserve(128 * size_t(top + 1));
  const Triangle& t = forest_.faces(top)[face];
  for (uint32_t s = 0; s < 3; ++s) corners_.push_back({t[s], face, s, 0});
  sets_[top] = {0, 3};
  for (int j = top - 1; j >= 0; --j) collect(j);

  lambda_.assign(corners_.size(), 0.0);
  for (size_t i = sets_[0].begin; i < sets_[0].end; ++i) {
    lambda_[i] = c_.base_lambda(corners_[i].vertex);
  }
  if (count_ != nullptr) {
    count_->lambdas += corners_.size();
    count_->coefficients += sets_[0].end - sets_[0].begin;
  }
  for (int j = 0; j < top; ++j) synthesise_level(j);

  const auto pos = forest_.positions();
  return interpolate_gnomonic(q, pos[t[0]], pos[t[1]], pos[t[2]], lambda_[0], lambda_[1],
                              lambda_[2]);
}

// S_{j+1} -> S_j: an old vertex needs its own lambda_j, a new one the sites of its stencil.
void VertexSynthesis::collect(int j) {
  const uint32_t old = forest_.vertex_count(j);
  const Range next = sets_[j + 1];
  const auto base = static_cast<uint32_t>(deps_.size());
  candidates_.clear();
  for (size_t i = next.begin; i < next.end; ++i) {
    Corner& e = corners_[i];
    e.deps = base + static_cast<uint32_t>(candidates_.size());
    if (e.vertex < old) {
      assert((e.face & 3) == e.slot + 1);
      candidates_.push_back({e.vertex, e.face >> 2, e.slot, 0});
    } else {
      push_sites(j, e.vertex - old);
    }
  }
  deps_.resize(base + candidates_.size());
  const size_t begin = corners_.size();
  merge_candidates(base);
  sets_[j] = {begin, corners_.size()};
}

// Appends each distinct candidate vertex to corners_ once and points every candidate's deps_
// entry at it, through an open-addressing table (the sets hold a few dozen vertices, so this is
// cheaper than sorting).
void VertexSynthesis::merge_candidates(uint32_t base) {
  constexpr uint64_t kEmpty = UINT64_MAX;
  int bits = 6;
  while ((size_t{1} << bits) < 2 * candidates_.size()) ++bits;
  const uint32_t mask = (uint32_t{1} << bits) - 1;
  table_.assign(size_t{1} << bits, kEmpty);  // vertex << 32 | its entry in corners_
  for (size_t k = 0; k < candidates_.size(); ++k) {
    const uint32_t v = candidates_[k].vertex;
    assert(v != kNone);
    uint32_t h = (v * 2654435769u) >> (32 - bits);  // Fibonacci hashing
    while (table_[h] != kEmpty && static_cast<uint32_t>(table_[h] >> 32) != v) h = (h + 1) & mask;
    if (table_[h] == kEmpty) {
      table_[h] = uint64_t{v} << 32 | corners_.size();
      corners_.push_back(candidates_[k]);
    }
    deps_[base + k] = static_cast<uint32_t>(table_[h]);
  }
}

// The corner of the face across edge `edge` of `face`, opposite that edge (Figure 5's e sites).
Corner VertexSynthesis::far_corner(int j, uint32_t face, int edge) const {
  const FaceEdge fe = forest_.across(j, face, edge);
  if (!fe.valid()) return {};
  const auto g = static_cast<uint32_t>(fe.face);
  return {forest_.faces(j)[g][fe.edge], g, fe.edge};
}

// The prediction sites of the i-th vertex new at level j+1, each with a level-j face that holds
// it, found from the vertex's origin face as GeodesicForest::record_stencils found them. The
// hemisphere's boundary rules (section 4.2) replace missing sites by other sites of the same
// stencil, so every site the prediction uses is one of the eight raw ones.
void VertexSynthesis::push_sites(int j, uint32_t i) {
  const PredictionStencil& p = t_.prediction(j);
  if (p.sites == 0) return;
  const VertexStencils& st = forest_.stencils(j);
  const uint32_t origin = st.origin[i];
  const uint32_t f = origin >> 2;
  const int e = static_cast<int>(origin & 3);
  const Triangle& a = forest_.faces(j)[f];
  const auto slot = [](int k) { return static_cast<uint32_t>(k % 3); };
  std::array<Corner, 8> raw;
  raw[0] = {a[(e + 1) % 3], f, slot(e + 1)};
  raw[1] = {a[(e + 2) % 3], f, slot(e + 2)};
  if (p.sites > 2) {
    raw[2] = {a[e], f, slot(e)};
    raw[4] = far_corner(j, f, (e + 1) % 3);
    raw[5] = far_corner(j, f, (e + 2) % 3);
    const FaceEdge b = forest_.across(j, f, e);
    if (b.valid()) {
      const auto g = static_cast<uint32_t>(b.face);
      raw[3] = {forest_.faces(j)[g][b.edge], g, b.edge};
      raw[6] = far_corner(j, g, (b.edge + 1) % 3);
      raw[7] = far_corner(j, g, (b.edge + 2) % 3);
    }
  }
  const std::array<const uint32_t*, 8> unchanged = {st.v1.data(), st.v2.data(), st.f1.data(),
                                                    st.f2.data(), st.e1.data(), st.e2.data(),
                                                    st.e3.data(), st.e4.data()};
  for (int k = 0; k < p.sites; ++k) {
    assert(unchanged[k][i] == raw[k].vertex);
    // Only the hemisphere's prediction keeps its own, substituted sites; elsewhere the raw site
    // is the one used, and reading it again would only cost a cache miss.
    if (p.site[k] == unchanged[k]) {
      candidates_.push_back(raw[k]);
      continue;
    }
    const uint32_t v = p.site[k][i];
    const auto* found =
        std::find_if(raw.begin(), raw.end(), [v](const Corner& r) { return r.vertex == v; });
    assert(found != raw.end() && "a substituted site is one of the stencil's own sites");
    candidates_.push_back(*found);
  }
}

// lambda_j -> lambda_{j+1} on S_j (SynthesisI, in place), then S_{j+1} from it (SynthesisII).
void VertexSynthesis::synthesise_level(int j) {
  const Range old = sets_[j];
  // At levels >= cut the gammas are zero, and so are their lifting terms.
  if (!t_.lift_v1(j).empty() && j < cut_) {
    for (size_t i = old.begin; i < old.end; ++i) lambda_[i] = lifted(j, i);
  }
  const uint32_t first_new = forest_.vertex_count(j);
  const Range next = sets_[j + 1];
  for (size_t i = next.begin; i < next.end; ++i) {
    const Corner& e = corners_[i];
    const uint32_t* d = deps_.data() + e.deps;
    lambda_[i] = e.vertex < first_new ? lambda_[d[0]] : predicted(j, e.vertex, d);
  }
}

// lambda_{j+1,u} = lambda_{j,u} - sum_m s_{j,u,m} gamma_{j,m} over the vertices m new at level
// j+1 on u's edges (section 3.5, SynthesisI).
double VertexSynthesis::lifted(int j, size_t index) {
  std::array<uint64_t, 8> m{};
  const int n = edge_midpoints(j, corners_[index], m);
  // In increasing m, the order in which VertexTransform::update meets them, so that both agree
  // to the last bit (insertion sort: at most six entries).
  for (int a = 1; a < n; ++a) {
    for (int b = a; b > 0 && m[b] < m[b - 1]; --b) std::swap(m[b], m[b - 1]);
  }
  const uint32_t first = forest_.vertex_count(j);
  const auto s1 = t_.lift_v1(j), s2 = t_.lift_v2(j);
  double lambda = lambda_[index];
  for (int k = 0; k < n; ++k) {
    const auto vertex = static_cast<uint32_t>(m[k] >> 1);
    const uint32_t i = vertex - first;
    const bool is_v2 = (m[k] & 1) != 0;
    assert(t_.prediction(j).site[is_v2 ? 1 : 0][i] == corners_[index].vertex);
    lambda -= (is_v2 ? s2[i] : s1[i]) * gamma(vertex);
  }
  return lambda;
}

// The vertices new at level j+1 on the edges of u, as m << 1 | (u is m's v2), from the level-j
// faces around u: the central child's corner k is the midpoint of edge k. Walking
// counter-clockwise, each face contributes the edge from u to its next corner; on the
// hemisphere's boundary the walk stops and goes the other way, and the last face met also
// contributes its edge on the boundary. The lower-numbered face of an edge made its midpoint,
// with v1 the edge's first corner in that face (GeodesicForest::subdivide), so u is v1 exactly
// when the edge leaves u counter-clockwise in that face: no need to read the stencil.
int VertexSynthesis::edge_midpoints(int j, const Corner& u, std::array<uint64_t, 8>& m) const {
  const auto fine = forest_.faces(j + 1);
  const auto midpoint = [&](uint32_t face, uint32_t edge, bool is_v2) {
    return uint64_t{fine[4 * size_t{face}][edge]} << 1 | uint64_t{is_v2};
  };
  int n = 0;
  uint32_t face = u.face, slot = u.slot;
  for (;;) {
    assert(n < 8 && forest_.faces(j)[face][slot] == u.vertex);
    const uint32_t out = (slot + 2) % 3;  // the edge from u to the next corner
    const FaceEdge fe = forest_.across(j, face, static_cast<int>(out));
    m[n++] = midpoint(face, out, fe.valid() && fe.face < face);
    if (!fe.valid()) break;
    face = static_cast<uint32_t>(fe.face);
    slot = (fe.edge + 2u) % 3;  // shared edges run opposite ways
    if (face == u.face) return n;
  }
  // An open ring: u is on the hemisphere's boundary.
  face = u.face;
  slot = u.slot;
  for (;;) {
    assert(n < 8);
    const uint32_t in = (slot + 1) % 3;  // the edge from the previous corner to u
    const FaceEdge fe = forest_.across(j, face, static_cast<int>(in));
    if (!fe.valid()) {
      m[n++] = midpoint(face, in, true);
      return n;
    }
    const auto previous = static_cast<uint32_t>(fe.face);
    m[n++] = midpoint(previous, fe.edge, face < previous);
    face = previous;
    slot = (fe.edge + 1u) % 3;
  }
}

// lambda_{j+1,m} = gamma_{j,m} + sum_k s~_{j,k,m} lambda_{j+1,k} (SynthesisII), with the same
// arithmetic as VertexTransform::predict so that both agree to the last bit where they can.
// `sites` holds the entries of the prediction sites' lambdas.
double VertexSynthesis::predicted(int j, uint32_t m, const uint32_t* sites) const {
  const PredictionStencil& p = t_.prediction(j);
  const size_t i = m - p.first_vertex;
  std::array<double, 8> l{};
  for (int k = 0; k < p.sites; ++k) l[k] = lambda_[sites[k]];
  double out = j + 1 <= cut_ ? gamma(m) : 0.0;
  switch (p.kind) {
    case Predictor::kLazy:
      break;
    case Predictor::kLinear:
      out += 0.5 * (l[0] + l[1]);
      break;
    case Predictor::kQuadratic:
      out += p.weight[0][i] * l[0] + p.weight[1][i] * l[1] + p.weight[2][i] * l[2] +
             p.weight[3][i] * l[3];
      break;
    case Predictor::kButterfly: {
      const double near = l[0] + l[1];
      const double opposite = l[2] + l[3];
      const double far = l[4] + l[5] + l[6] + l[7];
      out += 0.5 * near + 0.125 * opposite - 0.0625 * far;
      break;
    }
  }
  return out;
}

double VertexSynthesis::gamma(uint32_t m) const {
  if (count_ != nullptr) ++count_->coefficients;
  return c_.vertex_gamma(m);
}

// The same for a face basis: S_j holds the level-j faces the answer needs, sorted.
class FaceSynthesis {
 public:
  FaceSynthesis(const FaceTransform& t, const CoefficientSource& c, int cut,
                PointSynthesisCount* count)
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

double FaceSynthesis::run(uint32_t face) {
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
void FaceSynthesis::collect(int j) {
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
double FaceSynthesis::child_lambda(int j, uint32_t child) {
  const uint32_t parent = child >> 2;
  const double l = lambda_of(j, parent);
  std::array<double, 3> g{};
  if (j < cut_) {
    g = c_.face_gammas(j, parent);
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

double FaceSynthesis::lambda_of(int j, uint32_t face) const {
  const Range r = sets_[j];
  const auto* begin = faces_.data() + r.begin;
  const auto* end = faces_.data() + r.end;
  const auto* at = std::lower_bound(begin, end, face);
  assert(at != end && *at == face);
  return lambda_[static_cast<size_t>(at - faces_.data())];
}

// p scaled to unit length; nullopt when it has no direction (as point_location.cpp).
std::optional<Vec3> direction(const Vec3& p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return std::nullopt;
  const double m = std::fmax(std::fabs(p.x), std::fmax(std::fabs(p.y), std::fabs(p.z)));
  if (m == 0) return std::nullopt;
  return normalized({p.x / m, p.y / m, p.z / m});
}

void check_cut(const WaveletTransform& t, int cut_level) {
  if (cut_level < 0 || cut_level > t.forest().level()) {
    throw std::invalid_argument("cut level " + std::to_string(cut_level) +
                                " outside the forest's 0.." + std::to_string(t.forest().level()));
  }
}

// The answer in the finest triangle `id` that holds the unit vector q.
double synthesise_in(const WaveletTransform& t, const CoefficientSource& c, TriangleId id,
                     const Vec3& q, int cut_level, PointSynthesisCount* count) {
  const auto face = static_cast<uint32_t>(id.index());  // quadtree numbering, as the forest's
  if (const auto* f = dynamic_cast<const FaceTransform*>(&t)) {
    return FaceSynthesis(*f, c, cut_level, count).run(face);
  }
  if (const auto* v = dynamic_cast<const VertexTransform*>(&t)) {
    return VertexSynthesis(*v, c, cut_level, count).run(face, q);
  }
  throw std::invalid_argument("point synthesis needs a transform made by make_transform");
}

}  // namespace

std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    LatLon p, int cut_level, PointSynthesisCount* count) {
  check_cut(transform, cut_level);
  const auto id = locate(transform.forest().shape(), p, transform.forest().level());
  if (!id) return std::nullopt;
  return synthesise_in(transform, c, *id, to_unit_vector(p), cut_level, count);
}

std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    const Vec3& p, int cut_level, PointSynthesisCount* count) {
  check_cut(transform, cut_level);
  const auto q = direction(p);
  if (!q) return std::nullopt;
  const auto id = locate(transform.forest().shape(), *q, transform.forest().level());
  if (!id) return std::nullopt;
  return synthesise_in(transform, c, *id, *q, cut_level, count);
}

std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    LatLon p) {
  return synthesise_at(transform, c, p, transform.forest().level());
}

}  // namespace spherelet
