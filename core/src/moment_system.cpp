#include "spherelet/core/moment_system.h"

#include <Eigen/Dense>
#include <cmath>

namespace spherelet {
namespace {

// Directions of the moment system weaker than this, relative to the strongest, count as absent.
constexpr double kRankTolerance = 1e-4;

// An orthonormal basis of the weights that sum to zero (columns orthogonal to (1, 1, 1, 1)).
Eigen::Matrix<double, 4, 3> zero_sum_basis() {
  Eigen::Matrix<double, 4, 3> n;
  n << 0.5, 0.5, 0.5,   //
      -0.5, 0.5, -0.5,  //
      0.5, -0.5, -0.5,  //
      -0.5, -0.5, 0.5;
  return n;
}

// The minimum-norm least-squares solution of m t = r, where m has rank <= 2 (its rows sum to
// zero). Fast path: the two strongest rows, scaled, through their 2 x 2 Gram matrix; when those
// are (nearly) dependent, a complete orthogonal decomposition that reveals the rank.
Eigen::Vector3d min_norm_solve(const Eigen::Matrix3d& m, const Eigen::Vector3d& r) {
  Eigen::Vector3d norms = m.rowwise().norm();
  // Moments are of order one: differences this small are round-off, the sites coincide in every
  // moment (a symmetric base shape's roots) and only the constant can be reproduced. Real
  // differences are of the order of the squared edge length, 1e-7 even at level 12.
  constexpr double kNoise = 1e-12;
  if (norms.maxCoeff() < kNoise) return Eigen::Vector3d::Zero();
  int dropped;
  norms.minCoeff(&dropped);
  Eigen::Matrix<double, 2, 3> a;
  Eigen::Vector2d b;
  for (int i = 0, row = 0; i < 3; ++i) {
    if (i == dropped) continue;
    const double scale = norms(i) > kNoise ? 1 / norms(i) : 0;
    a.row(row) = m.row(i) * scale;
    b(row) = r(i) * scale;
    ++row;
  }
  // With unit rows the Gram determinant is sin^2 of the angle between them: the same rank
  // criterion as the fallback's, squared.
  const Eigen::Matrix2d gram = a * a.transpose();
  const double det = gram.determinant();
  if (det > kRankTolerance * kRankTolerance) {
    return a.transpose() * gram.inverse() * b;
  }
  // The threshold must be set before the decomposition: it decides the rank that compute() finds.
  Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix3d> cod;
  cod.setThreshold(kRankTolerance);
  cod.compute(m);
  return cod.solve(r);
}

}  // namespace

std::array<double, 4> min_norm_moment_weights(const std::array<MomentColumn, 4>& d, double r0,
                                              const MomentColumn& r) {
  // Every solution is s = r0/4 (1,1,1,1) + N t with N spanning the zero-sum weights, so the
  // constant is reproduced exactly, and |s|^2 = r0^2/4 + |t|^2: the minimum-norm s has the
  // minimum-norm t. The squares then fix t (in the least-squares sense where a symmetric base
  // shape makes them unattainable, e.g. the octahedron's level-0 faces, whose moments coincide).
  Eigen::Matrix<double, 3, 4> dm;
  for (int k = 0; k < 4; ++k) dm.col(k) << d[k][0], d[k][1], d[k][2];
  const Eigen::Vector4d s0 = Eigen::Vector4d::Constant(r0 / 4);
  const Eigen::Matrix<double, 4, 3> n = zero_sum_basis();
  const Eigen::Vector3d rhs = Eigen::Vector3d(r[0], r[1], r[2]) - dm * s0;
  const Eigen::Vector3d t = min_norm_solve(dm * n, rhs);
  const Eigen::Vector4d s = s0 + n * t;
  return {s(0), s(1), s(2), s(3)};
}

}  // namespace spherelet
