#include "spherelet/core/source_bound.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cassert>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "spherelet/core/error_bound.h"
#include "spherelet/core/parallel.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"

namespace spherelet {
namespace {

// F drawn flat: the gnomonic interpolation of `full` over face f of level j at the unit vector q.
double flat_at(const GeodesicForest& g, std::span<const double> full, int j, uint32_t f,
               const Vec3& q) {
  const Triangle& t = g.faces(j)[f];
  const auto p = g.positions();
  return interpolate_gnomonic(q, p[t[0]], p[t[1]], p[t[2]], full[t[0]], full[t[1]], full[t[2]]);
}

// Calls visit(v) for every finest vertex strictly inside edge e of face f of level j: the edge's
// midpoint is corner e of the central child (base_shape.h), and its halves are edge e of the two
// corner children that keep the edge's ends, children (e + 1) % 3 + 1 and (e + 2) % 3 + 1.
template <typename Visit>
void edge_vertices(const GeodesicForest& g, int j, uint32_t f, int e, Visit& visit) {
  if (j >= g.level()) return;
  visit(g.faces(j + 1)[4 * size_t{f}][e]);
  edge_vertices(g, j + 1, 4 * f + static_cast<uint32_t>((e + 1) % 3 + 1), e, visit);
  edge_vertices(g, j + 1, 4 * f + static_cast<uint32_t>((e + 2) % 3 + 1), e, visit);
}

// The fans' and the pieces' terms of face f of level j < L (source_bound.h).
struct EdgeTerms {
  double fans = 0, pieces = 0;
};
EdgeTerms edge_terms(const GeodesicForest& g, std::span<const double> full, int j, uint32_t f) {
  const auto p = g.positions();
  const Triangle& t = g.faces(j)[f];
  double worst = 0;
  auto visit = [&](uint32_t v) {
    worst = std::max(worst, std::abs(full[v] - flat_at(g, full, j, f, p[v])));
  };
  for (int e = 0; e < 3; ++e) edge_vertices(g, j, f, e, visit);
  double theta = 0;
  for (int k = 0; k < 3; ++k) {
    const Vec3 d = p[t[k]] - p[t[(k + 1) % 3]];
    theta = std::max(theta, 2 * std::asin(std::min(1.0, norm(d) / 2)));
  }
  const double range = std::max({full[t[0]], full[t[1]], full[t[2]]}) -
                       std::min({full[t[0]], full[t[1]], full[t[2]]});
  return {worst, 0.375 * theta * theta * range};
}

// The face of level L holding the unit vector q, walked from face f across the edge q lies
// beyond (edge k is opposite corner k: beyond it when triple(q, next, next-but-one) < 0), a step or
// two from a neighbouring sample's face; from the root when the walk is long or leaves the shape.
std::optional<uint64_t> walk_to(const GeodesicForest& g, uint64_t f, const Vec3& q) {
  const int L = g.level();
  const auto p = g.positions();
  for (int step = 0; step < 8; ++step) {
    const Triangle& t = g.faces(L)[f];
    int beyond = -1;
    for (int k = 0; k < 3 && beyond < 0; ++k) {
      if (triple(q, p[t[(k + 1) % 3]], p[t[(k + 2) % 3]]) < 0) beyond = k;
    }
    if (beyond < 0) return f;
    const FaceEdge next = g.across(L, static_cast<uint32_t>(f), beyond);
    if (!next.valid()) break;
    f = static_cast<uint64_t>(next.face);
  }
  const auto id = locate(g.shape(), q, L);
  if (!id) return std::nullopt;
  return id->index();
}

// A client holding some of F's finer patches draws F's descendants: fold their maxima in, from
// the finest level up.
void fold_flat(SourceErrors& e) {
  for (size_t i = e.levels.size() - 1; i-- > 0;) {
    const int shift = 2 * (e.levels[i + 1] - e.levels[i]);
    auto& coarse = e.flat[i];
    const auto& fine = e.flat[i + 1];
    for (size_t f = 0; f < coarse.size(); ++f) {
      for (size_t c = f << shift; c < (f + 1) << shift; ++c)
        coarse[f] = std::max(coarse[f], fine[c]);
    }
  }
}

struct RowSums {
  double max = 0, sq = 0, abs = 0, ref = 0, w = 0;
  size_t count = 0;
};

}  // namespace

SourceErrors source_errors(const GeodesicForest& forest, std::span<const double> full,
                           std::span<const double> source, const SourceSamples* samples,
                           std::span<const int> levels) {
  const int L = forest.level();
  const size_t n = forest.vertex_count(L);
  assert(full.size() >= n && source.size() >= n && !levels.empty() && levels.back() == L);
  SourceErrors out;
  out.levels.assign(levels.begin(), levels.end());
  const size_t count = levels.size();

  // vertex(F): the largest |full - source| over F's finest vertices.
  {
    FlatVector<double> r(n);
    parallel_for(n, [&](size_t begin, size_t end) {
      for (size_t v = begin; v < end; ++v) r[v] = std::abs(full[v] - source[v]);
    });
    // The finest level's faces from their corners, each coarser level from its children.
    out.vertex.resize(count);
    std::vector<float> at = face_maxima(forest, r, L);
    for (int j = L, i = static_cast<int>(count) - 1; i >= 0; --j) {
      if (j == levels[static_cast<size_t>(i)]) out.vertex[static_cast<size_t>(i--)] = at;
      if (j == 0 || i < 0) break;
      std::vector<float> coarse(forest.face_count(j - 1));
      for (size_t f = 0; f < coarse.size(); ++f) {
        coarse[f] =
            std::max(std::max(at[4 * f], at[4 * f + 1]), std::max(at[4 * f + 2], at[4 * f + 3]));
      }
      at.swap(coarse);
    }
  }

  // The samples' term of flat(F) at every level, and the summary at level L.
  std::vector<std::unique_ptr<std::atomic<uint32_t>[]>> at(count);
  for (size_t i = 0; i < count; ++i) {
    const size_t faces = forest.face_count(levels[i]);
    at[i] = std::make_unique<std::atomic<uint32_t>[]>(faces);
    for (size_t f = 0; f < faces; ++f) at[i][f].store(0, std::memory_order_relaxed);
  }
  if (samples != nullptr) {
    std::vector<RowSums> rows(samples->row_count());
    parallel_for(
        rows.size(),
        [&](size_t begin, size_t end) {
          std::vector<SourceSample> row;
          for (size_t r = begin; r < end; ++r) {
            double w = 0;
            samples->row(r, row, w);
            RowSums& s = rows[r];
            // Each row walks from its first sample's face (so the faces found, where a sample
            // lies on an edge, do not depend on how the rows were split over the cores).
            std::optional<uint64_t> at_face;
            for (const SourceSample& x : row) {
              const Vec3 q = to_unit_vector(x.at);
              if (at_face) {
                at_face = walk_to(forest, *at_face, q);
              } else if (const auto id = locate(forest.shape(), q, L)) {
                at_face = id->index();
              }
              if (!at_face) continue;
              const uint64_t finest = *at_face;
              // A sample on an edge of its face is drawn by the faces on both sides: each of
              // them counts it (at the levels where they differ), as the refinement does.
              const Triangle& t = forest.faces(L)[finest];
              const auto p = forest.positions();
              for (int k = 0; k < 3; ++k) {
                if (std::abs(triple(q, p[t[(k + 1) % 3]], p[t[(k + 2) % 3]])) > 1e-12) continue;
                const FaceEdge other = forest.across(L, static_cast<uint32_t>(finest), k);
                if (!other.valid()) continue;
                for (size_t i = 0; i < count; ++i) {
                  const int shift = 2 * (L - levels[i]);
                  const auto f = static_cast<uint32_t>(static_cast<uint64_t>(other.face) >> shift);
                  if (f == static_cast<uint32_t>(finest >> shift)) continue;
                  atomic_max_bound(at[i][f],
                                   std::abs(flat_at(forest, full, levels[i], f, q) - x.value));
                }
              }
              for (size_t i = 0; i < count; ++i) {
                const auto f = static_cast<uint32_t>(finest >> (2 * (L - levels[i])));
                const double d = std::abs(flat_at(forest, full, levels[i], f, q) - x.value);
                atomic_max_bound(at[i][f], d);
                if (i + 1 == count) {
                  s.max = std::max(s.max, d);
                  s.sq += w * d * d;
                  s.abs += w * d;
                  s.ref += w * std::abs(x.value);
                  s.w += w;
                  ++s.count;
                }
              }
            }
          }
        },
        1);
    RowSums all;
    for (const RowSums& s : rows) {  // in row order: the same sums whatever the core count
      all.max = std::max(all.max, s.max);
      all.sq += s.sq;
      all.abs += s.abs;
      all.ref += s.ref;
      all.w += s.w;
      all.count += s.count;
    }
    out.max = all.max;
    out.rms = all.w > 0 ? std::sqrt(all.sq / all.w) : 0;
    out.relative_l1 = all.ref > 0 ? all.abs / all.ref : 0;
    out.samples = all.count;
  }

  // flat(F) = samples' term + (below L) the fans' and the pieces' terms.
  out.flat.resize(count);
  out.own.resize(count - 1);
  out.own_edge.resize(count - 1);
  out.own_rest.resize(count - 1);
  for (size_t i = 0; i < count; ++i) {
    const int j = levels[i];
    auto& flat = out.flat[i];
    flat.resize(forest.face_count(j));
    if (j < L) {
      out.own[i].resize(flat.size());
      out.own_edge[i].resize(flat.size());
      out.own_rest[i].resize(flat.size());
    }
    parallel_for(
        flat.size(),
        [&](size_t begin, size_t end) {
          for (size_t f = begin; f < end; ++f) {
            const double sampled = std::bit_cast<float>(at[i][f].load(std::memory_order_relaxed));
            if (j == L) {
              flat[f] = bound_to_float(sampled);
              continue;
            }
            const EdgeTerms t = edge_terms(forest, full, j, static_cast<uint32_t>(f));
            flat[f] = bound_to_float(sampled + (t.fans + t.pieces));
            out.own[i][f] = flat[f];
            out.own_edge[i][f] = bound_to_float(t.fans);
            out.own_rest[i][f] = bound_to_float(sampled + t.pieces);
          }
        },
        1);
    at[i].reset();
  }
  fold_flat(out);
  for (size_t f = 0; f < out.flat.back().size(); ++f) {
    out.tolerance = std::max(
        out.tolerance, static_cast<double>(std::max(out.flat.back()[f], out.vertex.back()[f])));
  }
  return out;
}

void add_deep_terms(SourceErrors& errors, std::span<const std::vector<float>> edge,
                    std::span<const std::pair<uint64_t, float>> below) {
  const size_t n = errors.levels.size() - 1;  // the levels below L
  assert(edge.size() == n && errors.own.size() == n && errors.own_edge.size() == n &&
         errors.own_rest.size() == n);
  for (size_t i = 0; i < n; ++i) {
    auto& flat = errors.flat[i];
    auto& own = errors.own[i];
    assert(edge[i].size() == flat.size());
    for (size_t f = 0; f < flat.size(); ++f) {
      // Faces with no deep vertex on their edges keep their bits.
      if (edge[i][f] > 0) {
        const float fans = std::max(errors.own_edge[i][f], edge[i][f]);
        errors.own_edge[i][f] = fans;
        own[f] = std::max(own[f], bound_to_float(static_cast<double>(errors.own_rest[i][f]) +
                                                 static_cast<double>(fans)));
      }
      flat[f] = own[f];
    }
  }
  auto& finest = errors.flat.back();
  for (const auto& [face, bound] : below) {
    assert(face < finest.size());
    finest[face] = std::max(finest[face], bound);
  }
  fold_flat(errors);
}

}  // namespace spherelet
