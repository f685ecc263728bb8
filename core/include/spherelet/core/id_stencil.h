#pragma once

// Stencils from triangle ids (section 3.4, Figure 5; section 4.2 on the hemisphere's boundary):
// the sites that predict the vertex new on an edge, the prediction those sites give, which face
// owns an edge's midpoint, and the aunts of lifted Bio-Haar. The same stencils as the dense
// forest's tables (geodesic_forest.h), for sparse forests and clients that hold only ids.

#include <array>
#include <optional>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/id_geometry.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/prediction.h"
#include "spherelet/core/triangle_id.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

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

// `position[k]` is the position of the stencil's site k (read for present sites only; Quadratic
// solves its weights from them, section 3.4). The result's sites are after the hemisphere's
// boundary rules (section 4.2, as vertex_transform.cpp applies them).
SitePrediction site_prediction(Predictor kind, const EdgeStencil& s,
                               const std::array<Vec3, 8>& position);
// The same from which of the eight sites are present (bit k: site k), for callers that name
// sites otherwise (lifting_integrals.cpp's virtual level, by vertex number).
SitePrediction site_prediction(Predictor kind, unsigned present,
                               const std::array<Vec3, 8>& position);

// The face that owns the midpoint of edge `edge` of `face` (patch_layout.h's rule, also the dense
// forest's numbering): the lower-numbered of the two faces sharing the edge, or `face` itself on
// the hemisphere's rim. `across(id, e)` returns edge_neighbour(shape, id, e).
template <typename Across>
IdEdge edge_owner_with(TriangleId face, int edge, Across across) {
  const std::optional<IdEdge> b = across(face, edge);
  if (b && b->id.index() < face.index()) return *b;
  return {face, edge};
}
// REQUIRES: belongs_to(shape, face), 0 <= edge <= 2.
IdEdge edge_owner(const BaseShape& shape, TriangleId face, int edge);

// The faces whose lambdas lift the gammas of face f in lifted Bio-Haar besides f itself (section
// 3.6): its three aunts, on the hemisphere with a missing one replaced as face_transform.cpp does.
// REQUIRES: belongs_to(shape, f).
std::array<TriangleId, 3> face_aunts(const BaseShape& shape, TriangleId f);

}  // namespace spherelet
