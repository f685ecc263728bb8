// Where the region rule's bytes go (issues 4 and 8): for a forest file, how loose each patch
// level's stop bound is against the actual truncation error, and for the whole globe at 20 km,
// 10 km, 3 km and 300 m and a 10 x 10 degree box over the Himalaya at 50 m, the patches and
// coefficient bytes the rule sends with its closure of closure_rings() steps against other ring
// counts (0: no closure) and against the closure at the finest band only, each with the actual
// largest error in the box (at the finest vertices, against the full synthesis) of what it sends,
// against E. Exits 1 if the rule's own error exceeds E.
//
//   spherelet_region_excess FOREST
//
// Dense: synthesises the forest's finest level (about 1 GB for icosahedron level 10).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "spherelet/core/patch_layout.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/wavelet_transform.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/store/forest_builder.h"

namespace spherelet {
namespace {

struct Dense {
  GeodesicForest forest;
  std::unique_ptr<WaveletTransform> transform;
  FlatVector<double> coefficients, full;
};

// The stop bound of every patch triangle of each level against the actual error of leaving out
// every gamma above that level, over the triangle's finest vertices.
void stop_against_truncation(const ForestService& s, const Dense& d) {
  const int L = s.header().level;
  const auto faces = d.forest.faces(L);
  for (int a : s.store().patch_levels()) {
    if (a == L) continue;
    FlatVector<double> c = d.coefficients;
    std::fill(c.begin() + d.forest.vertex_count(a), c.end(), 0.0);
    d.transform->synthesise(c, 0, L);
    const int shift = 2 * (L - a);
    std::vector<double> ratio;
    for (uint32_t f = 0; f < d.forest.face_count(a); ++f) {
      double m = 0;
      for (size_t g = size_t{f} << shift; g < (size_t{f} + 1) << shift; ++g) {
        for (uint32_t v : faces[g]) m = std::max(m, std::abs(c[v] - d.full[v]));
      }
      if (m > 0) ratio.push_back(s.store().stop_bound(TriangleId::from_index(a, f)) / m);
    }
    if (ratio.empty()) continue;
    std::sort(ratio.begin(), ratio.end());
    std::printf(
        "level %d: stop bound / actual truncation error over %zu triangles: median %.1f, "
        "p90 %.1f, min %.2f, max %.1f\n",
        a, ratio.size(), ratio[ratio.size() / 2], ratio[ratio.size() * 9 / 10], ratio.front(),
        ratio.back());
  }
}

// The region rule with a closure of `rings` steps (ForestService::region with rings =
// closure_rings()), only from the finest band's patches if `finest_only`: patches, coefficient
// bytes and the ids.
struct Rings {
  size_t patches, bytes;
  std::vector<TriangleId> ids;
};
Rings with_rings(const ForestService& s, const LatLonBox& box, double e, int rings,
                 bool finest_only = false) {
  const BaseShape& shape = base_shape(s.header().shape);
  std::vector<TriangleId> stack, chosen;
  for (uint32_t r = 0; r < shape.root_count(); ++r) stack.push_back(TriangleId::root(r));
  while (!stack.empty()) {
    const TriangleId t = stack.back();
    stack.pop_back();
    const auto c = triangle_vertices(shape, t);
    if (!c || !box.may_intersect((*c)[0], (*c)[1], (*c)[2]) || s.store().stop_bound(t) <= e) {
      continue;
    }
    chosen.push_back(t);
    const int last = s.patch(t)->last_level;
    if (last >= s.header().level) continue;
    const uint64_t per = uint64_t{1} << (2 * (last - t.level()));
    for (uint64_t k = 0; k < per; ++k) {
      stack.push_back(TriangleId::from_index(last, t.index() * per + k));
    }
  }
  std::set<TriangleId> all(chosen.begin(), chosen.end());
  std::vector<TriangleId> ring = chosen, next;
  for (int d = 0; d < rings; ++d) {
    next.clear();
    for (TriangleId t : ring) {
      if (finest_only && s.patch(t)->last_level < s.header().level) continue;
      for (int k = 0; k < 3; ++k) {
        const auto nb = edge_neighbour(shape, t, k);
        if (nb && all.insert(nb->id).second) next.push_back(nb->id);
      }
    }
    ring.swap(next);
  }
  size_t bytes = 0;
  for (TriangleId t : all) bytes += s.patch(t)->coefficients.size();
  return {all.size(), bytes, std::vector<TriangleId>(all.begin(), all.end())};
}

// The largest error inside the box, against the full synthesis, of a client holding `patches`.
double worst_in_box(const ForestService& s, const Dense& d, const LatLonBox& box,
                    const std::vector<TriangleId>& patches) {
  const ForestHeader& h = s.header();
  const PatchLayout layout(d.forest, h.band);
  FlatVector<double> c(d.forest.vertex_count(h.level), 0.0);
  std::copy(h.root_lambda.begin(), h.root_lambda.end(), c.begin());
  for (TriangleId t : patches) {
    const auto p = s.patch(t);
    std::string error;
    if (!apply_patch(layout, t, p->coefficients, p->coefficient_count, h.quantum, c, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return INFINITY;
    }
  }
  d.transform->synthesise(c, 0, h.level);
  double worst = 0;
  const auto pos = d.forest.positions();
  for (size_t v = 0; v < c.size(); ++v) {
    if (box.contains(to_lat_lon(pos[v]))) worst = std::max(worst, std::abs(c[v] - d.full[v]));
  }
  return worst;
}

// What the rule sends for one query, and the largest error inside the box of its synthesis.
bool report_query(const ForestService& s, const Dense& d, const LatLonBox& box, double e) {
  const auto patches = s.region(box, e);
  std::map<int, size_t> per_level;
  size_t bytes = 0;
  for (TriangleId t : patches) {
    ++per_level[t.level()];
    bytes += s.patch(t)->coefficients.size();
  }
  const double worst = worst_in_box(s, d, box, patches);
  std::printf(
      "box %g,%g,%g,%g at E = %g: %zu patches, %zu coefficient bytes; largest error in "
      "the box %.1f (%.2f E); patches per level:",
      box.west, box.south, box.east, box.north, e, patches.size(), bytes, worst, worst / e);
  for (const auto& [level, n] : per_level) std::printf(" %d: %zu", level, n);
  std::printf("\n");
  const int rings = closure_rings(s.header().basis, s.header().shape);
  for (int r : {0, 1, 2, 3, 5, 7}) {
    const Rings w = with_rings(s, box, e, r, false);
    const double err = worst_in_box(s, d, box, w.ids);
    std::printf("  closure of %d rings%s: %zu patches, %zu bytes, largest error %.1f (%.2f E)\n", r,
                r == rings ? " (the rule's)" : "", w.patches, w.bytes, err, err / e);
  }
  // The coarse bands' closures left out, the finest band's kept: what they cost and what they buy.
  const Rings f = with_rings(s, box, e, rings, true);
  const double err = worst_in_box(s, d, box, f.ids);
  std::printf(
      "  closure of %d rings at the finest band only: %zu patches, %zu bytes, largest error %.1f "
      "(%.2f E)\n",
      rings, f.patches, f.bytes, err, err / e);
  return worst <= e;
}

int run(const char* path) {
  std::string error;
  const auto s = ForestService::open(path, &error);
  if (!s) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  const ForestHeader& h = s->header();
  Dense d{GeodesicForest(h.shape, h.level), nullptr, {}, {}};
  d.transform = make_transform(d.forest, h.basis, h.lifting);
  if (!load_coefficients(s->store(), d.forest, d.coefficients, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  d.full = d.coefficients;
  d.transform->synthesise(d.full, 0, h.level);
  stop_against_truncation(*s, d);
  bool kept = true;
  // The zoom's first views (bench/report_streaming.py: 19.5 km for the globe), where the coarse
  // levels' stop bounds decide.
  kept &= report_query(*s, d, {-180, -90, 180, 90}, 20000);
  kept &= report_query(*s, d, {-180, -90, 180, 90}, 10000);
  kept &= report_query(*s, d, {-180, -90, 180, 90}, 3000);
  kept &= report_query(*s, d, {-180, -90, 180, 90}, 300);
  kept &= report_query(*s, d, {80, 25, 90, 35}, 50);
  return kept ? 0 : 1;
}

}  // namespace
}  // namespace spherelet

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: spherelet_region_excess FOREST\n");
    return 2;
  }
  return spherelet::run(argv[1]);
}
