#include "spherelet/core/patch_order.h"

#include <algorithm>
#include <cassert>

namespace spherelet {

std::vector<int> patch_levels_for(int finest_level, int band) {
  std::vector<int> levels;
  if (band < 1 || finest_level < 1 || finest_level > TriangleId::kMaxLevel) return levels;
  // As PatchLayout: the finest patches carry whole bands, the coarsest band is the short one.
  for (int end = finest_level; end > 0; end -= band) {
    levels.insert(levels.begin(), std::max(0, end - band));
  }
  return levels;
}

int band_end_for(int finest_level, int band, int level) {
  const std::vector<int> levels = patch_levels_for(finest_level, band);
  for (size_t i = 0; i < levels.size(); ++i) {
    if (levels[i] == level) return i + 1 < levels.size() ? levels[i + 1] : finest_level;
  }
  return -1;
}

std::vector<IdEdge> patch_edges(IdGeometryCache& geometry, TriangleId t, int last_level) {
  assert(t.valid() && t.level() < last_level && last_level <= TriangleId::kMaxLevel);
  std::vector<IdEdge> out;
  const int a = t.level();
  for (int l = a + 1; l <= last_level; ++l) {
    // The faces of level l-1 inside t are one contiguous range of ids in quadtree order.
    const uint64_t first = t.range_min(l - 1).index();
    const uint64_t last = t.range_max(l - 1).index();
    for (uint64_t i = first; i <= last; ++i) {
      const TriangleId f = TriangleId::from_index(l - 1, i);
      for (int e = 0; e < 3; ++e) {
        const std::optional<IdEdge> b = geometry.across(f, e);
        if (!b || f.index() < b->id.index()) out.push_back({f, e});
      }
    }
  }
  return out;
}

std::vector<IdEdge> patch_edges(const BaseShape& shape, TriangleId t, int last_level) {
  IdGeometryCache geometry(shape, 10);
  return patch_edges(geometry, t, last_level);
}

}  // namespace spherelet
