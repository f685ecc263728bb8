#include "spherelet/core/sparse_on_dense.h"

#include <algorithm>
#include <array>
#include <stdexcept>

#include "spherelet/core/face_transform.h"
#include "spherelet/core/prediction.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {

namespace {

void dense_predict(const PredictionStencil& p, double* c) {
  SitePrediction sp;
  sp.kind = p.kind;
  sp.count = p.sites;
  std::array<double, 8> value{};
  for (size_t i = 0; i < p.count; ++i) {
    for (int k = 0; k < p.sites; ++k) {
      value[k] = c[p.site[k][i]];
      sp.weight[k] = p.weight_of(k, i);
    }
    c[p.first_vertex + i] += predicted_value(sp, value);
  }
}

}  // namespace

FlatVector<double> synthesise_on_dense(const SparseTransform& t, std::span<const double> c,
                                       const GeodesicForest& dense) {
  const SparseForest& f = t.forest();
  if (dense.shape_kind() != f.shape_kind() || dense.level() < f.level()) {
    throw std::invalid_argument("the dense forest must be of the same shape and at least as deep");
  }
  if (c.size() < t.coefficient_count()) {
    throw std::invalid_argument("coefficient array shorter than the sparse forest's");
  }
  const int top = dense.level();
  if (!is_face_basis(t.basis())) {
    const VertexTransform dt(dense, t.basis(), t.lifting_integrals());
    // Dense numbers: the base vertices keep theirs; a midpoint is corner e of its owner's
    // central child (geodesic_forest.cpp's child 0 = {m0, m1, m2}).
    auto dense_index = [&](uint32_t v) -> uint32_t {
      if (f.vertex_level(v) == 0) return v;
      const IdEdge o = f.origin(v);
      return dense.faces(o.id.level() + 1)[4 * o.id.index()][o.edge];
    };
    FlatVector<double> out(dense.vertex_count(top), 0.0);
    for (uint32_t v = 0; v < f.vertex_count(); ++v) out[dense_index(v)] = c[v];
    for (int j = 0; j < top; ++j) {
      if (j < f.level() && is_lifted(t.basis())) {
        const auto& level = t.vertex_levels_[j];
        for (size_t i = 0; i < level.vertex.size(); ++i) {
          const double gamma = out[dense_index(level.vertex[i])];
          const uint32_t* site = level.site.data() + t.sites_ * i;
          out[dense_index(site[0])] -= level.lift[2 * i] * gamma;
          out[dense_index(site[1])] -= level.lift[2 * i + 1] * gamma;
        }
      }
      dense_predict(dt.prediction(j), out.data());
    }
    return out;
  }
  const FaceTransform dt(dense, t.basis());
  std::vector<FlatVector<double>> area(top + 1);
  area[top] = face_areas(dense, top);
  for (int j = top - 1; j >= 0; --j) {
    area[j].resize(dense.face_count(j));
    const double* a = area[j + 1].data();
    for (size_t k = 0; k < area[j].size(); ++k) {
      area[j][k] = a[4 * k] + a[4 * k + 1] + a[4 * k + 2] + a[4 * k + 3];
    }
  }
  FlatVector<double> out(dense.face_count(top), 0.0);
  for (uint32_t r = 0; r < f.shape().root_count(); ++r) out[r] = c[r];
  for (uint32_t k = 0; k < f.triangle_count(); ++k) {
    if (!f.subdivided(k)) continue;
    const TriangleId id = f.id(k);
    const size_t base = dense.face_count(id.level()) + 3 * id.index();
    for (int m = 1; m <= 3; ++m) out[base + m - 1] = c[f.child(k, m)];
  }
  FlatVector<double> lambda(dense.face_count(top > 0 ? top - 1 : 0));
  for (int j = 0; j < top; ++j) {
    const uint32_t n = dense.face_count(j);
    if (is_lifted(t.basis())) {
      for (uint32_t face = 0; face < n; ++face) {
        const auto k = f.find(TriangleId::from_index(j, face));
        const bool present = k && f.subdivided(*k);
        const auto s = present ? t.face_lifting_weights(*k) : dt.lifting_weights(j, face);
        const auto sites = dt.lifting_sites(j, face);
        const double own = out[face];
        const double d1 = out[sites[1]] - own, d2 = out[sites[2]] - own, d3 = out[sites[3]] - own;
        double* g = out.data() + n + 3 * size_t{face};
        g[0] += s[0] * d1 + s[1] * d2 + s[2] * d3;
        g[1] += s[3] * d1 + s[4] * d2 + s[5] * d3;
        g[2] += s[6] * d1 + s[7] * d2 + s[8] * d3;
      }
    }
    std::copy_n(out.begin(), n, lambda.begin());
    const double* a = area[j + 1].data();
    for (uint32_t face = 0; face < n; ++face) {
      const double l = lambda[face];
      const double* gamma = out.data() + n + 3 * size_t{face};
      const double c1 = l + 2 * gamma[0], c2 = l + 2 * gamma[1], c3 = l + 2 * gamma[2];
      const double* w = a + 4 * size_t{face};
      const double c0 =
          ((w[0] + w[1] + w[2] + w[3]) * l - (w[1] * c1 + w[2] * c2 + w[3] * c3)) / w[0];
      double* child = out.data() + 4 * size_t{face};
      child[0] = c0;
      child[1] = c1;
      child[2] = c2;
      child[3] = c3;
    }
  }
  return out;
}

}  // namespace spherelet
