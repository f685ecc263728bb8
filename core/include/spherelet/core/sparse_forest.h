#pragma once

// SparseForest: an adaptive geodesic forest, the paper's "forest of triangle quadtrees" (section 4)
// in which only some triangles are subdivided, kept as a restricted quadtree (section 4.1). Its
// transforms are in sparse_transform.h.
//
// Memory is proportional to the triangles present: no table is sized by 4^level. Geometry comes
// from the triangle ids (id_geometry.h): a midpoint is normalized(a + b) of its edge's ends, the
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
#include <optional>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/basis.h"
#include "spherelet/core/point_location.h"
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

}  // namespace spherelet
