#include "spherelet/core/forest_service.h"

#include <algorithm>
#include <cassert>
#include <unordered_set>

#include "spherelet/core/forest_builder.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/point_synthesis.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {
namespace {

// How far (in steps across edges, at the patch's own level) the wavelets of one patch reach into
// neighbouring triangles. A wavelet new at level l has its support within about 1 (Linear) or
// 2 (Quadratic, Butterfly: stencils two edges wide, plus the update step) edges of level l-1
// around its edge; a ring of triangles that many edges wide, counted across edges, covers it
// with room to spare. Region tests check the promise that rests on this.
int reach(Basis b) {
  switch (b) {
    case Basis::kLazy:
      return 1;
    case Basis::kLinear:
    case Basis::kLiftedLinear:
      return 3;
    default:
      return 5;
  }
}

struct IdHash {
  size_t operator()(TriangleId id) const { return std::hash<uint64_t>()(id.raw()); }
};

}  // namespace

struct ForestService::Engine {
  std::unique_ptr<GeodesicForest> forest;
  std::unique_ptr<WaveletTransform> transform;
  FlatVector<double> coefficients;  // every dequantized coefficient, prefix layout
  std::unique_ptr<DenseCoefficients> source;
};

ForestService::~ForestService() = default;

std::unique_ptr<ForestService> ForestService::open(const std::string& path, std::string* error) {
  std::unique_ptr<ForestService> s(new ForestService());
  s->store_ = ForestStore::open(path, error);
  if (!s->store_) return nullptr;
  const ForestHeader& h = s->store_->header();
  if (!is_vertex_basis(h.basis) || h.level > GeodesicForest::kMaxLevel) {
    if (error) *error = path + " holds a basis or level this server cannot serve";
    return nullptr;
  }
  auto e = std::make_unique<Engine>();
  e->forest = std::make_unique<GeodesicForest>(h.shape, h.level);
  e->transform = make_transform(*e->forest, h.basis);
  std::string why;
  if (!load_coefficients(*s->store_, *e->forest, e->coefficients, &why)) {
    if (error) *error = path + " is refused: " + why;
    return nullptr;
  }
  e->source = std::make_unique<DenseCoefficients>(*e->transform, e->coefficients);
  s->engine_ = std::move(e);
  return s;
}

std::vector<TriangleId> ForestService::region(const LatLonBox& box, double max_error,
                                              std::optional<double> have) const {
  assert(!check_box(box) && max_error >= 0);
  const ForestStore& st = *store_;
  const BaseShape& shape = base_shape(header().shape);
  const int L = header().level;
  std::vector<TriangleId> chosen;
  std::unordered_set<TriangleId, IdHash> seen;
  // Depth first over the patch triangles that meet the box: a triangle whose stop bound meets
  // the error needs nothing finer; any other needs its patch and its children's verdicts.
  std::vector<TriangleId> stack;
  for (uint32_t r = shape.root_count(); r-- > 0;) stack.push_back(TriangleId::root(r));
  while (!stack.empty()) {
    const TriangleId t = stack.back();
    stack.pop_back();
    const auto corners = triangle_vertices(shape, t);
    if (!corners || !box.may_intersect((*corners)[0], (*corners)[1], (*corners)[2])) continue;
    if (st.stop_bound(t) <= max_error) continue;
    chosen.push_back(t);
    seen.insert(t);
    const auto p = st.patch(t);
    const int b = p->last_level;
    if (b >= L) continue;
    const uint64_t per = uint64_t{1} << (2 * (b - t.level()));
    for (uint64_t c = per; c-- > 0;)
      stack.push_back(TriangleId::from_index(b, t.index() * per + c));
  }
  // Closure: the neighbours whose wavelets reach into a chosen triangle (see reach()). Each
  // seed's ring is walked in full (its own visited list), whatever other seeds have added.
  const int depth = reach(header().basis);
  const size_t n = chosen.size();
  std::vector<TriangleId> ring, next, visited;
  for (size_t i = 0; i < n; ++i) {
    ring.assign(1, chosen[i]);
    visited.assign(1, chosen[i]);
    for (int d = 0; d < depth; ++d) {
      next.clear();
      for (TriangleId t : ring) {
        for (int e = 0; e < 3; ++e) {
          const auto nb = edge_neighbour(shape, t, e);
          if (!nb || std::find(visited.begin(), visited.end(), nb->id) != visited.end()) continue;
          visited.push_back(nb->id);
          next.push_back(nb->id);
          if (seen.insert(nb->id).second) chosen.push_back(nb->id);
        }
      }
      ring.swap(next);
    }
  }
  std::sort(chosen.begin(), chosen.end(), [](TriangleId a, TriangleId b) {
    return a.level() != b.level() ? a.level() < b.level() : a < b;
  });
  if (have && *have <= max_error) return {};  // the client already holds all of it
  if (have) {
    const std::vector<TriangleId> held = region(box, *have);
    std::vector<TriangleId> rest;
    rest.reserve(chosen.size());
    std::unordered_set<TriangleId, IdHash> h(held.begin(), held.end());
    for (TriangleId t : chosen) {
      if (!h.contains(t)) rest.push_back(t);
    }
    chosen.swap(rest);
  }
  return chosen;
}

std::optional<Elevation> ForestService::elevation(LatLon p, double max_error) const {
  assert(max_error >= 0);
  const Engine& e = *engine_;
  const BaseShape& shape = base_shape(header().shape);
  // The coarsest patch level along the point's path whose stop bound meets the error: what the
  // region rule would stop at there; synthesis from the levels up to it, in O(level).
  int cut = header().level;
  double bound = 0;
  for (int a : store_->patch_levels()) {
    const auto t = locate(shape, p, a);
    if (!t) return std::nullopt;
    if (const double b = store_->stop_bound(*t); b <= max_error) {
      cut = a;
      bound = b;
      break;
    }
  }
  const auto v = synthesise_at(*e.transform, *e.source, p, cut);
  if (!v) return std::nullopt;
  return Elevation{*v, bound, cut};
}

}  // namespace spherelet
