#include "spherelet/core/sparse_transform.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "spherelet/core/face_transform.h"
#include "spherelet/core/hashing.h"
#include "spherelet/core/id_geometry.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/lifting_integrals.h"
#include "spherelet/core/moment_system.h"
#include "spherelet/core/prediction.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/subdivision.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {

// Integrals of the vertex scaling functions (section 3.5), I_{j,v}, by the refinement relation
//   phi_{j,v} = phi_{j+1,v} + sum_m s~_{j,v,m} phi_{j+1,m}
// over every vertex m of level j+1 whose stencil holds v, present or not, down to a stopping level
// where the one-point rule (a third of the areas of the faces around v) applies. The dense
// transform stops at its finest level; here either at a fixed level (SparseQuadrature) or where
// the forest stops refining around v. A vertex at level j is a corner (face, slot) of that level.

namespace {

constexpr uint32_t kEmpty = UINT32_MAX;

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
    return position_hash(k.p) ^ mix64(static_cast<uint64_t>(k.level));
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
  sites_ = prediction_sites(predictor(basis_));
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
  if (lifting_ == LiftingIntegrals::kLocalRefined) {
    build_lifting_by_refined_rule(from);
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

// LiftingIntegrals::kLocalRefined: I_{j+1,m} and I_{j,v} by the refined local rule on ids
// (lifting_integrals.h), present or not, as the dense transform and the walker take them. For
// the vertices from[j].. of each level j, as the local rule.
void SparseTransform::build_lifting_by_refined_rule(const std::vector<size_t>& from) {
  const SparseForest& f = *forest_;
  RefinedIntegrals integrals(f.shape(), predictor(basis_), 16);
  std::vector<double> coarse(f.vertex_count(), 0.0);
  std::vector<int8_t> stamp(f.vertex_count(), -1);
  auto integral = [&](uint32_t v, Corner corner, int j) {
    if (stamp[v] != j) {
      coarse[v] = integrals.at(corner, f.position(v));
      stamp[v] = static_cast<int8_t>(j);
    }
    return coarse[v];
  };
  for (int j = 0; j < f.level(); ++j) {
    VertexLevel& level = vertex_levels_[j];
    for (size_t i = from[j]; i < level.vertex.size(); ++i) {
      const uint32_t m = level.vertex[i];
      const IdEdge o = f.origin(m);
      const double im = integrals.at({o.id.child(0), o.edge}, f.position(m));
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
    const auto b = edge_neighbour(f.shape(), o.id, o.edge);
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

}  // namespace spherelet
