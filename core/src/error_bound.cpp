#include "spherelet/core/error_bound.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "spherelet/core/parallel.h"

namespace spherelet {
namespace {

// The magnitude syntheses of several cuts run side by side: channel k holds U_{cuts[k]}, and the
// channels of one vertex sit next to each other (u[K m + k]), so every stencil site is read once
// for all of them. A channel is untouched below its cut (its values there are the plain |gamma|),
// so at level j only the channels whose cut is <= j run; with ascending cuts they are a prefix.
struct Channels {
  size_t count = 0;  // K
  FlatVector<double> u;
  double* at(size_t vertex) { return u.data() + count * vertex; }
};

// |gamma| of every vertex new above cut k in channel k, zero below it (root lambdas included).
Channels start_channels(const GeodesicForest& forest, std::span<const double> coefficients,
                        std::span<const int> cuts) {
  const size_t n = forest.vertex_count(forest.level());
  assert(coefficients.size() >= n);
  Channels ch{cuts.size(), FlatVector<double>(n * cuts.size())};
  parallel_for(n, [&](size_t begin, size_t end) {
    for (size_t m = begin; m < end; ++m) {
      const double a = std::abs(coefficients[m]);
      for (size_t k = 0; k < ch.count; ++k) {
        ch.u[ch.count * m + k] = m >= forest.vertex_count(cuts[k]) ? a : 0.0;
      }
    }
  });
  return ch;
}

// SynthesisI undone in magnitudes: lambda_{v} + |s| |gamma| instead of lambda_{v} - s gamma. A
// scatter into the coarse vertices, so it runs on one thread, in stencil order (every sum is
// rounded the same way on every machine).
void magnitude_update(const VertexTransform& t, Channels& ch, size_t active, int j) {
  const std::span<const double> s1 = t.lift_v1(j), s2 = t.lift_v2(j);
  if (s1.empty()) return;
  const PredictionStencil& p = t.prediction(j);
  for (size_t i = 0; i < p.count; ++i) {
    const double a1 = std::abs(s1[i]), a2 = std::abs(s2[i]);
    const double* gamma = ch.at(p.first_vertex + i);
    double* l1 = ch.at(p.site[0][i]);
    double* l2 = ch.at(p.site[1][i]);
    for (size_t k = 0; k < active; ++k) l1[k] += a1 * gamma[k];
    for (size_t k = 0; k < active; ++k) l2[k] += a2 * gamma[k];
  }
}

// SynthesisII in magnitudes: |gamma_m| + sum_k |s~_k| lambda_k. Each new vertex reads only
// coarse ones, so the vertices split over the cores.
void magnitude_predict(const VertexTransform& t, Channels& ch, size_t active, int j) {
  const PredictionStencil& p = t.prediction(j);
  if (p.sites == 0) return;
  parallel_for(p.count, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      double* out = ch.at(p.first_vertex + i);
      for (int s = 0; s < p.sites; ++s) {
        const double w = std::abs(p.weight_of(s, i));
        const double* lambda = ch.at(p.site[s][i]);
        for (size_t k = 0; k < active; ++k) out[k] += w * lambda[k];
      }
    }
  });
}

// Runs every channel from its cut to the finest level. REQUIRES: cuts ascending, in [0, L].
void synthesise_magnitudes(const VertexTransform& t, Channels& ch, std::span<const int> cuts) {
  const int L = t.forest().level();
  for (int j = 0; j < L; ++j) {
    const auto active =
        static_cast<size_t>(std::upper_bound(cuts.begin(), cuts.end(), j) - cuts.begin());
    if (active == 0) continue;
    magnitude_update(t, ch, active, j);
    magnitude_predict(t, ch, active, j);
  }
}

// A double rounded up to float, so that a stored bound never falls below the computed one.
float round_up(double m) {
  float v = static_cast<float>(m);
  if (v < m) v = std::nextafter(v, INFINITY);
  return v;
}

// The largest value of channel k over the finest vertices of each face of level j. The finest
// faces of face f of level j are the contiguous range f 4^(L-j) .. (f+1) 4^(L-j) - 1.
std::vector<float> channel_face_maxima(const GeodesicForest& forest, const double* u, size_t K,
                                       size_t k, int j) {
  const int L = forest.level();
  assert(j >= 0 && j <= L);
  const auto faces = forest.faces(L);
  const int shift = 2 * (L - j);
  std::vector<float> out(forest.face_count(j));
  parallel_for(
      out.size(),
      [&](size_t begin, size_t end) {
        for (size_t f = begin; f < end; ++f) {
          double m = 0;
          for (size_t g = f << shift; g < (f + 1) << shift; ++g) {
            for (uint32_t v : faces[g]) m = std::max(m, u[K * v + k]);
          }
          out[f] = round_up(m);
        }
      },
      1);
  return out;
}

}  // namespace

FlatVector<double> truncation_magnitude(const VertexTransform& t,
                                        std::span<const double> coefficients, int c) {
  assert(c >= 0 && c <= t.forest().level());
  const int cuts[] = {c};
  Channels ch = start_channels(t.forest(), coefficients, cuts);
  synthesise_magnitudes(t, ch, cuts);
  return std::move(ch.u);
}

std::vector<std::vector<float>> stop_bounds(const VertexTransform& t,
                                            std::span<const double> coefficients,
                                            std::span<const int> cuts) {
  const GeodesicForest& forest = t.forest();
  assert(std::is_sorted(cuts.begin(), cuts.end()));
  assert(cuts.empty() || (cuts.front() >= 0 && cuts.back() <= forest.level()));
  Channels ch = start_channels(forest, coefficients, cuts);
  synthesise_magnitudes(t, ch, cuts);
  std::vector<std::vector<float>> out;
  for (size_t k = 0; k < cuts.size(); ++k) {
    out.push_back(channel_face_maxima(forest, ch.u.data(), ch.count, k, cuts[k]));
  }
  return out;
}

std::vector<float> face_maxima(const GeodesicForest& forest, std::span<const double> finest,
                               int j) {
  assert(finest.size() >= forest.vertex_count(forest.level()));
  return channel_face_maxima(forest, finest.data(), 1, 0, j);
}

}  // namespace spherelet
