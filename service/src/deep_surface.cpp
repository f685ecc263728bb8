#include "spherelet/service/deep_surface.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <limits>
#include <stdexcept>

#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/hashing.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/leaf_fan.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {
namespace {

// The smallest gnomonic barycentric weight of q in (a, b, c): positive inside.
double inside_weight(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::min({triple(q, b, c), triple(q, c, a), triple(q, a, b)}) / triple(a, b, c);
}

}  // namespace

DeepSurface::DeepSurface(const ForestStore& store)
    : store_(&store), shape_(&base_shape(store.header().shape)), serial_([] {
        static std::atomic<uint64_t> next{1};
        return next.fetch_add(1);
      }()) {
  assert(store.header().has_deep_levels());
}

std::optional<DeepPatch> DeepSurface::patch(TriangleId id) const {
  // Neighbouring queries walk the same patches: a few decoded ones are kept per thread (direct
  // mapped by id, and by store, so that two services never share an entry).
  struct Slot {
    uint64_t surface = 0;  // serial_: a store freed and another made at its address differ
    uint64_t raw = 0;
    std::optional<DeepPatch> patch;
  };
  thread_local std::array<Slot, 64> cache;
  Slot& slot = cache[mix64(id.raw()) % cache.size()];
  if (slot.surface == serial_ && slot.raw == id.raw()) return slot.patch;
  std::optional<DeepPatch> p = decode(id);
  slot = {serial_, id.raw(), p};
  return p;
}

std::optional<DeepPatch> DeepSurface::decode(TriangleId id) const {
  const auto v = store_->deep_patch(id);
  if (!v) return std::nullopt;
  std::vector<int64_t> q;
  std::string error;
  std::optional<DeepPatch> p;
  if (decode_coefficients(v->coefficients, v->coefficient_count, q, &error))
    p = decode_deep_patch(*shape_, id, store_->header().deep_band, v->mask, q, &error);
  if (!p) throw std::runtime_error("deep patch " + id.to_string() + ": " + error);
  return p;
}

// The gamma of the midpoint that the neighbour across `edge` of leaf `leaf` puts there when it is
// subdivided: from the deep patch that holds the neighbour's subdivision.
std::optional<int64_t> DeepSurface::hanging_gamma(TriangleId leaf, int edge) const {
  const auto across = edge_neighbour(*shape_, leaf, edge);
  if (!across) return std::nullopt;
  const int L = store_->header().level, band = store_->header().deep_band;
  const TriangleId n = across->id;
  const int root_level = L + (n.level() - L) / band * band;
  const auto p = patch(n.parent(root_level));
  if (!p || !p->is_subdivided(n)) return std::nullopt;
  return p->gamma_of(edge_owner(*shape_, leaf, edge));
}

// Pixels of a tile fall a few dozen to a leaf: its fan (three edge neighbours found from the
// root, their patches) is kept per thread, direct mapped by leaf and surface, as the patches are.
const DeepSurface::Fan& DeepSurface::fan(TriangleId leaf, const std::array<Vec3, 3>& p,
                                         const std::array<double, 3>& v) const {
  struct Slot {
    uint64_t surface = 0, raw = 0;
    Fan fan;
  };
  thread_local std::array<Slot, 256> cache;
  Slot& slot = cache[mix64(leaf.raw()) % cache.size()];
  if (slot.surface == serial_ && slot.raw == leaf.raw()) return slot.fan;
  Fan f;
  f.pos = {p[0], p[1], p[2]};
  f.val = {v[0], v[1], v[2]};
  for (int e = 0; e < 3; ++e) {
    if (const auto g = hanging_gamma(leaf, e)) {
      f.has[e] = true;
      f.pos[3 + e] = edge_midpoint(p[(e + 1) % 3], p[(e + 2) % 3]);
      f.val[3 + e] = linear_prediction(v[(e + 1) % 3], v[(e + 2) % 3]) +
                     static_cast<double>(*g) * store_->header().quantum;
    }
  }
  slot = {serial_, leaf.raw(), f};
  return slot.fan;
}

DeepSurface::Drawn DeepSurface::drawn(TriangleId f, const std::array<Vec3, 3>& position,
                                      const std::array<double, 3>& corner, const Vec3& q,
                                      double max_error) const {
  const ForestHeader& h = store_->header();
  const double quantum = h.quantum;
  TriangleId at = f;
  std::array<Vec3, 3> p = position;
  std::array<double, 3> v = corner;
  auto flat = [&]() { return interpolate_gnomonic(q, p[0], p[1], p[2], v[0], v[1], v[2]); };
  std::optional<DeepPatch> held;  // the patch whose band `at` is in
  double applied = h.tolerance;
  for (;;) {
    if ((at.level() - h.level) % h.deep_band == 0) {
      const auto view = store_->deep_patch(at);
      if (!view) break;  // a leaf of the full forest
      if (view->stop_bound <= max_error) return {flat(), view->stop_bound, at.level()};
      held = patch(at);
      applied = std::min(view->applied_bound, h.tolerance);
    }
    if (!held || !held->is_subdivided(at) || at.level() >= TriangleId::kMaxLevel) break;
    std::array<double, 3> mv;
    for (int e = 0; e < 3; ++e) {
      const auto g = held->gamma_of(edge_owner(*shape_, at, e));
      if (!g) throw std::runtime_error("deep patch " + held->id.to_string() + " lacks a midpoint");
      mv[e] = linear_prediction(v[(e + 1) % 3], v[(e + 2) % 3]) + static_cast<double>(*g) * quantum;
    }
    const Corners mp = midpoints(p);
    int best = 0;
    double weight = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < 4; ++c) {
      const auto k = child_of(p, mp, c);
      if (const double w = inside_weight(q, k[0], k[1], k[2]); w > weight) {
        weight = w;
        best = c;
      }
    }
    p = child_of(p, mp, best);
    v = child_of(v, mv, best);
    at = at.child(best);
  }
  // A leaf of the full forest: fanned through the midpoints its subdivided neighbours put on its
  // edges (leaf_fan.h).
  const Fan& leaf = fan(at, p, v);
  const auto& pos = leaf.pos;  // named, not bound: lambdas below read them
  const auto& val = leaf.val;
  const auto& has = leaf.has;
  auto midpoint = [&](uint32_t x, uint32_t y) -> std::optional<uint32_t> {
    if (x > 2 || y > 2) return std::nullopt;  // the restriction: one vertex an edge
    const auto e = static_cast<uint32_t>(3 - x - y);
    if (!has[e]) return std::nullopt;
    return 3 + e;
  };
  std::array<uint32_t, 3> piece{0, 1, 2};
  double weight = -std::numeric_limits<double>::infinity();
  auto consider = [&](uint32_t a, uint32_t b, uint32_t c) {
    if (const double w = inside_weight(q, pos[a], pos[b], pos[c]); w > weight) {
      weight = w;
      piece = {a, b, c};
    }
  };
  fan_leaf(0, 1, 2, kAllLeafEdges, midpoint, consider);
  const double value = interpolate_gnomonic(q, pos[piece[0]], pos[piece[1]], pos[piece[2]],
                                            val[piece[0]], val[piece[1]], val[piece[2]]);
  return {value, applied, at.level()};
}

}  // namespace spherelet
