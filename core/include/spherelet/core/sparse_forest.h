#pragma once

// SparseForest: an adaptive geodesic forest, the paper's "forest of triangle quadtrees" (section 4)
// in which only some triangles are subdivided, kept as a restricted quadtree (section 4.1), and
// SparseTransform: analysis and synthesis on it for every basis.
//
// Memory is proportional to the triangles present: no table is sized by 4^level. Geometry comes
// from the triangle ids (point_location.h): a midpoint is normalized(a + b) of its edge's ends, the
// formula of geodesic_forest.cpp, so every vertex has the same bits as in the dense forest (IEEE
// addition is commutative), and a vertex is found by its position.
//
// Restriction (section 4.1), enforced by refine(): subdividing T first makes present the faces of
// T's level that T's children's stencils read, refining their ancestors (and whatever those need):
// - none: Linear, lifted Linear, Bio-Haar (and Lazy);
// - neighbours within one level: Quadratic, lifted Quadratic, lifted Bio-Haar. The faces across
//   T's three edges, and on the hemisphere's boundary the further neighbour that replaces the
//   missing one (section 4.2, face_transform.cpp's rule);
// - the two-neighbourhood within one level: Butterfly, lifted Butterfly. Those neighbours and the
//   faces across their other edges (Figure 5's e1..e4 are corners of these).

#include <array>
#include <cassert>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/basis.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/threshold.h"
#include "spherelet/core/triangle_id.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

enum class Restriction : uint8_t { kNone, kNeighbours, kTwoNeighbourhood };

// The paper's rule for a basis (section 4.1).
Restriction restriction_for(Basis b);
// Each rule includes the weaker ones.
constexpr bool satisfies(Restriction have, Restriction need) {
  return static_cast<uint8_t>(have) >= static_cast<uint8_t>(need);
}

// The faces of id's level that must be present when id is subdivided (id itself excluded).
struct RequiredFaces {
  std::array<TriangleId, 9> face;
  int count = 0;
};
// REQUIRES: belongs_to(shape, id).
RequiredFaces required_faces(const BaseShape& shape, Restriction rule, TriangleId id);

// A corner of a triangle: the vertex in slot `slot` (0..2) of `face`; slot -1 when missing.
struct Corner {
  TriangleId face;
  int slot = -1;
  bool valid() const { return slot >= 0; }
};

// Figure 5 for the vertex new at level j+1 on edge `edge` of `face` (level j), as
// GeodesicForest::stencils records it: sites v1, v2, f1, f2, e1, e2, e3, e4 in this order, where
// `face` is face A; sites across the hemisphere's boundary are missing.
struct EdgeStencil {
  TriangleId face;
  int edge = 0;
  std::array<Corner, 8> site;
};
// REQUIRES: belongs_to(shape, face), 0 <= edge <= 2.
EdgeStencil edge_stencil(const BaseShape& shape, TriangleId face, int edge);

// The same from any source of neighbours: across(id, e) returns edge_neighbour(shape, id, e).
template <typename Across>
EdgeStencil edge_stencil_with(TriangleId face, int edge, Across across) {
  EdgeStencil s;
  s.face = face;
  s.edge = edge;
  // The corner of the face across edge k of f, opposite that edge.
  auto far_corner = [&](TriangleId f, int k) {
    const std::optional<IdEdge> n = across(f, k);
    return n ? Corner{n->id, n->edge} : Corner{};
  };
  s.site[0] = {face, (edge + 1) % 3};
  s.site[1] = {face, (edge + 2) % 3};
  s.site[2] = {face, edge};
  s.site[4] = far_corner(face, (edge + 1) % 3);  // across (v2, f1)
  s.site[5] = far_corner(face, (edge + 2) % 3);  // across (f1, v1)
  if (const std::optional<IdEdge> b = across(face, edge)) {
    s.site[3] = {b->id, b->edge};
    s.site[6] = far_corner(b->id, (b->edge + 1) % 3);  // across (v1, f2)
    s.site[7] = far_corner(b->id, (b->edge + 2) % 3);  // across (f2, v2)
  }
  return s;
}

// A basis' prediction (section 3.4) after the hemisphere's boundary rules (section 4.2, as
// vertex_transform.cpp applies them): `count` sites, site k being the stencil's site raw[k].
struct SitePrediction {
  Predictor kind = Predictor::kLazy;
  int count = 0;
  std::array<uint8_t, 8> raw{};
  std::array<double, 8> weight{};
};
// `position[k]` is the position of the stencil's site k (read for present sites only; Quadratic
// solves its weights from them, section 3.4).
SitePrediction site_prediction(Predictor kind, const EdgeStencil& s,
                               const std::array<Vec3, 8>& position);
// sum_k weight[k] value[k], evaluated in the order the dense transform uses, so that both give the
// same bits. `value[k]` is the value at prediction site k.
double predicted_value(const SitePrediction& p, const std::array<double, 8>& value);

// The faces whose lambdas lift the gammas of face f in lifted Bio-Haar besides f itself (section
// 3.6): its three aunts, on the hemisphere with a missing one replaced as face_transform.cpp does.
// REQUIRES: belongs_to(shape, f).
std::array<TriangleId, 3> face_aunts(const BaseShape& shape, TriangleId f);

// Corners and edge neighbours of triangle ids, each derived from its parent's in O(1) (the
// midpoint rule, base_shape.h's child_across) and kept in a direct-mapped cache of fixed size.
// For walks over nearby triangles (stencils, rings, depth-first searches), where
// triangle_vertices and edge_neighbour would start from the root every time. The positions are
// the dense forest's to the bit.
class IdGeometryCache {
 public:
  explicit IdGeometryCache(const BaseShape& shape, int log2_slots = 13);

  // REQUIRES: belongs_to(shape, id).
  std::array<Vec3, 3> corners(TriangleId id) { return entry(id).corners; }
  // As edge_neighbour. REQUIRES: belongs_to(shape, id), 0 <= edge <= 2.
  std::optional<IdEdge> across(TriangleId id, int edge);
  size_t memory_bytes() const;

 private:
  struct Entry {
    TriangleId id;
    std::array<Vec3, 3> corners;
    std::array<FaceEdge, 3> across;
  };
  const Entry& entry(TriangleId id);

  const BaseShape* shape_;
  int shift_;
  std::vector<Entry> slot_;
};

// An IdGeometryCache of `shape` (IdGeometryCache's default size) lent from a process-wide pool
// for as long as the handle lives, then given back. A cache's entries depend only on (shape, id),
// so one filled by an earlier walk is valid for the next: per-request walks (the region rule) reuse
// warm slots instead of allocating and zeroing 850 KB each time, which cost more than the walk for
// small regions. Each cache is lent to one handle at a time, so a walk may move between threads.
// The pool keeps at most kKept caches per shape (the rest are freed). Thread-safe.
class PooledGeometryCache {
 public:
  static constexpr size_t kKept = 16;

  explicit PooledGeometryCache(const BaseShape& shape);
  ~PooledGeometryCache();
  PooledGeometryCache(const PooledGeometryCache&) = delete;
  PooledGeometryCache& operator=(const PooledGeometryCache&) = delete;

  IdGeometryCache& operator*() const { return *cache_; }
  IdGeometryCache* operator->() const { return cache_.get(); }

  // The caches of `shape` waiting in the pool (for tests).
  static size_t kept(const BaseShape& shape);

 private:
  const BaseShape* shape_;
  std::unique_ptr<IdGeometryCache> cache_;
};

// The faces of corner v's level around v, each as the corner v is of it, v's own first: walking
// across the edges at v one way round and, where the hemisphere's boundary stops the walk, the
// other way from v.face (quadrature.cpp walks the dense forest's rings so). REQUIRES:
// belongs_to(shape, v.face), v.valid(); throws std::logic_error for more than kMaxRing faces.
struct CornerRing {
  std::array<Corner, kMaxRing> corner;
  int count = 0;
};
CornerRing corner_ring(IdGeometryCache& geometry, Corner v);

// I_{j,v} by the local lifting rule (basis.h's LiftingIntegrals::kLocal, section 3.5): the
// one-point rule at v's own level j, ring_weight of the areas of the level-j faces around v, with
// the bits of the dense forest's ring_vertex_areas. REQUIRES: as corner_ring.
double local_integral(IdGeometryCache& geometry, Corner v);

class SparseForest {
 public:
  static constexpr int kMaxLevel = TriangleId::kMaxLevel;
  static constexpr uint32_t kNone = UINT32_MAX;

  // The roots of the shape, none subdivided.
  SparseForest(ShapeKind shape, Restriction rule);

  const BaseShape& shape() const { return *shape_; }
  ShapeKind shape_kind() const { return shape_->kind; }
  Restriction restriction() const { return rule_; }
  // The deepest level present.
  int level() const { return level_; }

  // Triangles are numbered in the order they were made (the roots first); children of one
  // triangle are consecutive, child c at child(t, 0) + c.
  uint32_t triangle_count() const { return static_cast<uint32_t>(nodes_.size()); }
  uint32_t subdivided_count() const { return subdivided_; }
  // REQUIRES (below): t < triangle_count(), v < vertex_count().
  TriangleId id(uint32_t t) const {
    assert(t < nodes_.size());
    return nodes_[t].id;
  }
  std::optional<uint32_t> find(TriangleId id) const;
  bool contains(TriangleId id) const { return find(id).has_value(); }
  bool subdivided(uint32_t t) const {
    assert(t < nodes_.size());
    return nodes_[t].child != kNone;
  }
  // REQUIRES: subdivided(t), 0 <= c <= 3.
  uint32_t child(uint32_t t, int c) const {
    assert(subdivided(t) && c >= 0 && c <= 3);
    return nodes_[t].child + static_cast<uint32_t>(c);
  }
  const std::array<uint32_t, 3>& corners(uint32_t t) const {
    assert(t < nodes_.size());
    return nodes_[t].corner;
  }

  // Subdivides a present triangle after making present what the restriction needs (which may
  // subdivide other triangles, coarser or of the same level). True when id is now subdivided;
  // false, and nothing changes, when id is not a present triangle or is at kMaxLevel.
  bool refine(TriangleId id);
  // Makes id present by refining its ancestors. False when id does not belong to the shape.
  bool insert(TriangleId id);

  // Vertices, numbered in the order they were made (the base shape's first).
  uint32_t vertex_count() const { return static_cast<uint32_t>(positions_.size()); }
  const Vec3& position(uint32_t v) const {
    assert(v < positions_.size());
    return positions_[v];
  }
  std::optional<uint32_t> find_vertex(const Vec3& p) const;
  // The level the vertex is new at: 0 for the base shape's vertices.
  int vertex_level(uint32_t v) const { return origin_[v].level() + 1; }
  // The face of level vertex_level(v) - 1 and the edge whose midpoint v is, the face being the
  // lower-numbered of the two that share the edge (face A of Figure 5, as in the dense forest).
  // REQUIRES: vertex_level(v) > 0.
  IdEdge origin(uint32_t v) const;

  // The corners of any triangle of the shape, present or not, from its deepest present ancestor.
  // REQUIRES: belongs_to(shape(), id).
  std::array<Vec3, 3> corner_positions(TriangleId id) const;

  size_t memory_bytes() const;

 private:
  struct Node {
    TriangleId id;
    uint32_t child = kNone;
    std::array<uint32_t, 3> corner{};
  };
  // Open addressing over indices into nodes_ / positions_ (no per-entry allocation).
  struct IndexTable {
    std::vector<uint32_t> slot;
    uint32_t size = 0;
  };

  void subdivide(uint32_t t);
  void ensure_present(TriangleId id);
  uint32_t vertex_for(const Vec3& p, TriangleId face, int edge);
  void add_node(TriangleId id, const std::array<uint32_t, 3>& corner);

  const BaseShape* shape_;
  Restriction rule_;
  int level_ = 0;
  uint32_t subdivided_ = 0;
  std::vector<Node> nodes_;
  IndexTable node_table_;
  std::vector<Vec3> positions_;
  // The owner face and edge of each vertex; an invalid id for the base shape's vertices.
  std::vector<TriangleId> origin_;
  std::vector<uint8_t> origin_edge_;
  IndexTable vertex_table_;
};

// How the filters that rest on integrals are computed (section 3.5's I_{j,k} for the lifted
// vertex bases; the face bases' areas and, for lifted Bio-Haar, the moments of x^2, y^2, z^2).
struct SparseQuadrature {
  // -1: at each vertex's or face's finest present level, then coarsened as the dense transform
  //     coarsens (time and memory proportional to the forest). Where the forest is complete to
  //     its finest level these are the dense forest's values; elsewhere they are the same rules
  //     applied to a coarser local mesh.
  // >= forest.level(): as the dense forest of that level computes them, so that the transform
  //     equals WaveletTransform on GeodesicForest(shape, level). Time and memory grow as 4^level
  //     near coarse vertices: for tests and small levels.
  // For the lifted vertex bases with lifting == kLocal, `level` does not matter: I_{j,k} is the
  // one-point rule at level j, computed from the ids around the vertex whether or not those faces
  // are present, so the weights equal the dense transform's with kLocal on any forest.
  int level = -1;
  LiftingIntegrals lifting = LiftingIntegrals::kFinest;
};

// Analysis and synthesis on a sparse forest, one slot per vertex (vertex bases) or per triangle
// (face bases) in the forest's numbering:
// - Vertex bases: before analysis and after synthesis, slot v holds lambda of vertex v at the
//   finest level it is present at; after analysis, the base vertices' slots hold lambda_0 and
//   every other slot the gamma of the level the vertex is new at.
// - Face bases: before analysis, a leaf's slot holds its lambda (its average; interior slots are
//   ignored); after synthesis every triangle's slot holds its lambda. After analysis the roots
//   hold lambda_0, child m = 1..3 of a subdivided face holds gamma_{j,m} (section 3.6 stores them
//   "with the children") and every central child holds 0.
// Given the same filters (SparseQuadrature{L}, or for the vertex bases SparseQuadrature{.lifting =
// kLocal} against the dense transform with kLocal), synthesis gives the values of the dense
// synthesis at level L of the same coefficients with every absent one zero, and analysis inverts
// it.
class SparseTransform {
 public:
  // Throws std::invalid_argument when the forest's restriction is weaker than the basis needs or
  // the quadrature level is below the forest's. The forest must outlive the transform; refining
  // it afterwards makes analyse/synthesise throw until extend() is called.
  SparseTransform(const SparseForest& forest, Basis basis, SparseQuadrature quadrature = {});

  // Brings the transform up to date after its forest was refined, with the filters a transform
  // made afresh on the forest would have, to the bit (identical()). A forest only grows and a
  // new vertex is numbered after every old one, so each level's lists are extended in place:
  // - vertex bases: only the new vertices' stencils are made (an old vertex's sites were present
  //   when it was made, section 4.1, and do not move);
  // - lifted vertex bases with the local rule: only the new vertices' weights, since I_{j,k}
  //   comes from ids alone (section 3.5's one-point rule at level j), so no old weight changes;
  //   with the paper's rule (integrals at the finest present level) every weight is made again;
  // - face bases: everything is made again (areas of refined leaves change).
  // Throws as the constructor does (a quadrature level now below the forest's).
  void extend();
  // Whether both hold the same filters to the bit (for tests of extend()).
  bool identical(const SparseTransform& other) const;

  Basis basis() const { return basis_; }
  LiftingIntegrals lifting_integrals() const { return lifting_; }
  const SparseForest& forest() const { return *forest_; }
  size_t coefficient_count() const;

  // In place. Throw std::invalid_argument for an array shorter than coefficient_count() or a
  // forest changed since the transform was made.
  void analyse(std::span<double> c) const;
  void synthesise(std::span<double> c) const;

  // The primal lifting weights s_{j,v1,m}, s_{j,v2,m} of vertex m (section 3.5); zero for the
  // unlifted bases and the base vertices.
  std::array<double, 2> lifting_weights(uint32_t m) const;
  // The lifted Bio-Haar weights of a subdivided triangle t, as FaceTransform::lifting_weights.
  std::span<const double, 9> face_lifting_weights(uint32_t t) const;

  // sqrt(supp psi) of each slot's wavelet as section 5 (threshold.h) takes it, 0 for the slots of
  // scaling coefficients and central children.
  FlatVector<double> supports() const;

  // Bytes held by the filters.
  size_t memory_bytes() const;

 private:
  struct VertexLevel {
    std::vector<uint32_t> vertex;  // vertices new at level j+1
    std::vector<uint32_t> site;    // sites per vertex, `sites` each
    std::vector<double> weight;    // Quadratic only, 4 per vertex
    std::vector<double> lift;      // lifted only: s_v1, s_v2 per vertex
  };
  struct FaceLevel {
    std::vector<uint32_t> face;                 // subdivided faces of level j
    std::vector<std::array<uint32_t, 3>> aunt;  // lifted only
    std::vector<std::array<double, 9>> lift;    // lifted only
  };

  void check(std::span<const double> c) const;
  void build_vertex();
  void add_vertices(uint32_t first);
  void add_stencils(const std::vector<size_t>& from);
  void build_lifting_at_level(int stop);
  void build_lifting_locally();
  void build_lifting_by_local_rule(const std::vector<size_t>& from);
  void build_face(SparseQuadrature q);
  std::vector<std::array<double, 3>> face_quadrature(
      const std::vector<std::vector<uint32_t>>& by_level, SparseQuadrature q);
  void build_face_lifting(const std::vector<std::array<double, 3>>& moment);
  void predict(std::span<double> c, int j, double sign) const;
  void update(std::span<double> c, int j, double sign) const;
  void face_average(std::span<double> c, int j) const;
  void face_split(std::span<double> c, int j) const;
  void face_lift(std::span<double> c, int j, double sign) const;

  friend FlatVector<double> synthesise_on_dense(const SparseTransform& t, std::span<const double> c,
                                                const GeodesicForest& dense);

  const SparseForest* forest_;
  Basis basis_;
  SparseQuadrature quadrature_;
  LiftingIntegrals lifting_;
  int sites_ = 0;
  uint32_t triangles_ = 0, vertices_ = 0;  // the forest's size when the transform was made
  std::vector<VertexLevel> vertex_levels_;
  std::vector<FaceLevel> face_levels_;
  std::vector<double> area_;          // face bases: per triangle
  std::vector<uint32_t> lift_index_;  // vertex: per vertex, its entry in its level's lists
};

// Section 5's thresholding of an analysed sparse array: zeroes each gamma with
// |gamma| sqrt(supp psi) < eps * range; counts as threshold.h does (kept: nonzero gammas plus the
// root scaling coefficients; total: all coefficients, i.e. vertices, or roots + 3 per subdivided
// triangle).
ThresholdCount apply_threshold(const SparseTransform& t, std::span<double> c, double eps,
                               double range);

// The function a sparse expansion stands for, as finest-level scaling coefficients of a dense
// forest (vertex or face values): the dense synthesis of the coefficients with every absent one
// zero, where the present vertices and faces lift with the sparse transform's weights and the
// rest with the dense ones. At present vertices (leaf averages for face bases) it agrees with
// t.synthesise. For measuring errors of small expansions; the dense forest costs 4^level.
// REQUIRES (throws std::invalid_argument): same shape, dense.level() >= t.forest().level(),
// c.size() >= t.coefficient_count().
FlatVector<double> synthesise_on_dense(const SparseTransform& t, std::span<const double> c,
                                       const GeodesicForest& dense);

}  // namespace spherelet
