#include "spherelet/store/store_synthesis.h"

#include <array>
#include <cassert>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/hashing.h"
#include "spherelet/core/id_geometry.h"
#include "spherelet/core/patch_order.h"

namespace spherelet {
namespace {

// One geometry cache per thread and shape, for the canonical order of the patches decoded here.
IdGeometryCache& geometry(const BaseShape& shape) {
  thread_local std::array<std::unique_ptr<IdGeometryCache>, 4> cache;
  auto& c = cache[static_cast<size_t>(shape.kind)];
  if (!c) c = std::make_unique<IdGeometryCache>(shape, 11);
  return *c;
}

// 4^n.
uint64_t quad(int n) {
  return uint64_t{1} << (2 * n);
}

}  // namespace

// --- StoreGammas -------------------------------------------------------------------------------

StoreGammas::StoreGammas(const ForestStore& store, size_t slots) : store_(&store) {
  int bits = 0;
  while ((size_t{1} << bits) < slots) ++bits;
  bits_ = bits;
  slot_.resize(size_t{1} << bits);
  const int L = store.header().level;
  patch_level_of_.assign(L + 1, 0);
  for (int l = 1; l <= L; ++l) {
    for (int a : store.patch_levels()) {
      if (a < l) patch_level_of_[l] = a;
    }
  }
}

std::shared_ptr<const StoreGammas::Decoded> StoreGammas::decode(TriangleId t) const {
  // Fibonacci hashing from the top bits: ids of one level differ only above their sentinel.
  const size_t h = fibonacci_slot(t.raw(), bits_);
  {
    const std::lock_guard lock(mutex_);
    if (slot_[h] && slot_[h]->id == t) return slot_[h];
  }
  const auto p = store_->patch_coefficients(t);
  if (!p) throw std::runtime_error("the store has no patch " + t.to_string());
  std::vector<int64_t> q;
  std::string why;
  if (!decode_coefficients(p->coefficients, p->coefficient_count, q, &why)) {
    throw std::runtime_error("patch " + t.to_string() + " does not decode: " + why);
  }
  // The canonical order from ids (patch_order.h); the slots of edges a face does not own stay NaN.
  IdGeometryCache& g = geometry(base_shape(store_->header().shape));
  const std::vector<IdEdge> edges = patch_edges(g, t, p->last_level);
  if (edges.size() != q.size()) {
    throw std::runtime_error("patch " + t.to_string() + " has " + std::to_string(q.size()) +
                             " coefficients, its triangle " + std::to_string(edges.size()));
  }
  auto d = std::make_shared<Decoded>();
  d->id = t;
  const int a = t.level();
  d->value.assign(quad(p->last_level - a) - 1, std::nan(""));
  const double quantum = store_->header().quantum;
  for (size_t k = 0; k < edges.size(); ++k) {
    const TriangleId f = edges[k].id;
    const uint64_t per = quad(f.level() - a);
    const uint64_t local = f.index() - t.index() * per;
    d->value[per - 1 + 3 * local + static_cast<size_t>(edges[k].edge)] =
        static_cast<double>(q[k]) * quantum;
  }
  const std::lock_guard lock(mutex_);
  slot_[h] = d;
  ++decoded_;
  return d;
}

double StoreGammas::gamma(TriangleId owner, int edge) const {
  const int l = owner.level() + 1;
  assert(l >= 1 && l < static_cast<int>(patch_level_of_.size()));
  const int a = patch_level_of_[l];
  const TriangleId t = owner.parent(a);
  const uint64_t per = quad(l - 1 - a);
  const uint64_t local = owner.index() - t.index() * per;
  const auto d = decode(t);
  return d->value[per - 1 + 3 * local + static_cast<size_t>(edge)];
}

size_t StoreGammas::decoded_count() const {
  const std::lock_guard lock(mutex_);
  return decoded_;
}

size_t StoreGammas::memory_bytes() const {
  const std::lock_guard lock(mutex_);
  size_t bytes = slot_.capacity() * sizeof(slot_[0]);
  for (const auto& d : slot_) {
    if (d) bytes += sizeof(Decoded) + d->value.capacity() * sizeof(double);
  }
  return bytes;
}

double StoreGammas::base_lambda(uint32_t k) const {
  return store_->header().root_lambda.at(k);
}

// --- StoreSynthesis ----------------------------------------------------------------------------

bool StoreSynthesis::supports(Basis basis, LiftingIntegrals lifting) {
  // Both local rules take their integrals from triangle ids alone (basis.h); the paper's needs the
  // whole forest down to level L (section 3.5).
  return is_vertex_basis(basis) && (!is_lifted(basis) || lifting != LiftingIntegrals::kFinest);
}

namespace {

PointSynthesis walker_of(const ForestStore& store) {
  const ForestHeader& h = store.header();
  if (!StoreSynthesis::supports(h.basis, h.lifting)) {
    throw std::invalid_argument(
        "store synthesis serves the vertex bases, lifted ones with a local rule, not " +
        std::string(basis_name(h.basis)) + " with the " +
        std::string(lifting_integrals_name(h.lifting)) + " rule");
  }
  return PointSynthesis(h.shape, h.basis, h.lifting, h.level);
}

}  // namespace

StoreSynthesis::StoreSynthesis(const ForestStore& store, size_t cache_slots)
    : gammas_(store, cache_slots), walk_(walker_of(store)) {}

std::optional<double> StoreSynthesis::value_at(LatLon p, int cut_level) const {
  return walk_.value_at(gammas_, p, cut_level);
}

std::optional<double> StoreSynthesis::value_at(const Vec3& p, int cut_level) const {
  return walk_.value_at(gammas_, p, cut_level);
}

std::array<double, 3> StoreSynthesis::corner_values(TriangleId t, int cut_level) const {
  return walk_.corner_values(gammas_, t, cut_level);
}

std::vector<std::array<double, 3>> StoreSynthesis::corner_values(std::span<const TriangleId> tops,
                                                                 int cut_level) const {
  return walk_.corner_values(gammas_, tops, cut_level);
}

}  // namespace spherelet
