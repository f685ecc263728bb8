#include "spherelet/core/id_stencil.h"

#include <gtest/gtest.h>

#include "sparse_fixtures.h"
#include "spherelet/core/face_transform.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {
namespace {

using namespace testing_sparse;

class IdStencilOnShape : public ::testing::TestWithParam<ShapeKind> {};
INSTANTIATE_TEST_SUITE_P(Shapes, IdStencilOnShape, ::testing::ValuesIn(all_shapes()),
                         testing_names::shape_param_name);

TEST_P(IdStencilOnShape, EdgeStencilsAreTheDenseStencils) {
  const int level = 3;
  const GeodesicForest dense(GetParam(), level);
  const BaseShape& shape = dense.shape();
  const auto pos = dense.positions();
  for (int j = 0; j < level; ++j) {
    const VertexStencils& s = dense.stencils(j);
    const std::array<const FlatVector<uint32_t>*, 8> raw = {&s.v1, &s.v2, &s.f1, &s.f2,
                                                            &s.e1, &s.e2, &s.e3, &s.e4};
    for (size_t i = 0; i < s.size(); ++i) {
      const EdgeStencil e = edge_stencil(shape, TriangleId::from_index(j, s.origin[i] >> 2),
                                         static_cast<int>(s.origin[i] & 3));
      for (int k = 0; k < 8; ++k) {
        const uint32_t want = (*raw[k])[i];
        ASSERT_EQ(e.site[k].valid(), want != VertexStencils::kNone) << "site " << k;
        if (!e.site[k].valid()) continue;
        const auto corners = triangle_vertices(shape, e.site[k].face);
        EXPECT_EQ(bits((*corners)[e.site[k].slot]), bits(pos[want])) << "site " << k;
      }
    }
  }
}

TEST_P(IdStencilOnShape, SitePredictionsAreTheDenseOnesToTheBit) {
  const int level = 3;
  const GeodesicForest dense(GetParam(), level);
  const auto pos = dense.positions();
  for (Basis b : {Basis::kLinear, Basis::kQuadratic, Basis::kButterfly}) {
    const VertexTransform t(dense, b);
    for (int j = 0; j < level; ++j) {
      const PredictionStencil& p = t.prediction(j);
      const VertexStencils& s = dense.stencils(j);
      for (size_t i = 0; i < p.count; ++i) {
        const EdgeStencil e =
            edge_stencil(dense.shape(), TriangleId::from_index(j, s.origin[i] >> 2),
                         static_cast<int>(s.origin[i] & 3));
        std::array<Vec3, 8> at{};
        for (int k = 0; k < 8; ++k) {
          if (e.site[k].valid())
            at[k] = (*triangle_vertices(dense.shape(), e.site[k].face))[e.site[k].slot];
        }
        const SitePrediction sp = site_prediction(predictor(b), e, at);
        ASSERT_EQ(sp.count, p.sites);
        for (int k = 0; k < sp.count; ++k) {
          EXPECT_EQ(bits(at[sp.raw[k]]), bits(pos[p.site[k][i]])) << basis_name(b) << " site " << k;
          EXPECT_EQ(sp.weight[k], p.weight_of(k, i)) << basis_name(b) << " site " << k;
        }
      }
    }
  }
}

TEST_P(IdStencilOnShape, FaceAuntsAreTheDenseLiftingSites) {
  const int level = 3;
  const GeodesicForest dense(GetParam(), level);
  const FaceTransform t(dense, Basis::kLiftedBioHaar);
  for (int j = 0; j < level; ++j) {
    for (uint32_t f = 0; f < dense.face_count(j); ++f) {
      const auto aunts = face_aunts(dense.shape(), TriangleId::from_index(j, f));
      const auto sites = t.lifting_sites(j, f);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(aunts[k].index(), sites[k + 1]);
    }
  }
}

}  // namespace
}  // namespace spherelet
