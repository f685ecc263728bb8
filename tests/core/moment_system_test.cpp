#include "spherelet/core/moment_system.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "spherelet/core/vec3.h"

namespace spherelet {
namespace {

MomentColumn square_difference(const Vec3& p, const Vec3& m) {
  return {p.x * p.x - m.x * m.x, p.y * p.y - m.y * m.y, p.z * p.z - m.z * m.z};
}

// Four points around m at distance ~h, as in a Quadratic stencil (v1, v2, f1, f2).
std::array<Vec3, 4> stencil_around(const Vec3& m, double h, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  const Vec3 t1 = normalized(cross(m, Vec3{n(rng), n(rng), n(rng)}));
  const Vec3 t2 = cross(m, t1);
  return {normalized(m + t1 * h), normalized(m - t1 * h), normalized(m + t2 * h),
          normalized(m - t2 * (1.1 * h))};
}

// The reference: the paper's full 4 x 4 system in raw moments, solved for minimum norm by a
// complete orthogonal decomposition.
Eigen::Vector4d reference_solution(const std::array<Vec3, 4>& p, const Vec3& m) {
  Eigen::Matrix4d a;
  Eigen::Vector4d b(1, m.x * m.x, m.y * m.y, m.z * m.z);
  for (int k = 0; k < 4; ++k) a.col(k) << 1, p[k].x * p[k].x, p[k].y * p[k].y, p[k].z * p[k].z;
  Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix4d> cod;
  cod.setThreshold(1e-9);
  cod.compute(a);
  return cod.solve(b);
}

TEST(MinNormMomentWeights, ReproducesTheMomentsAndMatchesTheMinimumNormReference) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 m = normalized({n(rng), n(rng), n(rng)});
    const auto p = stencil_around(m, 0.3, rng);
    std::array<MomentColumn, 4> d;
    for (int k = 0; k < 4; ++k) d[k] = square_difference(p[k], m);
    const auto s = min_norm_moment_weights(d, 1.0, {0, 0, 0});
    EXPECT_NEAR(s[0] + s[1] + s[2] + s[3], 1.0, 1e-13);
    double rx = 0, ry = 0, rz = 0;
    for (int k = 0; k < 4; ++k) {
      rx += s[k] * p[k].x * p[k].x;
      ry += s[k] * p[k].y * p[k].y;
      rz += s[k] * p[k].z * p[k].z;
    }
    EXPECT_NEAR(rx, m.x * m.x, 1e-13);
    EXPECT_NEAR(ry, m.y * m.y, 1e-13);
    EXPECT_NEAR(rz, m.z * m.z, 1e-13);
    const Eigen::Vector4d ref = reference_solution(p, m);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(s[k], ref(k), 1e-9) << "trial " << trial;
  }
}

TEST(MinNormMomentWeights, StaysAccurateForTinyStencilsOfDeepLevels) {
  // At level 12 of the icosahedron neighbours are ~5e-4 rad apart; raw moments then agree to
  // seven digits, which is where the difference form earns its keep.
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 m = normalized({n(rng), n(rng), n(rng)});
    const auto p = stencil_around(m, 5e-4, rng);
    std::array<MomentColumn, 4> d;
    for (int k = 0; k < 4; ++k) d[k] = square_difference(p[k], m);
    const auto s = min_norm_moment_weights(d, 1.0, {0, 0, 0});
    double r[3] = {0, 0, 0};
    for (int k = 0; k < 4; ++k) {
      for (int i = 0; i < 3; ++i) r[i] += s[k] * d[k][i];
    }
    for (double ri : r) EXPECT_NEAR(ri, 0.0, 1e-15);
    EXPECT_NEAR(s[0] + s[1] + s[2] + s[3], 1.0, 1e-12);
    for (double sk : s) EXPECT_LT(std::abs(sk), 10.0);  // bounded weights, not a blow-up
  }
}

TEST(MinNormMomentWeights, CoincidingMomentsLeaveOnlyTheConstant) {
  // All four sites with the same moments (a symmetric shape's roots): the squares cannot be
  // matched; the constant is, by the equal weights of minimum norm.
  const std::array<MomentColumn, 4> d{};
  const auto s = min_norm_moment_weights(d, 1.0, {0.1, -0.05, -0.05});
  for (double sk : s) EXPECT_DOUBLE_EQ(sk, 0.25);
}

TEST(MinNormMomentWeights, RankOneSystemsGiveTheMinimumNormLeastSquaresSolution) {
  // Two sites share their moments with the reference, the other two are proportional: one
  // direction only. The answer must be the pseudo-inverse's, with the constant row exact.
  const std::array<MomentColumn, 4> d = {MomentColumn{0, 0, 0}, MomentColumn{0, 0, 0},
                                         MomentColumn{0.02, -0.01, -0.01},
                                         MomentColumn{-0.04, 0.02, 0.02}};
  const MomentColumn r = {0.01, 0.0, -0.01};
  const auto s = min_norm_moment_weights(d, 0.0, r);
  EXPECT_NEAR(s[0] + s[1] + s[2] + s[3], 0.0, 1e-15);
  // Reference: minimise |s| over the least-squares solutions of [1; D] s = [0; r] with the
  // constant row weighted so heavily that it holds.
  Eigen::Matrix4d a;
  for (int k = 0; k < 4; ++k) a.col(k) << 1e6, d[k][0], d[k][1], d[k][2];
  const Eigen::Vector4d b(0, r[0], r[1], r[2]);
  const Eigen::Vector4d ref =
      a.jacobiSvd(Eigen::ComputeFullU | Eigen::ComputeFullV).setThreshold(1e-12).solve(b);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(s[k], ref(k), 1e-9);
}

TEST(MinNormMomentWeights, AnyOtherSolutionHasALargerNorm) {
  std::mt19937 rng(3);
  const Vec3 m = normalized({0.3, -0.5, 0.8});
  const auto p = stencil_around(m, 0.2, rng);
  std::array<MomentColumn, 4> d;
  for (int k = 0; k < 4; ++k) d[k] = square_difference(p[k], m);
  const auto s = min_norm_moment_weights(d, 1.0, {0, 0, 0});
  // The null space of [1; D]: perturbing along it keeps the equations and must grow the norm.
  Eigen::Matrix4d a;
  for (int k = 0; k < 4; ++k) a.col(k) << 1, d[k][0], d[k][1], d[k][2];
  Eigen::FullPivLU<Eigen::Matrix4d> lu(a);
  lu.setThreshold(1e-10);
  const Eigen::MatrixXd null = lu.kernel();
  ASSERT_EQ(null.cols(), 1);
  const Eigen::Vector4d sv(s[0], s[1], s[2], s[3]);
  for (double t : {-0.1, 0.01, 0.1}) EXPECT_GT((sv + t * null.col(0)).norm(), sv.norm());
}

}  // namespace
}  // namespace spherelet
