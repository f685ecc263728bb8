#pragma once

// Helpers shared by the sparse forest's tests (sparse_forest_test, sparse_transform_test,
// id_geometry_test, id_stencil_test, sparse_on_dense_test).

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <span>
#include <string>
#include <tuple>
#include <unordered_map>

#include "param_names.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/sparse_forest.h"

namespace spherelet::testing_sparse {

inline std::string bits(const Vec3& p) {
  std::string s(sizeof(Vec3), '\0');
  std::memcpy(s.data(), &p, sizeof(Vec3));
  return s;
}

// Dense vertex numbers by position: positions are the vertices' names in both forests.
inline std::unordered_map<std::string, uint32_t> dense_vertex_index(const GeodesicForest& dense) {
  std::unordered_map<std::string, uint32_t> index;
  const auto p = dense.positions();
  for (uint32_t v = 0; v < p.size(); ++v) index.emplace(bits(p[v]), v);
  return index;
}

inline void refine_completely(SparseForest& forest, int level) {
  for (int j = 0; j < level; ++j) {
    const uint32_t n = forest.triangle_count();
    for (uint32_t t = 0; t < n; ++t) {
      if (forest.id(t).level() == j) {
        ASSERT_TRUE(forest.refine(forest.id(t)));
      }
    }
  }
}

// Refines leaves picked uniformly among all triangles: deeper levels hold more of them, so the
// forest grows unevenly, some regions to `level`, others not at all.
inline void refine_randomly(SparseForest& forest, int level, int steps, unsigned seed) {
  std::mt19937 rng(seed);
  for (int s = 0; s < steps; ++s) {
    std::uniform_int_distribution<uint32_t> pick(0, forest.triangle_count() - 1);
    const uint32_t t = pick(rng);
    if (forest.id(t).level() < level) forest.refine(forest.id(t));
  }
}

inline double smooth_function(const Vec3& p) {
  return std::sin(3 * p.x) + p.y * p.z + 0.5 * std::exp(p.z);
}

using BasisShape = std::tuple<Basis, ShapeKind>;
inline std::string basis_shape_name(const ::testing::TestParamInfo<BasisShape>& info) {
  std::string name(basis_name(std::get<0>(info.param)));
  for (char& c : name) c = c == '-' ? '_' : c;
  return name + "_" + std::string(shape_name(std::get<1>(info.param)));
}

// The sparse coefficients in the dense layout, every absent one zero.
inline FlatVector<double> zero_extended(const SparseForest& sparse, Basis basis,
                                        std::span<const double> c, const GeodesicForest& dense) {
  const int level = dense.level();
  if (!is_face_basis(basis)) {
    FlatVector<double> out(dense.vertex_count(level), 0.0);
    const auto index = dense_vertex_index(dense);
    for (uint32_t v = 0; v < sparse.vertex_count(); ++v)
      out[index.at(bits(sparse.position(v)))] = c[v];
    return out;
  }
  FlatVector<double> out(dense.face_count(level), 0.0);
  for (uint32_t r = 0; r < sparse.shape().root_count(); ++r) out[r] = c[r];
  for (uint32_t t = 0; t < sparse.triangle_count(); ++t) {
    if (!sparse.subdivided(t)) continue;
    const TriangleId id = sparse.id(t);
    for (int m = 1; m <= 3; ++m) {
      out[dense.face_count(id.level()) + 3 * id.index() + m - 1] = c[sparse.child(t, m)];
    }
  }
  return out;
}

// Coefficients for the present slots; the central children's slots hold zero, as analysis
// leaves them.
inline FlatVector<double> random_coefficients(const SparseForest& sparse, Basis basis,
                                              unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const bool faces = is_face_basis(basis);
  FlatVector<double> c(faces ? sparse.triangle_count() : sparse.vertex_count(), 0.0);
  for (size_t i = 0; i < c.size(); ++i) {
    const bool central = faces && sparse.id(static_cast<uint32_t>(i)).level() > 0 &&
                         sparse.id(static_cast<uint32_t>(i))
                                 .child_position(sparse.id(static_cast<uint32_t>(i)).level()) == 0;
    c[i] = central ? 0.0 : u(rng);
  }
  return c;
}

}  // namespace spherelet::testing_sparse
