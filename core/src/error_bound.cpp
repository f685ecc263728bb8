#include "spherelet/core/error_bound.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace spherelet {
namespace {

// SynthesisI undone in magnitudes: lambda_{v} + |s| |gamma| instead of lambda_{v} - s gamma.
void magnitude_update(const VertexTransform& t, FlatVector<double>& c, int j) {
  const std::span<const double> s1 = t.lift_v1(j), s2 = t.lift_v2(j);
  if (s1.empty()) return;
  const PredictionStencil& p = t.prediction(j);
  const double* gamma = c.data() + p.first_vertex;
  for (size_t i = 0; i < p.count; ++i) {
    c[p.site[0][i]] += std::abs(s1[i]) * gamma[i];
    c[p.site[1][i]] += std::abs(s2[i]) * gamma[i];
  }
}

// SynthesisII in magnitudes: |gamma_m| + sum_k |s~_k| lambda_k.
void magnitude_predict(const VertexTransform& t, FlatVector<double>& c, int j) {
  const PredictionStencil& p = t.prediction(j);
  double* out = c.data() + p.first_vertex;
  for (int k = 0; k < p.sites; ++k) {
    const uint32_t* site = p.site[k];
    for (size_t i = 0; i < p.count; ++i) out[i] += std::abs(p.weight_of(k, i)) * c[site[i]];
  }
}

}  // namespace

FlatVector<double> truncation_magnitude(const VertexTransform& t,
                                        std::span<const double> coefficients, int c) {
  const GeodesicForest& forest = t.forest();
  const int L = forest.level();
  assert(c >= 0 && c <= L);
  const size_t n = forest.vertex_count(L);
  assert(coefficients.size() >= n);
  FlatVector<double> u(n, 0.0);
  for (size_t m = forest.vertex_count(c); m < n; ++m) u[m] = std::abs(coefficients[m]);
  for (int j = c; j < L; ++j) {
    magnitude_update(t, u, j);
    magnitude_predict(t, u, j);
  }
  return u;
}

std::vector<float> face_maxima(const GeodesicForest& forest, std::span<const double> finest,
                               int j) {
  const int L = forest.level();
  assert(j >= 0 && j <= L);
  const auto faces = forest.faces(L);
  std::vector<float> level(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    const double m = std::max({finest[faces[f][0]], finest[faces[f][1]], finest[faces[f][2]]});
    // Rounded up to float, so the stored bound never falls below the computed one.
    float v = static_cast<float>(m);
    if (v < m) v = std::nextafter(v, INFINITY);
    level[f] = v;
  }
  for (int k = L; k > j; --k) {
    std::vector<float> up(level.size() / 4);
    for (size_t f = 0; f < up.size(); ++f) {
      up[f] = std::max({level[4 * f], level[4 * f + 1], level[4 * f + 2], level[4 * f + 3]});
    }
    level.swap(up);
  }
  return level;
}

}  // namespace spherelet
