#pragma once

// The base shapes the geodesic sphere starts from (paper, section 3.7 and 4.2): tetrahedron (4
// roots), octahedron (8), icosahedron (20) and the hemisphere (the octahedron's 4 northern faces).
//
// Conventions used by every level of the forest, fixed here once:
// - Faces list their vertices counter-clockwise seen from outside the sphere.
// - Edge e of a face is the edge opposite its vertex e: edge 0 = (v1, v2), edge 1 = (v2, v0),
//   edge 2 = (v0, v1) (paper, section 4: "naming edges after their opposite vertex").
// - Child c >= 1 keeps the parent's vertex c - 1 in the same slot; child 0 is the central one
//   (paper, section 4: "children after the vertex they retain").

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "spherelet/core/vec3.h"

namespace spherelet {

enum class ShapeKind : uint8_t { kTetrahedron, kOctahedron, kIcosahedron, kHemisphere };

using Triangle = std::array<uint32_t, 3>;

// A face and one of its edges; `face == kNoFace` across the hemisphere's boundary.
// Face numbers are 64-bit so that the same type names faces of a dense level and of a deep
// triangle id (level 29 has 20 * 4^29 faces).
struct FaceEdge {
  static constexpr uint64_t kNoFace = UINT64_MAX;
  uint64_t face = kNoFace;
  uint8_t edge = 0;

  constexpr bool valid() const { return face != kNoFace; }
  constexpr bool operator==(const FaceEdge&) const = default;
};

struct BaseShape {
  ShapeKind kind;
  std::vector<Vec3> vertices;   // unit vectors
  std::vector<Triangle> faces;  // counter-clockwise from outside
  std::vector<std::array<FaceEdge, 3>>
      across;  // across[f][e]: the face on the other side of edge e

  uint32_t root_count() const { return static_cast<uint32_t>(faces.size()); }
  bool closed() const { return kind != ShapeKind::kHemisphere; }
  // The area the roots cover: 4 pi for the closed shapes, 2 pi for the hemisphere.
  double total_area() const;
};

// The shape, built once and kept for the life of the program.
const BaseShape& base_shape(ShapeKind kind);

// Command-line names (docs/design.md, "Bases"): tetrahedron, octahedron, icosahedron, hemisphere.
std::string_view shape_name(ShapeKind kind);
std::optional<ShapeKind> parse_shape(std::string_view name);
std::span<const ShapeKind> all_shapes();

// The neighbour of child `child` of face `parent` across the child's edge `edge`, derived from
// the parent's neighbour `parent_across[e]` (the rules follow from the naming conventions above;
// see geodesic_forest.cpp). Used for every level of the forest and by triangle ids.
// `parent_neighbour(e)` must return the parent's FaceEdge across its edge e.
template <typename ParentAcross>
constexpr FaceEdge child_across(uint64_t parent, int child, int edge,
                                ParentAcross parent_neighbour) {
  const auto e = static_cast<uint8_t>(edge);
  if (child == 0) return {4 * parent + e + 1, e};  // the central child borders children 1..3
  const int kept = child - 1;                      // the parent vertex this child keeps
  if (edge == kept) return {4 * parent, e};        // the edge facing the central child
  // The child's edge lies on the parent's edge of the same number. Two faces traverse a shared
  // edge in opposite directions, so the parent's vertex `kept` sits in the neighbour's slot s.
  const FaceEdge g = parent_neighbour(edge);
  if (!g.valid()) return g;
  const int s = (kept == (edge + 1) % 3) ? (g.edge + 2) % 3 : (g.edge + 1) % 3;
  return {4 * g.face + static_cast<uint64_t>(s) + 1, g.edge};
}

}  // namespace spherelet
