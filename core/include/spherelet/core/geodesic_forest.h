#pragma once

// GeodesicForest: the dense geodesic subdivision of a base shape down to one level, stored in flat
// arrays rather than the paper's pointer quadtrees (section 4), so that the level-wise transforms
// of section 3.2 stream through memory.
//
// Layout:
// - Faces of level j are numbered in quadtree order: face f of level j has children 4f .. 4f+3 at
//   level j+1 (so a face's number is TriangleId::index()). faces(j)[f] holds its three vertices.
// - Vertices are numbered so that the vertices of level j are exactly [0, vertex_count(j)): the
//   ones new at level j+1 (one per edge of level j, at its projected midpoint) form the range
//   [vertex_count(j), vertex_count(j+1)), in the order in which a sweep over the level-j faces in
//   quadtree order meets their edges, which keeps neighbours close in memory.
// - For each vertex m new at level j+1, stencils(j) records the neighbourhood of Figure 5: the
//   edge's ends v1, v2, the opposite corners f1, f2 of the two faces sharing the edge, and the far
//   corners e1..e4 of the faces across those faces' other edges. Across the hemisphere's boundary
//   a missing site is kNone; each basis applies its own boundary rule (section 4.2).

#include <array>
#include <cassert>
#include <cstdint>
#include <span>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

// The neighbourhood of the vertices new at one level, as parallel arrays (structure of arrays)
// so that a basis reads only the sites it uses: Linear touches v1 and v2, Butterfly all eight.
struct VertexStencils {
  static constexpr uint32_t kNone = UINT32_MAX;
  uint32_t first_vertex = 0;  // the stencil of vertex first_vertex + i is entry i
  FlatVector<uint32_t> v1, v2, f1, f2, e1, e2, e3, e4;
  // The level-j face and edge whose midpoint the vertex is, packed as face << 2 | edge: face A of
  // Figure 5 (f1 is its corner opposite the edge); face B is across that edge.
  FlatVector<uint32_t> origin;

  size_t size() const { return v1.size(); }
};

class GeodesicForest {
 public:
  // The deepest dense level: icosahedron level 12 has 167,772,162 vertices (about 20 GB).
  static constexpr int kMaxLevel = 12;

  // REQUIRES: 0 <= level <= kMaxLevel (checked: throws std::invalid_argument).
  GeodesicForest(ShapeKind shape, int level);

  const BaseShape& shape() const { return *shape_; }
  ShapeKind shape_kind() const { return shape_->kind; }
  int level() const { return level_; }

  // Vertices of level j: [0, vertex_count(j)). REQUIRES: 0 <= j <= level().
  uint32_t vertex_count(int j) const {
    assert(j >= 0 && j <= level_);
    return vertex_counts_[j];
  }
  uint32_t face_count(int j) const {
    assert(j >= 0 && j <= level_);
    return static_cast<uint32_t>(faces_[j].size());
  }
  uint64_t edge_count(int j) const;

  std::span<const Vec3> positions() const { return positions_; }
  std::span<const Triangle> faces(int j) const {
    assert(j >= 0 && j <= level_);
    return faces_[j];
  }

  // The face across edge `edge` of face `face` at level j, and that edge's number in it; invalid
  // across the hemisphere's boundary. O(1) at every level (the finest is derived from the one
  // above it, so it needs no table). REQUIRES: face < face_count(j), 0 <= edge <= 2.
  FaceEdge across(int j, uint32_t face, int edge) const;

  // The stencils of the vertices new at level j+1. REQUIRES: 0 <= j < level().
  const VertexStencils& stencils(int j) const {
    assert(j >= 0 && j < level_);
    return stencils_[j];
  }

  // Bytes held by the tables, for benchmarks and memory budgets.
  size_t memory_bytes() const;

 private:
  // Packed neighbour: face << 2 | edge, or kNoNeighbour.
  static constexpr uint32_t kNoNeighbour = UINT32_MAX;
  FaceEdge unpack(uint32_t packed) const;

  void subdivide(int j);
  void link_children(int j);
  void record_stencils(int j);

  const BaseShape* shape_;
  int level_;
  FlatVector<Vec3> positions_;
  std::vector<uint32_t> vertex_counts_;
  std::vector<FlatVector<Triangle>> faces_;   // levels 0..level
  std::vector<FlatVector<uint32_t>> across_;  // levels 0..level-1, 3 per face
  std::vector<VertexStencils> stencils_;      // levels 0..level-1
};

}  // namespace spherelet
