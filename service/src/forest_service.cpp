#include "spherelet/service/forest_service.h"

#include <algorithm>
#include <cassert>
#include <iterator>
#include <unordered_map>
#include <unordered_set>

#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/deep_patch.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/id_geometry.h"
#include "spherelet/core/patch_layout.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/point_synthesis.h"
#include "spherelet/core/wavelet_transform.h"
#include "spherelet/service/deep_surface.h"
#include "spherelet/store/forest_builder.h"
#include "spherelet/store/store_synthesis.h"

namespace spherelet {

// Elevation either from the store alone (store_synthesis.h: the unlifted bases, and the lifted
// ones with the local rule) or, for lifted bases with the paper's rule, whose weights rest on
// integrals down to the finest level (section 3.5), from dense tables.
struct ForestService::Engine {
  std::unique_ptr<StoreSynthesis> points;
  std::unique_ptr<GeodesicForest> forest;
  std::unique_ptr<WaveletTransform> transform;
  FlatVector<double> coefficients;  // every dequantized coefficient, prefix layout
  std::unique_ptr<DenseCoefficients> source;
  std::unique_ptr<DeepSurface> deep;  // version 4 files refined below the base level
};

ForestService::~ForestService() = default;

namespace {

// Every patch's bytes decode to its count (varints well formed, no run past the count), so that
// a damaged file is refused when opened rather than when a point needs it.
bool check_patches(const ForestStore& store, std::string* why) {
  const uint32_t roots = base_shape(store.header().shape).root_count();
  std::vector<int64_t> q;
  for (int a : store.patch_levels()) {
    if (a == store.header().level) continue;
    for (uint64_t f = 0; f < roots * (uint64_t{1} << (2 * a)); ++f) {
      const auto p = store.patch_coefficients(TriangleId::from_index(a, f));
      std::string e;
      if (!p || !decode_coefficients(p->coefficients, p->coefficient_count, q, &e)) {
        *why = "patch " + TriangleId::from_index(a, f).to_string() + ": " + e;
        return false;
      }
    }
  }
  return true;
}

// The same for every deep patch (format version 4), whichever engine serves the base.
bool check_deep_patches(const ForestStore& store, std::string* why) {
  std::vector<int64_t> q;
  for (size_t i = 0; i < store.deep_patch_count(); ++i) {
    const DeepPatchView p = store.deep_patch_entry(i);
    std::string e;
    if (!decode_coefficients(p.coefficients, p.coefficient_count, q, &e) ||
        !decode_deep_patch(base_shape(store.header().shape), p.id, store.header().deep_band, p.mask,
                           q, &e)) {
      *why = "deep patch " + p.id.to_string() + ": " + e;
      return false;
    }
  }
  return true;
}

}  // namespace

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
  std::string why;
  if (StoreSynthesis::supports(h.basis, h.lifting)) {
    if (!check_patches(*s->store_, &why)) {
      if (error) *error = path + " is refused: " + why;
      return nullptr;
    }
    e->points = std::make_unique<StoreSynthesis>(*s->store_);
  } else {
    e->forest = std::make_unique<GeodesicForest>(h.shape, h.level);
    e->transform = make_transform(*e->forest, h.basis, h.lifting);  // the rule the file records
    if (!load_coefficients(*s->store_, *e->forest, e->coefficients, &why)) {
      if (error) *error = path + " is refused: " + why;
      return nullptr;
    }
    e->source = std::make_unique<DenseCoefficients>(*e->transform, e->coefficients);
  }
  if (!check_deep_patches(*s->store_, &why)) {
    if (error) *error = path + " is refused: " + why;
    return nullptr;
  }
  if (h.has_deep_levels()) e->deep = std::make_unique<DeepSurface>(*s->store_);
  s->engine_ = std::move(e);
  return s;
}

bool ForestService::sparse_elevation() const {
  return engine_->points != nullptr;
}

bool ForestService::has_patch(TriangleId id) const {
  if (!id.valid() || id.root_index() >= base_shape(header().shape).root_count()) return false;
  return store_->is_patch_level(id.level()) ||
         (id.level() >= header().level && store_->deep_patch(id).has_value());
}

double ForestService::region_bound(double max_error, bool deep) const {
  const ForestHeader& h = header();
  if (!h.bounds_against_source()) return max_error;
  return std::max(max_error, deep && h.has_deep_levels() ? h.tolerance : h.base_tolerance);
}

// --- the region rule ---------------------------------------------------------------------------

// One bound's choice, level by level. The depth-first rule: a patch triangle that meets the box
// and whose stop bound exceeds the error needs its patch and its children's verdicts (at the end
// of its band); one whose stop bound meets the error needs nothing finer. Then the closure: the
// triangles of the same level within closure_rings() steps across edges of a chosen one, whose
// wavelets reach into it (a multi-source breadth-first walk: the union of every seed's own ring).
// With deep levels, below L: the faces of level L under the finest band's chosen patches, then
// the deep patch faces under each chosen deep patch, by the same depth-first rule on the deep
// patches' stop bounds; no closure (deep_patch.h: Linear below L, each patch self-contained).
struct RegionWalk::Selection {
  Selection(const ForestService& s, const LatLonBox& b, double e, bool d)
      : store(s.store()),
        shape(base_shape(s.header().shape)),
        geometry(shape),
        box(b),
        max_error(e),
        depth(closure_rings(s.header().basis, s.header().shape)),
        deep(d && s.header().has_deep_levels()) {
    for (uint32_t r = 0; r < shape.root_count(); ++r) frontier.push_back(TriangleId::root(r));
  }

  // The next patch level's choice, sorted; false once no level is left.
  bool level(std::vector<TriangleId>& chosen);
  bool deep_level(std::vector<TriangleId>& chosen);
  int band_end(int a) const;
  void add_closure(std::vector<TriangleId>& chosen);

  const ForestStore& store;
  const BaseShape& shape;
  PooledGeometryCache geometry;  // lent for the walk: see id_geometry.h
  LatLonBox box;
  double max_error;
  int depth;
  bool deep;                         // walk on below L
  bool below = false;                // the frontier is of deep patch faces
  std::vector<TriangleId> frontier;  // the current patch level's candidates
};

int RegionWalk::Selection::band_end(int a) const {
  for (int p : store.patch_levels()) {
    if (p > a) return p;
  }
  return store.header().level;
}

bool RegionWalk::Selection::level(std::vector<TriangleId>& chosen) {
  chosen.clear();
  if (frontier.empty()) return false;
  if (below) return deep_level(chosen);
  const int a = frontier.front().level();
  const int b = band_end(a);
  const int L = store.header().level;
  std::vector<TriangleId> next;
  for (TriangleId t : frontier) {
    const auto c = geometry->corners(t);
    if (!box.may_intersect(c[0], c[1], c[2])) continue;
    if (store.stop_bound(t) <= max_error) continue;
    chosen.push_back(t);
    if (a == L || (b >= L && !deep)) continue;
    // At the finest band with deep levels, its faces of level L are the deep candidates.
    const uint64_t per = uint64_t{1} << (2 * (b - a));
    for (uint64_t k = 0; k < per; ++k)
      next.push_back(TriangleId::from_index(b, t.index() * per + k));
  }
  frontier.swap(next);
  below = b >= L;
  add_closure(chosen);
  return true;
}

// A deep patch face that meets the box and whose stop bound exceeds the error needs its patch and
// its band's faces' verdicts; a face without a deep patch is a leaf of the full forest. Such a
// leaf of level L is drawn fanned through the midpoints its refined neighbours put on its edges
// (one an edge: the restriction), and its stored bound covers any of those fans; where that bound
// exceeds the error, the neighbours' deep patches are sent too, so that it is drawn as the full
// forest draws it, within the measured tolerance T (a neighbour's patch once applied is within its
// stop bound, as its stop bound folds its whole subtree).
bool RegionWalk::Selection::deep_level(std::vector<TriangleId>& chosen) {
  const int band = store.header().deep_band;
  const int L = store.header().level;
  std::vector<TriangleId> next, fans;
  for (TriangleId t : frontier) {
    const auto p = store.deep_patch(t);
    if (p && p->stop_bound <= max_error) continue;
    if (!p && (t.level() != L || store.stop_bound(t) <= max_error)) continue;
    const auto c = geometry->corners(t);
    if (!box.may_intersect(c[0], c[1], c[2])) continue;
    if (!p) {
      for (int e = 0; e < 3; ++e) {
        const auto n = geometry->across(t, e);
        if (n && store.deep_patch(n->id)) fans.push_back(n->id);
      }
      continue;
    }
    chosen.push_back(t);
    if (t.level() + band > TriangleId::kMaxLevel) continue;
    const TriangleId first = t.range_min(t.level() + band), last = t.range_max(t.level() + band);
    for (uint64_t i = first.index(); i <= last.index(); ++i)
      next.push_back(TriangleId::from_index(first.level(), i));
  }
  frontier.swap(next);
  chosen.insert(chosen.end(), fans.begin(), fans.end());
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  return true;
}

void RegionWalk::Selection::add_closure(std::vector<TriangleId>& chosen) {
  std::unordered_set<uint64_t> seen;
  seen.reserve(8 * chosen.size());
  for (TriangleId t : chosen) seen.insert(t.raw());
  std::vector<TriangleId> ring = chosen, grown;
  for (int d = 0; d < depth && !ring.empty(); ++d) {
    grown.clear();
    for (TriangleId t : ring) {
      for (int e = 0; e < 3; ++e) {
        const auto nb = geometry->across(t, e);
        if (nb && seen.insert(nb->id.raw()).second) grown.push_back(nb->id);
      }
    }
    chosen.insert(chosen.end(), grown.begin(), grown.end());
    ring.swap(grown);
  }
  std::sort(chosen.begin(), chosen.end());
}

RegionWalk::RegionWalk(const ForestService& service, const LatLonBox& box, double max_error,
                       std::optional<double> have, bool deep) {
  assert(!check_box(box) && max_error >= 0);
  if (have && *have <= max_error) return;  // the client already holds all of it
  want_ = std::make_unique<Selection>(service, box, max_error, deep);
  if (have) held_ = std::make_unique<Selection>(service, box, *have, deep);
}

RegionWalk::~RegionWalk() = default;

bool RegionWalk::next(std::vector<TriangleId>& out) {
  if (!want_) return false;
  std::vector<TriangleId> level, held;
  while (want_->level(level)) {
    if (held_) {
      // A larger bound's choice at each level is a subset of this one's (smaller stop bounds pass
      // fewer triangles, and its frontier is a subset): leave out what the holder has.
      held_->level(held);
      std::vector<TriangleId> rest;
      std::set_difference(level.begin(), level.end(), held.begin(), held.end(),
                          std::back_inserter(rest));
      level.swap(rest);
    }
    if (level.empty()) continue;
    out.insert(out.end(), level.begin(), level.end());
    return true;
  }
  return false;
}

std::vector<TriangleId> ForestService::region(const LatLonBox& box, double max_error,
                                              std::optional<double> have, bool deep) const {
  RegionWalk walk(*this, box, max_error, have, deep);
  std::vector<TriangleId> chosen;
  while (walk.next(chosen)) {
  }
  return chosen;
}

// What one call of elevation() or elevations() has worked out already: the corner values
// synthesised, by triangle, and the last point's leaf of level L (neighbouring points mostly
// share one, so most are found by three orientation tests instead of a descent from the root).
class ForestService::CornerMemo {
 public:
  explicit CornerMemo(const ForestService& s) : service_(s) {}
  struct Flat {
    std::array<Vec3, 3> corners;
    std::array<double, 3> values;
  };
  const std::array<double, 3>& operator()(TriangleId t) { return flat(t).values; }
  const Flat& flat(TriangleId t) {
    const auto [it, inserted] = values_.try_emplace(t.raw());
    if (inserted) {
      it->second = {*triangle_vertices(base_shape(service_.header().shape), t),
                    service_.corner_values(t)};
    }
    return it->second;
  }
  // locate(shape, q, L), q a unit vector. A point strictly inside the last leaf is in it; one on
  // an edge is located afresh, so that the answer is locate's own.
  std::optional<TriangleId> leaf(const Vec3& q) {
    if (last_ && triple(q, corners_[1], corners_[2]) > 0 &&
        triple(q, corners_[2], corners_[0]) > 0 && triple(q, corners_[0], corners_[1]) > 0) {
      return last_;
    }
    const BaseShape& shape = base_shape(service_.header().shape);
    last_ = locate(shape, q, service_.header().level);
    if (last_) corners_ = *triangle_vertices(shape, *last_);
    return last_;
  }

 private:
  const ForestService& service_;
  std::unordered_map<uint64_t, Flat> values_;
  std::optional<TriangleId> last_;
  std::array<Vec3, 3> corners_;
};

// t flat, between its corners' values synthesised with the gammas up to t's own level (a client
// holding exactly the bands above t).
double ForestService::drawn_in(TriangleId t, const Vec3& q, CornerMemo& memo) const {
  const CornerMemo::Flat& f = memo.flat(t);
  const auto& [c, v] = f;
  return interpolate_gnomonic(q, c[0], c[1], c[2], v[0], v[1], v[2]);
}

std::array<double, 3> ForestService::corner_values(TriangleId t) const {
  const Engine& e = *engine_;
  const ForestHeader& h = header();
  return e.points ? e.points->corner_values(t, t.level())
                  : PointSynthesis(h.shape, h.basis, h.lifting, h.level)
                        .corner_values(*e.source, t, t.level());
}

std::optional<Elevation> ForestService::elevation(LatLon p, double max_error) const {
  CornerMemo memo(*this);
  return elevation(p, max_error, memo);
}

std::vector<std::optional<Elevation>> ForestService::elevations(std::span<const LatLon> points,
                                                                double max_error) const {
  assert(max_error >= 0);
  CornerMemo memo(*this);
  std::vector<std::optional<Elevation>> out;
  out.reserve(points.size());
  for (const LatLon& p : points) out.push_back(elevation(p, max_error, memo));
  return out;
}

std::optional<Elevation> ForestService::elevation(LatLon p, double max_error,
                                                  CornerMemo& memo) const {
  assert(max_error >= 0);
  const Engine& e = *engine_;
  const ForestHeader& h = header();
  const BaseShape& shape = base_shape(h.shape);
  if (h.bounds_against_source()) {
    // The leaf the region rule leaves a client with at p (docs/http.md): the coarsest patch-level
    // triangle whose stop bound meets the error, or the finest level's; the value is what the
    // client draws there, and the bound holds against the source.
    // One descent to level L: the patch levels' triangles are its ancestors (locate descends).
    const Vec3 q = to_unit_vector(p);
    const auto t = memo.leaf(q);
    if (!t) return std::nullopt;
    for (int a : store_->patch_levels()) {
      const TriangleId up = t->parent(a);
      if (const double b = store_->stop_bound(up); b <= max_error) {
        return Elevation{drawn_in(up, q, memo), b, a};
      }
    }
    const double b = store_->stop_bound(*t);
    if (e.deep && b > max_error) {
      // Below the base level (deep_surface.h): from the base's full-resolution corners.
      const DeepSurface::Drawn d = e.deep->drawn(*t, memo(*t), q, max_error);
      return Elevation{d.value, d.bound, d.level};
    }
    return Elevation{drawn_in(*t, q, memo), b, h.level};
  }
  // Before version 3 (bounds against the representation at its vertices): the coarsest patch
  // level along the point's path whose stop bound meets the error; synthesis from the levels up
  // to it, to level L, in O(level).
  int cut = h.level;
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
  const auto v =
      e.points ? e.points->value_at(p, cut) : synthesise_at(*e.transform, *e.source, p, cut);
  if (!v) return std::nullopt;
  return Elevation{*v, bound, cut};
}

}  // namespace spherelet
