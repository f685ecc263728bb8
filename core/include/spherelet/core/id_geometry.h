#pragma once

// Geometry of triangle ids without a forest: corners and edge neighbours of any triangle of a
// shape, each derived from its parent's in O(1) (the midpoint rule, base_shape.h's child_across)
// and kept in a direct-mapped cache; the ring of faces around a vertex; and I_{j,v} by the local
// lifting rule, the one-point rule on that ring (section 3.5). What the sparse forests, the store's
// point synthesis and the clients compute vertices, stencils and weights from. The positions are
// the dense forest's to the bit.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/triangle_id.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

// A corner of a triangle: the vertex in slot `slot` (0..2) of `face`; slot -1 when missing.
struct Corner {
  TriangleId face;
  int slot = -1;
  bool valid() const { return slot >= 0; }
};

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

}  // namespace spherelet
