#include "spherelet/core/id_stencil.h"

#include <algorithm>
#include <cassert>

namespace spherelet {

EdgeStencil edge_stencil(const BaseShape& shape, TriangleId face, int edge) {
  assert(belongs_to(shape, face) && edge >= 0 && edge <= 2);
  return edge_stencil_with(face, edge,
                           [&](TriangleId f, int k) { return edge_neighbour(shape, f, k); });
}

SitePrediction site_prediction(Predictor kind, const EdgeStencil& s,
                               const std::array<Vec3, 8>& position) {
  unsigned present = 0;
  for (int k = 0; k < 8; ++k) present |= s.site[k].valid() ? 1u << k : 0u;
  return site_prediction(kind, present, position);
}

SitePrediction site_prediction(Predictor kind, unsigned present,
                               const std::array<Vec3, 8>& position) {
  SitePrediction p;
  p.kind = kind;
  auto has = [&](int k) { return (present >> k & 1) != 0; };
  switch (kind) {
    case Predictor::kLazy:
      break;
    case Predictor::kLinear:
      p.count = 2;
      p.raw = {0, 1};
      p.weight = {0.5, 0.5};
      break;
    case Predictor::kButterfly: {
      // Section 4.2: missing faces are reflected across the boundary (vertex_transform.cpp).
      p.count = 8;
      const bool no_b = !has(3);
      const uint8_t e1 = has(4) ? 4 : 0, e2 = has(5) ? 5 : 1;
      const uint8_t e3 = has(6) ? 6 : (no_b ? e2 : 1), e4 = has(7) ? 7 : (no_b ? e1 : 0);
      p.raw = {0, 1, 2, static_cast<uint8_t>(no_b ? 2 : 3), e1, e2, e3, e4};
      p.weight = kButterflyWeights;
      break;
    }
    case Predictor::kQuadratic: {
      // Section 4.2: a missing f2 is replaced by the further neighbour e1.
      p.count = 4;
      p.raw = {0, 1, 2, static_cast<uint8_t>(has(3) ? 3 : 4)};
      const Vec3 m = normalized(position[0] + position[1]);
      const auto w = quadratic_weights(
          m, {position[p.raw[0]], position[p.raw[1]], position[p.raw[2]], position[p.raw[3]]});
      std::copy(w.begin(), w.end(), p.weight.begin());
      break;
    }
  }
  return p;
}

IdEdge edge_owner(const BaseShape& shape, TriangleId face, int edge) {
  assert(belongs_to(shape, face) && edge >= 0 && edge <= 2);
  return edge_owner_with(face, edge,
                         [&](TriangleId f, int k) { return edge_neighbour(shape, f, k); });
}

std::array<TriangleId, 3> face_aunts(const BaseShape& shape, TriangleId f) {
  std::array<TriangleId, 3> aunt{};
  int missing = -1;
  for (int e = 0; e < 3; ++e) {
    if (const auto n = edge_neighbour(shape, f, e)) {
      aunt[e] = n->id;
    } else {
      missing = e;
    }
  }
  if (missing < 0) return aunt;
  // Section 4.2: the first neighbour of the other aunts that is neither f nor an aunt.
  for (int k = 1; k <= 2; ++k) {
    const TriangleId other = aunt[(missing + k) % 3];
    for (int e = 0; e < 3; ++e) {
      const auto g = edge_neighbour(shape, other, e);
      if (g && g->id != f && g->id != aunt[(missing + 1) % 3] && g->id != aunt[(missing + 2) % 3]) {
        aunt[missing] = g->id;
        return aunt;
      }
    }
  }
  assert(false && "a hemisphere face always has a further neighbour");
  return aunt;
}

}  // namespace spherelet
