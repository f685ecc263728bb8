#include "spherelet/core/geodesic_forest.h"

#include <bit>
#include <cassert>
#include <stdexcept>
#include <string>

#include "spherelet/core/parallel.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {

GeodesicForest::GeodesicForest(ShapeKind shape, int level)
    : shape_(&base_shape(shape)), level_(level) {
  if (level < 0 || level > kMaxLevel) {
    throw std::invalid_argument("forest level must be in 0.." + std::to_string(kMaxLevel) +
                                ", got " + std::to_string(level));
  }
  const BaseShape& s = *shape_;
  // Euler's formula gives the final vertex count: V = 2 + F/2 on the sphere; on the hemisphere
  // (a disk with 4 * 2^L boundary edges) V = 1 + (F + B) / 2.
  const uint64_t finest_faces = uint64_t{s.root_count()} << (2 * level);
  const uint64_t boundary = s.closed() ? 0 : uint64_t{4} << level;
  const uint64_t finest_vertices =
      s.closed() ? 2 + finest_faces / 2 : 1 + (finest_faces + boundary) / 2;
  positions_.reserve(finest_vertices);
  positions_.assign(s.vertices.begin(), s.vertices.end());
  vertex_counts_.push_back(static_cast<uint32_t>(positions_.size()));

  faces_.resize(level + 1);
  faces_[0].assign(s.faces.begin(), s.faces.end());
  across_.resize(level);
  stencils_.resize(level);
  if (level > 0) {
    auto& root_across = across_[0];
    root_across.reserve(3 * s.faces.size());
    for (const auto& row : s.across) {
      for (const FaceEdge& fe : row) {
        root_across.push_back(fe.valid() ? static_cast<uint32_t>(fe.face << 2 | fe.edge)
                                         : kNoNeighbour);
      }
    }
  }
  for (int j = 0; j < level; ++j) {
    subdivide(j);
    if (j + 1 < level) link_children(j);
  }
  assert(positions_.size() == finest_vertices);
}

uint64_t GeodesicForest::edge_count(int j) const {
  // Every face has three edges; interior edges are shared by two faces.
  const uint64_t boundary = shape_->closed() ? 0 : uint64_t{4} << j;
  return (3 * uint64_t{face_count(j)} + boundary) / 2;
}

FaceEdge GeodesicForest::unpack(uint32_t packed) const {
  if (packed == kNoNeighbour) return {};
  return {packed >> 2, static_cast<uint8_t>(packed & 3)};
}

FaceEdge GeodesicForest::across(int j, uint32_t face, int edge) const {
  assert(j >= 0 && j <= level_ && face < face_count(j) && edge >= 0 && edge < 3);
  if (j == 0) return shape_->across[face][edge];
  if (j < level_) return unpack(across_[j][3 * size_t{face} + edge]);
  // The finest level keeps no table: derive it from the parent's (base_shape.h).
  const uint32_t parent = face >> 2;
  return child_across(uint64_t{parent}, static_cast<int>(face & 3), edge,
                      [&](int e) { return across(j - 1, parent, e); });
}

// One step of the geodesic construction (paper, Figure 1): every face of level j splits into four,
// with the new vertices at the edge midpoints projected onto the sphere. The lower-numbered face
// of the two sharing an edge owns it, and the midpoints are numbered in the order of their owners
// and then of the owner's edges. Two passes over the faces, each split over the cores: count the
// edges every face owns (a prefix sum turns the counts into each face's first midpoint number),
// then make the midpoints and the children; a face finds the midpoint of an edge it does not own
// from the owner's first number and the edge's rank among the owner's edges.
void GeodesicForest::subdivide(int j) {
  const FlatVector<Triangle>& coarse = faces_[j];
  FlatVector<Triangle>& fine = faces_[j + 1];
  const size_t n = coarse.size();
  fine.resize(4 * n);
  const FlatVector<uint32_t>& nb = across_[j];
  auto owns = [&](size_t f, int e) {
    const uint32_t x = nb[3 * f + e];
    return x == kNoNeighbour || (x >> 2) > f;
  };
  FlatVector<uint8_t> owned(n);   // bit e: f owns its edge e
  FlatVector<uint32_t> first(n);  // the number of f's first midpoint
  parallel_for(n, [&](size_t begin, size_t end) {
    for (size_t f = begin; f < end; ++f) {
      owned[f] = static_cast<uint8_t>(owns(f, 0) | owns(f, 1) << 1 | owns(f, 2) << 2);
    }
  });
  uint32_t next = vertex_counts_[j];
  for (size_t f = 0; f < n; ++f) {
    first[f] = next;
    next += static_cast<uint32_t>(std::popcount(owned[f]));
  }
  auto midpoint = [&](size_t f, int e) {
    const unsigned below = owned[f] & ((1u << e) - 1);  // owned edges before e
    return first[f] + static_cast<uint32_t>(std::popcount(below));
  };
  positions_.resize(next);
  FlatVector<uint32_t>& origin = stencils_[j].origin;  // face << 2 | edge of each new vertex
  origin.resize(next - vertex_counts_[j]);
  parallel_for(n, [&](size_t begin, size_t end) {
    for (size_t f = begin; f < end; ++f) {
      const Triangle& a = coarse[f];
      uint32_t m[3];
      for (int e = 0; e < 3; ++e) {
        if (owned[f] >> e & 1) {
          m[e] = midpoint(f, e);
          positions_[m[e]] = edge_midpoint(positions_[a[(e + 1) % 3]], positions_[a[(e + 2) % 3]]);
          origin[m[e] - vertex_counts_[j]] = static_cast<uint32_t>(f << 2 | e);
        } else {
          const uint32_t x = nb[3 * f + e];
          m[e] = midpoint(x >> 2, static_cast<int>(x & 3));
        }
      }
      Triangle* child = &fine[4 * f];
      child[0] = {m[0], m[1], m[2]};
      child[1] = {a[0], m[2], m[1]};
      child[2] = {m[2], a[1], m[0]};
      child[3] = {m[1], m[0], a[2]};
    }
  });
  vertex_counts_.push_back(next);
  record_stencils(j);
}

void GeodesicForest::link_children(int j) {
  const FlatVector<uint32_t>& coarse = across_[j];
  FlatVector<uint32_t>& fine = across_[j + 1];
  const size_t n = faces_[j].size();
  fine.resize(12 * n);
  parallel_for(n, [&](size_t begin, size_t end) {
    for (size_t f = begin; f < end; ++f) {
      auto parent_across = [&](int e) { return unpack(coarse[3 * f + e]); };
      for (int c = 0; c < 4; ++c) {
        for (int e = 0; e < 3; ++e) {
          const FaceEdge fe = child_across(uint64_t{f}, c, e, parent_across);
          fine[3 * (4 * f + c) + e] =
              fe.valid() ? static_cast<uint32_t>(fe.face << 2 | fe.edge) : kNoNeighbour;
        }
      }
    }
  });
}

// Figure 5's sites for every vertex new at level j+1, from the level-j faces and neighbours.
void GeodesicForest::record_stencils(int j) {
  const FlatVector<Triangle>& faces = faces_[j];
  const FlatVector<uint32_t>& nb = across_[j];
  VertexStencils& s = stencils_[j];
  s.first_vertex = vertex_counts_[j];
  const size_t n = s.origin.size();
  for (auto* v : {&s.v1, &s.v2, &s.f1, &s.f2, &s.e1, &s.e2, &s.e3, &s.e4}) {
    v->resize(n);
  }
  // The corner of the face across edge k of face f, opposite that edge.
  auto far_corner = [&](uint32_t f, int k) {
    const uint32_t x = nb[3 * size_t{f} + k];
    return x == kNoNeighbour ? VertexStencils::kNone : faces[x >> 2][x & 3];
  };
  parallel_for(n, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const uint32_t f = s.origin[i] >> 2;
      const int e = static_cast<int>(s.origin[i] & 3);
      const Triangle& a = faces[f];
      s.v1[i] = a[(e + 1) % 3];
      s.v2[i] = a[(e + 2) % 3];
      s.f1[i] = a[e];
      s.e1[i] = far_corner(f, (e + 1) % 3);  // across (v2, f1)
      s.e2[i] = far_corner(f, (e + 2) % 3);  // across (f1, v1)
      const uint32_t b = nb[3 * size_t{f} + e];
      if (b == kNoNeighbour) {
        s.f2[i] = s.e3[i] = s.e4[i] = VertexStencils::kNone;
        continue;
      }
      const uint32_t g = b >> 2;
      const int eg = static_cast<int>(b & 3);
      s.f2[i] = faces[g][eg];
      // Face B holds v2 in slot eg+1 and v1 in slot eg+2 (shared edges run opposite ways).
      s.e3[i] = far_corner(g, (eg + 1) % 3);  // across (v1, f2)
      s.e4[i] = far_corner(g, (eg + 2) % 3);  // across (f2, v2)
    }
  });
}

size_t GeodesicForest::memory_bytes() const {
  size_t bytes = positions_.capacity() * sizeof(Vec3);
  for (const auto& f : faces_) bytes += f.capacity() * sizeof(Triangle);
  for (const auto& a : across_) bytes += a.capacity() * sizeof(uint32_t);
  for (const auto& s : stencils_) {
    for (const auto* v : {&s.v1, &s.v2, &s.f1, &s.f2, &s.e1, &s.e2, &s.e3, &s.e4, &s.origin}) {
      bytes += v->capacity() * sizeof(uint32_t);
    }
  }
  return bytes;
}

}  // namespace spherelet
