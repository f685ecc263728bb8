#include "spherelet/core/sparse_on_dense.h"

#include <gtest/gtest.h>

#include "sparse_fixtures.h"
#include "spherelet/core/quadrature.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {
namespace {

using namespace testing_sparse;

class SparseOnDenseOnShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, SparseOnDenseOnShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

TEST_P(SparseOnDenseOnShape, OnADenseForestTheExpansionAgreesWithSparseSynthesis) {
  const int level = 5;
  const GeodesicForest dense(GetParam(), level);
  for (Basis b : {Basis::kLiftedButterfly, Basis::kLiftedQuadratic, Basis::kLiftedBioHaar}) {
    SparseForest sparse(GetParam(), restriction_for(b));
    refine_randomly(sparse, 4, 80, 6);
    const SparseTransform st(sparse, b);  // local quadrature: not the dense filters
    FlatVector<double> c = random_coefficients(sparse, b, 3);
    const FlatVector<double> on_dense = synthesise_on_dense(st, c, dense);
    st.synthesise(c);
    if (!is_face_basis(b)) {
      const auto index = dense_vertex_index(dense);
      for (uint32_t v = 0; v < sparse.vertex_count(); ++v) {
        ASSERT_NEAR(c[v], on_dense[index.at(bits(sparse.position(v)))], 1e-12) << basis_name(b);
      }
      continue;
    }
    // A leaf's lambda is the average of the dense values inside it.
    const FlatVector<double> area = face_areas(dense, level);
    for (uint32_t t = 0; t < sparse.triangle_count(); ++t) {
      const TriangleId id = sparse.id(t);
      const uint64_t first = id.range_min(level).index(), last = id.range_max(level).index();
      double sum = 0, a = 0;
      for (uint64_t k = first; k <= last; ++k) {
        sum += area[k] * on_dense[k];
        a += area[k];
      }
      ASSERT_NEAR(c[t], sum / a, 1e-12 * std::max(1.0, std::abs(c[t])))
          << basis_name(b) << " " << id.to_string();
    }
  }
}

}  // namespace
}  // namespace spherelet
