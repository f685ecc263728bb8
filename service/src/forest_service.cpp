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

void ForestService::prepare() const {
  const ForestHeader& h = header();
  if (is_vertex_basis(h.basis)) PointSynthesis(h.shape, h.basis, h.lifting, h.level).prepare();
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
        footprint(s.header().footprint),
        max_error(e),
        depth(closure_rings(s.header().basis, s.header().shape)),
        deep(d && s.header().has_deep_levels()) {
    // A box that misses a regional forest's footprint has nothing: not even the patches of a
    // triangle that meets both, each somewhere else.
    if (footprint && !footprint->meets(box)) return;
    for (uint32_t r = 0; r < shape.root_count(); ++r) frontier.push_back(TriangleId::root(r));
  }

  // The next patch level's choice, sorted; false once no level is left.
  bool level(std::vector<TriangleId>& chosen);
  bool deep_level(std::vector<TriangleId>& chosen);
  // Whether triangle t may meet the box, and the footprint of a regional forest.
  bool meets(TriangleId t) {
    const auto c = geometry->corners(t);
    return box.may_intersect(c[0], c[1], c[2]) &&
           (!footprint || footprint->may_intersect(c[0], c[1], c[2]));
  }
  int band_end(int a) const;
  void add_closure(std::vector<TriangleId>& chosen);

  const ForestStore& store;
  const BaseShape& shape;
  PooledGeometryCache geometry;  // lent for the walk: see id_geometry.h
  LatLonBox box;
  std::optional<LatLonBox> footprint;  // a regional forest's: nothing outside it is sent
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
    if (!meets(t)) continue;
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
    if (!meets(t)) continue;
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

// The flat triangles of one call of elevations(): corners and corner values by face, the values
// synthesised in batches of one level (PointSynthesis's batch corner_values), so that the
// vertices neighbouring faces share are computed once.
class ForestService::CornerMemo {
 public:
  explicit CornerMemo(const ForestService& s) : service_(s) {}
  struct Flat {
    std::array<Vec3, 3> corners;
    std::array<double, 3> values;
  };
  // Synthesises every one of `faces` not held yet.
  void fill(std::vector<TriangleId> faces) {
    std::sort(faces.begin(), faces.end(), [](TriangleId a, TriangleId b) {
      return a.level() != b.level() ? a.level() < b.level() : a < b;
    });
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    std::erase_if(faces, [&](TriangleId t) { return flats_.contains(t.raw()); });
    // Batches of one level under one ancestor kSpread levels up, in id order (the quadtree's):
    // a batch is a compact patch of the sphere, whose faces share most of their walk's sets.
    // Scattered faces walk alone, as a batch of far-apart faces would cost more than their
    // walks one by one (its sets' hash tables outgrow the caches).
    constexpr int kSpread = 4;  // so at most 4^4 = 256 faces a batch
    const BaseShape& shape = base_shape(service_.header().shape);
    const auto near = [](TriangleId a, TriangleId b) {
      const int up = std::max(0, a.level() - kSpread);
      return a.level() == b.level() && a.parent(up) == b.parent(up);
    };
    for (size_t i = 0; i < faces.size();) {
      size_t n = 1;
      while (i + n < faces.size() && near(faces[i], faces[i + n])) ++n;
      const std::span<const TriangleId> batch(faces.data() + i, n);
      const auto values = service_.corner_values(batch);
      for (size_t k = 0; k < n; ++k) {
        flats_.emplace(batch[k].raw(), Flat{*triangle_vertices(shape, batch[k]), values[k]});
      }
      i += n;
    }
  }
  // REQUIRES: fill() had t.
  const Flat& operator[](TriangleId t) const { return flats_.at(t.raw()); }

 private:
  const ForestService& service_;
  std::unordered_map<uint64_t, Flat> flats_;
};

// Where a client holding region(max_error) draws each point (see Elevation): the coarsest
// patch-level triangle on its way down whose stop bound meets the error, or the base leaf (with
// deep levels, drawn below it when its own bound does not meet the error). The last answer is
// kept: a point strictly inside the last face drawn is drawn there too (its ancestors are the
// face's, which did not meet the error, and the face did), so most points of a grid cost three
// orientation tests, and the others descend only as far as their face (locate_until).
class ForestService::DrawnFinder {
 public:
  DrawnFinder(const ForestService& s, double max_error)
      : service_(s), shape_(base_shape(s.header().shape)), max_error_(max_error) {
    patch_level_.assign(size_t(s.header().level) + 1, false);
    for (int a : s.patch_levels()) patch_level_[size_t(a)] = true;
  }
  std::optional<DrawnFace> operator()(const Vec3& q) {
    const auto& c = corners_;
    if (last_ && triple(q, c[1], c[2]) > 0 && triple(q, c[2], c[0]) > 0 &&
        triple(q, c[0], c[1]) > 0) {
      return last_;
    }
    const ForestStore& store = service_.store();
    const int L = service_.header().level;
    const auto meets = [&](TriangleId t) {
      return patch_level_[size_t(t.level())] && store.stop_bound(t) <= max_error_;
    };
    const auto t = locate_until(shape_, q, L, meets, &corners_);
    if (!t) return last_ = std::nullopt;
    const double b = store.stop_bound(*t);
    last_ =
        DrawnFace{*t, b, t->level(), t->level() == L && service_.engine_->deep && b > max_error_};
    return last_;
  }

 private:
  const ForestService& service_;
  const BaseShape& shape_;
  double max_error_;
  std::vector<bool> patch_level_;
  std::optional<DrawnFace> last_;
  std::array<Vec3, 3> corners_;
};

std::vector<std::array<double, 3>> ForestService::corner_values(
    std::span<const TriangleId> faces) const {
  const Engine& e = *engine_;
  const ForestHeader& h = header();
  const int cut = faces.front().level();
  return e.points ? e.points->corner_values(faces, cut)
                  : PointSynthesis(h.shape, h.basis, h.lifting, h.level)
                        .corner_values(*e.source, faces, cut);
}

std::optional<Elevation> ForestService::elevation(LatLon p, double max_error) const {
  return elevations(std::span<const LatLon>(&p, 1), max_error)[0];
}

// Three passes: each point's drawn face (DrawnFinder), the distinct faces' corners synthesised in
// batches, then each point drawn.
std::vector<std::optional<Elevation>> ForestService::elevations(std::span<const LatLon> points,
                                                                double max_error) const {
  assert(max_error >= 0);
  if (!header().bounds_against_source()) {
    std::vector<std::optional<Elevation>> out(points.size());
    for (size_t i = 0; i < points.size(); ++i) out[i] = representation_at(points[i], max_error);
    return out;
  }
  std::vector<Vec3> q(points.size());
  for (size_t i = 0; i < points.size(); ++i) q[i] = to_unit_vector(points[i]);
  return elevations(q, max_error);
}

std::vector<std::optional<Elevation>> ForestService::elevations(std::span<const Vec3> q,
                                                                double max_error) const {
  assert(max_error >= 0);
  const ForestHeader& h = header();
  std::vector<std::optional<Elevation>> out(q.size());
  if (!h.bounds_against_source()) {
    for (size_t i = 0; i < q.size(); ++i) {
      if (const auto u = unit_direction(q[i]))
        out[i] = representation_at(to_lat_lon(*u), max_error);
    }
    return out;
  }
  DrawnFinder drawn(*this, max_error);
  std::vector<std::optional<DrawnFace>> how(q.size());
  std::vector<TriangleId> faces;
  // A regional forest has nothing to say outside its footprint and in its holes (forest_store.h);
  // a point on its edge stays in, whatever the round trip through a unit vector did to its last
  // digits.
  std::optional<LatLonBox> footprint = h.footprint;
  if (footprint) {
    constexpr double kSlack = 1e-9;  // degrees: 0.1 mm
    *footprint = {footprint->west - kSlack, footprint->south - kSlack, footprint->east + kSlack,
                  footprint->north + kSlack};
  }
  for (size_t i = 0; i < q.size(); ++i) {
    if (footprint) {
      const LatLon p = to_lat_lon(q[i]);
      if (!footprint->contains(p) || (h.holes && h.holes->hole_at(p))) continue;
    }
    how[i] = drawn(q[i]);
    if (how[i] && (faces.empty() || faces.back() != how[i]->face)) faces.push_back(how[i]->face);
  }
  CornerMemo memo(*this);
  memo.fill(std::move(faces));
  for (size_t i = 0; i < q.size(); ++i) {
    if (!how[i]) continue;
    const DrawnFace& d = *how[i];
    const CornerMemo::Flat& f = memo[d.face];
    if (d.deep) {
      // Below the base level (deep_surface.h): from the base's full-resolution corners.
      const DeepSurface::Drawn below =
          engine_->deep->drawn(d.face, f.corners, f.values, q[i], max_error);
      out[i] = Elevation{below.value, below.bound, below.level};
      continue;
    }
    const auto& [c, v] = f;
    out[i] =
        Elevation{interpolate_gnomonic(q[i], c[0], c[1], c[2], v[0], v[1], v[2]), d.bound, d.level};
  }
  return out;
}

// Before version 3 (bounds against the representation at its vertices): the coarsest patch
// level along the point's path whose stop bound meets the error; synthesis from the levels up to
// it, to level L, in O(level).
std::optional<Elevation> ForestService::representation_at(LatLon p, double max_error) const {
  const Engine& e = *engine_;
  const ForestHeader& h = header();
  const BaseShape& shape = base_shape(h.shape);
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
