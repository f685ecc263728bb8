#include "spherelet/core/id_geometry.h"

#include <algorithm>
#include <iterator>
#include <mutex>
#include <span>
#include <stdexcept>

#include "spherelet/core/hashing.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/subdivision.h"

namespace spherelet {

IdGeometryCache::IdGeometryCache(const BaseShape& shape, int log2_slots)
    : shape_(&shape), shift_(64 - log2_slots), slot_(size_t{1} << log2_slots) {}

const IdGeometryCache::Entry& IdGeometryCache::entry(TriangleId id) {
  Entry& slot = slot_[(id.raw() * 0x9e3779b97f4a7c15ULL) >> shift_];
  if (slot.id == id) return slot;
  Entry e;
  e.id = id;
  if (id.level() == 0) {
    const Triangle& f = shape_->faces[id.root_index()];
    e.corners = {shape_->vertices[f[0]], shape_->vertices[f[1]], shape_->vertices[f[2]]};
    e.across = shape_->across[id.root_index()];
  } else {
    const TriangleId parent = id.parent();
    const Entry p = entry(parent);  // a copy: its slot may be the one reused below
    const int c = id.child_position(id.level());
    e.corners = child_of(p.corners, midpoints(p.corners), c);
    for (int k = 0; k < 3; ++k) {
      e.across[k] = child_across(parent.index(), c, k, [&](int i) { return p.across[i]; });
    }
  }
  slot = e;
  return slot;
}

std::optional<IdEdge> IdGeometryCache::across(TriangleId id, int edge) {
  const FaceEdge fe = entry(id).across[edge];
  if (!fe.valid()) return std::nullopt;
  return IdEdge{TriangleId::from_index(id.level(), fe.face), fe.edge};
}

size_t IdGeometryCache::memory_bytes() const {
  return slot_.capacity() * sizeof(Entry);
}

namespace {

struct GeometryPool {
  std::mutex mutex;
  std::vector<std::pair<const BaseShape*, std::unique_ptr<IdGeometryCache>>> kept;
};

// Never destroyed, so that a handle outliving static destruction (a detached thread's walk at
// exit) still has a pool to return to.
GeometryPool& geometry_pool() {
  static auto* pool = new GeometryPool;
  return *pool;
}

size_t kept_locked(const GeometryPool& pool, const BaseShape* shape) {
  return static_cast<size_t>(std::count_if(pool.kept.begin(), pool.kept.end(),
                                           [&](const auto& k) { return k.first == shape; }));
}

}  // namespace

PooledGeometryCache::PooledGeometryCache(const BaseShape& shape) : shape_(&shape) {
  GeometryPool& pool = geometry_pool();
  {
    const std::lock_guard lock(pool.mutex);
    for (auto it = pool.kept.rbegin(); it != pool.kept.rend(); ++it) {
      if (it->first == shape_) {
        cache_ = std::move(it->second);
        pool.kept.erase(std::next(it).base());
        return;
      }
    }
  }
  cache_ = std::make_unique<IdGeometryCache>(shape);  // outside the lock: it zeroes 850 KB
}

PooledGeometryCache::~PooledGeometryCache() {
  GeometryPool& pool = geometry_pool();
  const std::lock_guard lock(pool.mutex);
  if (kept_locked(pool, shape_) < kKept) pool.kept.emplace_back(shape_, std::move(cache_));
}

size_t PooledGeometryCache::kept(const BaseShape& shape) {
  GeometryPool& pool = geometry_pool();
  const std::lock_guard lock(pool.mutex);
  return kept_locked(pool, &shape);
}

CornerRing corner_ring(IdGeometryCache& geometry, Corner v) {
  CornerRing r;
  r.corner[r.count++] = v;
  const auto push = [&](Corner c) {
    if (r.count == static_cast<int>(kMaxRing)) {
      throw std::logic_error("a vertex with more faces than a ring holds");
    }
    r.corner[r.count++] = c;
  };
  Corner at = v;
  for (;;) {
    const auto n = geometry.across(at.face, (at.slot + 1) % 3);
    if (!n) break;
    if (n->id == v.face) return r;
    at = {n->id, (n->edge + 1) % 3};  // shared edges run opposite ways
    push(at);
  }
  at = v;
  for (;;) {
    const auto n = geometry.across(at.face, (at.slot + 2) % 3);
    if (!n) return r;
    at = {n->id, (n->edge + 2) % 3};
    push(at);
  }
}

double local_integral(IdGeometryCache& geometry, Corner v) {
  const CornerRing r = corner_ring(geometry, v);
  std::array<double, kMaxRing> area;
  for (int k = 0; k < r.count; ++k) {
    const Corners c = geometry.corners(r.corner[k].face);
    area[static_cast<size_t>(k)] = spherical_triangle_area(c[0], c[1], c[2]);
  }
  return ring_weight(std::span<const double>(area.data(), static_cast<size_t>(r.count)));
}

}  // namespace spherelet
