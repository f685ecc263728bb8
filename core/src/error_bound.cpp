#include "spherelet/core/error_bound.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>

#include "spherelet/core/parallel.h"
#include "spherelet/core/vec3.h"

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
          out[f] = bound_to_float(m);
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

std::vector<uint32_t> separated_colours(const GeodesicForest& forest, int j, int separation) {
  assert(j >= 0 && j <= forest.level() && separation >= 0);
  const size_t n = forest.face_count(j);
  constexpr uint32_t kNone = UINT32_MAX;
  std::vector<uint32_t> colour(n, kNone), seen(n, kNone), used;
  std::vector<uint32_t> ring, next;
  for (uint32_t f = 0; f < n; ++f) {
    // The colours of the faces already coloured within `separation` steps of f.
    std::vector<uint32_t> taken;
    seen[f] = f;
    ring.assign(1, f);
    for (int d = 0; d < separation && !ring.empty(); ++d) {
      next.clear();
      for (uint32_t g : ring) {
        for (int e = 0; e < 3; ++e) {
          const FaceEdge nb = forest.across(j, g, e);
          if (!nb.valid() || seen[nb.face] == f) continue;
          seen[nb.face] = f;
          next.push_back(static_cast<uint32_t>(nb.face));
          if (colour[nb.face] != kNone) taken.push_back(colour[nb.face]);
        }
      }
      ring.swap(next);
    }
    std::sort(taken.begin(), taken.end());
    uint32_t c = 0;
    for (uint32_t t : taken) {
      if (t == c)
        ++c;
      else if (t > c)
        break;
    }
    colour[f] = c;
  }
  return colour;
}

namespace {

// Adds sum over the patches P of level a of |S_P(u)| to x (one value per vertex u of level c >=
// the band's end): the signed synthesis of one colour's patches at a time, whose supports are
// disjoint (separated_colours), so that each u takes at most one patch's value per colour. The
// colours run on the cores in batches, and each batch is added in colour order, so the sums do
// not depend on the core count.
void add_patch_magnitudes(const VertexTransform& t, const PatchLayout& layout,
                          std::span<const double> coefficients, int a, int c, int reach,
                          FlatVector<double>& x) {
  const GeodesicForest& forest = t.forest();
  const std::vector<uint32_t> colour = separated_colours(forest, a, 2 * reach + 3);
  std::vector<std::vector<uint32_t>> groups;
  for (uint32_t f = 0; f < colour.size(); ++f) {
    if (colour[f] >= groups.size()) groups.resize(colour[f] + 1);
    groups[colour[f]].push_back(f);
  }
  const size_t n = forest.vertex_count(c);
  const size_t batch = std::max<unsigned>(1, worker_count());
  std::vector<FlatVector<double>> buffers(std::min(batch, groups.size()));
  for (size_t first = 0; first < groups.size(); first += batch) {
    const size_t count = std::min(batch, groups.size() - first);
    parallel_for(
        count,
        [&](size_t begin, size_t end) {
          for (size_t i = begin; i < end; ++i) {
            FlatVector<double>& s = buffers[i];
            s.assign(n, 0.0);
            for (uint32_t f : groups[first + i]) {
              for (uint32_t v : layout.patch_vertices(TriangleId::from_index(a, f))) {
                s[v] = coefficients[v];
              }
            }
            t.synthesise(s, a, c);
          }
        },
        1);
    for (size_t i = 0; i < count; ++i) {
      const FlatVector<double>& s = buffers[i];
      for (size_t u = 0; u < n; ++u) x[u] += std::abs(s[u]);
    }
  }
}

}  // namespace

std::vector<FlatVector<double>> coarse_patch_magnitudes(const VertexTransform& t,
                                                        const PatchLayout& layout,
                                                        std::span<const double> coefficients,
                                                        int reach) {
  const GeodesicForest& forest = t.forest();
  assert(&layout.forest() == &forest);
  const std::vector<int>& levels = layout.patch_levels();
  const int an = levels.back();
  // Summed from the finest coarse level down: X_k = X_{k+1} + the patches of level a_k.
  std::vector<FlatVector<double>> out(levels.size() - 1);
  FlatVector<double> sum(forest.vertex_count(an), 0.0);
  for (size_t k = out.size(); k-- > 0;) {
    add_patch_magnitudes(t, layout, coefficients, levels[k], an, reach, sum);
    out[k] = sum;
  }
  return out;
}

namespace {

// B_k at every finest vertex, channel k (see patch_stop_bounds).
Channels patch_channels(const VertexTransform& t, std::span<const int> patch_levels,
                        std::span<const double> coefficients,
                        std::span<const FlatVector<double>> coarse) {
  const GeodesicForest& forest = t.forest();
  assert(!patch_levels.empty() && coarse.size() == patch_levels.size() - 1);
  const int an = patch_levels.back();
  const size_t nc = forest.vertex_count(an);
  // Every channel starts at a_n: |gamma| above it, X_k at and below it.
  const std::vector<int> cuts(patch_levels.size(), an);
  Channels ch = start_channels(forest, coefficients, cuts);
  for (size_t k = 0; k < coarse.size(); ++k) {
    assert(coarse[k].size() == nc);
    for (size_t u = 0; u < nc; ++u) ch.at(u)[k] = coarse[k][u];
  }
  synthesise_magnitudes(t, ch, cuts);
  return ch;
}

// The level a vertex is new at: the first j with v < vertex_count(j).
int vertex_level(const GeodesicForest& forest, uint32_t v) {
  int j = 0;
  while (v >= forest.vertex_count(j)) ++j;
  return j;
}

// Whether unit vector v lies on the great-circle arc through a and b (a subdivision's vertices on
// an edge are its midpoints, on the arc to rounding; any other vertex of the face's subdivision is
// at least a finest edge's angle, about 2^-L radians, away from it).
bool on_arc(const Vec3& v, const Vec3& a, const Vec3& b) {
  const Vec3 n = cross(a, b);
  return std::abs(dot(v, n)) <= 1e-9 * std::sqrt(dot(n, n));
}

}  // namespace

std::vector<std::vector<float>> patch_stop_bounds(const VertexTransform& t,
                                                  std::span<const int> patch_levels,
                                                  std::span<const double> coefficients,
                                                  std::span<const FlatVector<double>> coarse) {
  const Channels ch = patch_channels(t, patch_levels, coefficients, coarse);
  std::vector<std::vector<float>> out;
  for (size_t k = 0; k < patch_levels.size(); ++k) {
    out.push_back(channel_face_maxima(t.forest(), ch.u.data(), ch.count, k, patch_levels[k]));
  }
  return out;
}

std::vector<std::vector<float>> patch_drawn_bounds(const VertexTransform& t,
                                                   std::span<const int> patch_levels,
                                                   std::span<const double> coefficients,
                                                   std::span<const FlatVector<double>> coarse) {
  const GeodesicForest& forest = t.forest();
  const Channels ch = patch_channels(t, patch_levels, coefficients, coarse);
  const int L = forest.level();
  // Per level of a vertex, the channel that bounds it as a corner of a finer drawn leaf: the first
  // patch level at or above its own; none (nothing lacking) beyond the last patch level.
  std::vector<int> channel_of(L + 1, -1);
  for (int j = 0; j <= L; ++j) {
    for (size_t k = patch_levels.size(); k-- > 0;) {
      if (patch_levels[k] >= j) channel_of[j] = static_cast<int>(k);
    }
  }
  const auto faces = forest.faces(L);
  const auto position = forest.positions();
  std::vector<std::vector<float>> out;
  for (size_t k = 0; k < patch_levels.size(); ++k) {
    const int a = patch_levels[k];
    const int shift = 2 * (L - a);
    std::vector<float> bound(forest.face_count(a));
    parallel_for(
        bound.size(),
        [&](size_t begin, size_t end) {
          for (size_t f = begin; f < end; ++f) {
            const auto& corner = forest.faces(a)[f];
            const Vec3 &p0 = position[corner[0]], &p1 = position[corner[1]],
                       &p2 = position[corner[2]];
            double m = 0;
            for (size_t g = f << shift; g < (f + 1) << shift; ++g) {
              for (uint32_t v : faces[g]) {
                const int j = vertex_level(forest, v);
                if (j <= a) {  // a corner of f, lacking the patches from a on
                  m = std::max(m, ch.u[ch.count * v + k]);
                  continue;
                }
                const Vec3& q = position[v];
                if (channel_of[j] < 0 ||
                    !(on_arc(q, p1, p2) || on_arc(q, p2, p0) || on_arc(q, p0, p1))) {
                  continue;
                }
                m = std::max(m, ch.u[ch.count * v + static_cast<size_t>(channel_of[j])]);
              }
            }
            bound[f] = bound_to_float(m);
          }
        },
        1);
    out.push_back(std::move(bound));
  }
  return out;
}

std::vector<float> face_maxima(const GeodesicForest& forest, std::span<const double> finest,
                               int j) {
  assert(finest.size() >= forest.vertex_count(forest.level()));
  return channel_face_maxima(forest, finest.data(), 1, 0, j);
}

float bound_to_float(double bound) {
  auto v = static_cast<float>(bound);
  if (static_cast<double>(v) < bound) v = std::nextafter(v, INFINITY);
  return v;
}

void atomic_max_bound(std::atomic<uint32_t>& slot, double v) {
  uint32_t seen = slot.load(std::memory_order_relaxed);
  if (v <= static_cast<double>(std::bit_cast<float>(seen))) return;  // the common case
  const auto bits = std::bit_cast<uint32_t>(bound_to_float(v));
  while (bits > seen && !slot.compare_exchange_weak(seen, bits, std::memory_order_relaxed)) {
  }
}

}  // namespace spherelet
