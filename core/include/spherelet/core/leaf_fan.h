#pragma once

// How a leaf of a sparse forest is drawn: flat pieces fanned through the hanging vertices that
// finer neighbours put on its edges, so that neighbouring leaves of different levels share every
// vertex on their common edge and the surface has no crack (the restricted quadtrees of section
// 4.1 keep that to one vertex an edge). One rule for the web client's mesh, its elevation(), and
// the source refinement's oracle (source_refinement.h), so that the bound the builder measures is
// on the triangles the client draws.
//
// An edge with a drawn midpoint is split at it; the pieces are split again along the parts of the
// leaf's edges they keep (a deeper neighbour's vertices), never inside the leaf:
// - three midpoints: the leaf's own four children (base_shape.h's order);
// - one, on edge e: two pieces from the opposite corner v[e];
// - two, edge e unsplit: the corner v[e] that sees both split edges cuts off a corner piece and
//   the remaining quadrilateral is split along its diagonal from the midpoint on edge (v[e],
//   v[e+1]).

#include <array>
#include <cstdint>
#include <optional>

namespace spherelet {

// Leaves' edges as a mask: bit e for edge e (opposite corner e).
inline constexpr unsigned kAllLeafEdges = 0b111;

// Calls emit(a, b, c) for each flat piece of the leaf with corners (a, b, c), in the leaf's
// orientation. `midpoint(x, y)` returns the drawn vertex at the midpoint of edge x-y, if any; only
// the edges in `edges` (the leaf's own boundary) are looked at.
template <typename Midpoint, typename Emit>
void fan_leaf(uint32_t a, uint32_t b, uint32_t c, unsigned edges, const Midpoint& midpoint,
              Emit& emit) {
  const std::array<uint32_t, 3> v = {a, b, c};
  std::array<uint32_t, 3> m{};
  std::array<bool, 3> has{};
  int count = 0;
  for (int e = 0; e < 3; ++e) {
    if (!(edges & (1u << e))) continue;
    if (const std::optional<uint32_t> mid = midpoint(v[(e + 1) % 3], v[(e + 2) % 3])) {
      m[e] = *mid;
      has[e] = true;
      ++count;
    }
  }
  if (count == 0) {
    emit(a, b, c);
    return;
  }
  if (count == 3) {
    fan_leaf(v[0], m[2], m[1], 0b110, midpoint,
             emit);  // child 1: its edges 1 and 2 halve the leaf's
    fan_leaf(m[2], v[1], m[0], 0b101, midpoint, emit);  // child 2
    fan_leaf(m[1], m[0], v[2], 0b011, midpoint, emit);  // child 3
    fan_leaf(m[0], m[1], m[2], 0, midpoint, emit);      // child 0, inside the leaf
    return;
  }
  if (count == 1) {
    const int e = has[0] ? 0 : has[1] ? 1 : 2;
    const uint32_t p = v[e], q = v[(e + 1) % 3], r = v[(e + 2) % 3];
    fan_leaf(p, q, m[e], 0b001, midpoint, emit);
    fan_leaf(p, m[e], r, 0b001, midpoint, emit);
    return;
  }
  // Two: edge e has no midpoint; corner p = v[e] sees the two split edges.
  const int e = !has[0] ? 0 : !has[1] ? 1 : 2;
  const uint32_t p = v[e], q = v[(e + 1) % 3], r = v[(e + 2) % 3];
  const uint32_t on_pq = m[(e + 2) % 3], on_rp = m[(e + 1) % 3];
  fan_leaf(p, on_pq, on_rp, 0b110, midpoint, emit);
  fan_leaf(on_pq, q, r, 0b100, midpoint, emit);
  fan_leaf(on_pq, r, on_rp, 0b001, midpoint, emit);
}

}  // namespace spherelet
