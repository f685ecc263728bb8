#include "spherelet/core/face_transform.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "spherelet/core/moment_system.h"
#include "spherelet/core/quadrature.h"

namespace spherelet {

FaceTransform::FaceTransform(const GeodesicForest& forest, Basis basis)
    : WaveletTransform(forest, basis, LiftingIntegrals::kFinest) {
  assert(is_face_basis(basis));
  const int top = forest.level();
  area_.resize(top + 1);
  area_[top] = face_areas(forest, top);
  // Coarser areas as sums of the children's, so that the weights a_i / a sum to one.
  for (int j = top - 1; j >= 0; --j) {
    area_[j].resize(forest.face_count(j));
    const double* child = area_[j + 1].data();
    for (size_t f = 0; f < area_[j].size(); ++f) {
      area_[j][f] = child[4 * f] + child[4 * f + 1] + child[4 * f + 2] + child[4 * f + 3];
    }
  }
  if (is_lifted(basis)) build_lifting();
}

namespace {

// The aunt across edge e of face f, or, across the hemisphere's boundary, a further neighbour: the
// first neighbour of the other aunts that is neither f nor an aunt already (section 4.2).
std::array<uint32_t, 3> find_aunts(const GeodesicForest& forest, int j, uint32_t f) {
  std::array<uint32_t, 3> aunt{};
  int missing = -1;
  for (int e = 0; e < 3; ++e) {
    const FaceEdge fe = forest.across(j, f, e);
    if (fe.valid()) {
      aunt[e] = static_cast<uint32_t>(fe.face);
    } else {
      missing = e;
    }
  }
  if (missing < 0) return aunt;
  for (int k = 1; k <= 2; ++k) {
    const uint32_t other = aunt[(missing + k) % 3];
    for (int e = 0; e < 3; ++e) {
      const FaceEdge fe = forest.across(j, other, e);
      if (!fe.valid()) continue;
      const auto g = static_cast<uint32_t>(fe.face);
      if (g != f && g != aunt[(missing + 1) % 3] && g != aunt[(missing + 2) % 3]) {
        aunt[missing] = g;
        return aunt;
      }
    }
  }
  assert(false && "a hemisphere face always has a further neighbour");
  return aunt;
}

}  // namespace

// Moments <phi~_{j,k}, P> for P = x^2, y^2, z^2: face-rule averages at the finest level, coarsened
// as area-weighted averages (the dual scaling functions' refinement relation).
void FaceTransform::build_lifting() {
  const int top = forest().level();
  aunts_.resize(top);
  lift_.resize(top);
  auto fine = face_square_moments(forest(), top);
  for (int j = top - 1; j >= 0; --j) {
    const uint32_t n = forest().face_count(j);
    FlatVector<std::array<double, 3>> coarse(n);
    const double* a = area_[j + 1].data();
    for (uint32_t f = 0; f < n; ++f) {
      for (int i = 0; i < 3; ++i) {
        double sum = 0;
        for (int c = 0; c < 4; ++c) sum += a[4 * f + c] * fine[4 * f + c][i];
        coarse[f][i] = sum / area_[j][f];
      }
    }
    aunts_[j].resize(n);
    lift_[j].resize(n);
    for (uint32_t f = 0; f < n; ++f) {
      aunts_[j][f] = find_aunts(forest(), j, f);
      const auto sites = lifting_sites(j, f);
      std::array<MomentColumn, 4> d;
      for (int k = 0; k < 4; ++k) {
        for (int i = 0; i < 3; ++i) d[k][i] = coarse[sites[k]][i] - coarse[f][i];
      }
      for (int m = 1; m <= 3; ++m) {
        MomentColumn r;
        for (int i = 0; i < 3; ++i) r[i] = 0.5 * (fine[4 * f + m][i] - coarse[f][i]);
        const auto s = min_norm_moment_weights(d, 0.0, r);
        std::copy(s.begin() + 1, s.end(), lift_[j][f].begin() + 3 * (m - 1));
      }
    }
    fine = std::move(coarse);
  }
}

std::array<uint32_t, 4> FaceTransform::lifting_sites(int j, uint32_t f) const {
  const auto& a = aunts_[j][f];
  return {f, a[0], a[1], a[2]};
}

std::span<const double, 9> FaceTransform::lifting_weights(int j, uint32_t f) const {
  return std::span<const double, 9>(lift_[j][f]);
}

// gamma_{j,m} -= (sign +1) or += (sign -1) sum_k s~_{j,k,m} lambda_{j,k}; lambda_j is c's prefix.
// With s~_* = -(s~_1 + s~_2 + s~_3) the sum is sum_{k=1..3} s~_k (lambda_k - lambda_*).
void FaceTransform::lift(std::span<double> c, int j, double sign) const {
  if (lift_.empty()) return;
  const uint32_t n = forest().face_count(j);
  const double* lambda = c.data();
  double* gamma = c.data() + n;
  const auto* aunts = aunts_[j].data();
  const auto* weights = lift_[j].data();
  for (uint32_t f = 0; f < n; ++f) {
    const double own = lambda[f];
    const double d1 = lambda[aunts[f][0]] - own, d2 = lambda[aunts[f][1]] - own,
                 d3 = lambda[aunts[f][2]] - own;
    const double* s = weights[f].data();
    double* g = gamma + 3 * size_t{f};
    g[0] -= sign * (s[0] * d1 + s[1] * d2 + s[2] * d3);
    g[1] -= sign * (s[3] * d1 + s[4] * d2 + s[5] * d3);
    g[2] -= sign * (s[6] * d1 + s[7] * d2 + s[8] * d3);
  }
}

// In place. The gammas of face f go to [n + 3f, n + 3f + 3), which hold children of faces >= f:
// walking f downwards, those were read before being overwritten. The lambdas would overwrite
// children of faces not yet read, so they wait in the scratch array (a quarter of the level).
void FaceTransform::analyse_level(std::span<double> c, int j, std::span<double> scratch) const {
  const uint32_t n = forest().face_count(j);
  const double* a = area_[j + 1].data();
  double* lambda = scratch.data();
  double* data = c.data();
  for (uint32_t f = n; f-- > 0;) {
    const double* child = data + 4 * size_t{f};
    const double* w = a + 4 * size_t{f};
    const double l = (w[0] * child[0] + w[1] * child[1] + w[2] * child[2] + w[3] * child[3]) /
                     (w[0] + w[1] + w[2] + w[3]);
    const double g1 = 0.5 * (child[1] - l), g2 = 0.5 * (child[2] - l), g3 = 0.5 * (child[3] - l);
    double* gamma = data + n + 3 * size_t{f};
    gamma[0] = g1;
    gamma[1] = g2;
    gamma[2] = g3;
    lambda[f] = l;
  }
  std::memcpy(data, lambda, size_t{n} * sizeof(double));
  lift(c, j, +1);
}

// In place, the mirror image: the lambdas move to the scratch array first, then face f (walking
// upwards) writes its children over slots whose gammas belong to faces <= f.
void FaceTransform::synthesise_level(std::span<double> c, int j, std::span<double> scratch) const {
  lift(c, j, -1);
  const uint32_t n = forest().face_count(j);
  const double* a = area_[j + 1].data();
  double* lambda = scratch.data();
  double* data = c.data();
  std::memcpy(lambda, data, size_t{n} * sizeof(double));
  for (uint32_t f = 0; f < n; ++f) {
    const double l = lambda[f];
    const double* gamma = data + n + 3 * size_t{f};
    const double c1 = l + 2 * gamma[0], c2 = l + 2 * gamma[1], c3 = l + 2 * gamma[2];
    const double* w = a + 4 * size_t{f};
    // The parent's average fixes the central child: a lambda_* = sum_i a_i lambda_i.
    const double c0 =
        ((w[0] + w[1] + w[2] + w[3]) * l - (w[1] * c1 + w[2] * c2 + w[3] * c3)) / w[0];
    double* child = data + 4 * size_t{f};
    child[0] = c0;
    child[1] = c1;
    child[2] = c2;
    child[3] = c3;
  }
}

}  // namespace spherelet
