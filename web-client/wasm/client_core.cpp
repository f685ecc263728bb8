#include "client_core.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "spherelet/core/coefficient_codec.h"
#include "spherelet/core/id_stencil.h"
#include "spherelet/core/leaf_fan.h"
#include "spherelet/core/patch_order.h"
#include "spherelet/core/point_evaluation.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/point_synthesis.h"
#include "spherelet/core/prediction.h"
#include "spherelet/core/subdivision.h"

namespace spherelet::client {
namespace {

bool say(std::string* error, std::string message) {
  if (error) *error = std::move(message);
  return false;
}

// Edge k of a triangle is the one opposite corner k (base_shape.h); bit k of `real` says that
// edge k lies on an edge of the subdivision, where a finer neighbour may have put a midpoint.
constexpr unsigned kAllEdges = kAllLeafEdges;

}  // namespace

std::optional<std::string> check_info(const ClientInfo& info) {
  if (!is_vertex_basis(info.basis) || info.basis == Basis::kLazy) {
    return "the client synthesises the vertex bases other than lazy";
  }
  if (info.level < 1 || info.level > TriangleId::kMaxLevel) return "level outside 1..29";
  if (patch_levels_for(info.level, info.band).empty()) return "band must be at least 1";
  if (!(info.quantum > 0) || !std::isfinite(info.quantum)) return "quantum must be positive";
  if (info.deep_band < 0 || info.deep_band > 6) return "deep_band outside 0..6";
  if (info.root_lambda.size() != base_shape(info.shape).vertices.size()) {
    return "root_lambda needs one value per base vertex (" +
           std::to_string(base_shape(info.shape).vertices.size()) + ")";
  }
  for (double x : info.root_lambda) {
    if (!std::isfinite(x)) return "root_lambda holds a value that is not finite";
  }
  return std::nullopt;
}

// The mesh below L, made again with every mesh from the held deep patches (coarse to fine): each
// subdivided face's midpoints are the Linear prediction plus the patch's gamma (deep_patch.h), a
// midpoint on an edge two patches share made once (the same gamma in both).
struct ClientCore::DeepMesh {
  uint32_t first = 0;  // the forest's vertex count: deep vertex k is first + k
  std::vector<Vec3> position;
  std::vector<double> value;
  std::vector<uint8_t> level;
  std::unordered_map<uint64_t, uint32_t> midpoint;  // by edge (its ends' numbers, low first)
  std::unordered_map<uint64_t, std::array<uint32_t, 3>> corners;  // faces of level >= L
  std::unordered_set<uint64_t> subdivided;                        // drawn subdivided, >= L

  static uint64_t edge_key(uint32_t x, uint32_t y) {
    return uint64_t{std::min(x, y)} << 32 | std::max(x, y);
  }
};

ClientCore::ClientCore(ClientInfo info)
    : info_(std::move(info)), patch_levels_(patch_levels_for(info_.level, info_.band)) {
  rebuild();
}

ClientCore::~ClientCore() = default;

bool ClientCore::validate(const PatchInput& p, std::vector<int64_t>& q, std::string* error) {
  const BaseShape& shape = forest_->shape();
  if (!belongs_to(shape, p.id)) return say(error, "the patch's triangle is not one of this shape");
  const int a = p.id.level();
  const int b = band_end_for(info_.level, info_.band, a);
  if (b < 0 || a >= info_.level) {
    return say(error, "the patch's triangle " + p.id.to_string() + " is not at a patch level");
  }
  if (p.first_level != a + 1 || p.last_level != b) {
    return say(error, "patch " + p.id.to_string() + " should carry levels " +
                          std::to_string(a + 1) + ".." + std::to_string(b));
  }
  if (!(p.quantum > 0) || !std::isfinite(p.quantum)) {
    return say(error, "patch " + p.id.to_string() + ": quantum must be positive");
  }
  const size_t n = patch_edges(*geometry_, p.id, b).size();
  if (p.coefficient_count != n) {
    return say(error, "patch " + p.id.to_string() + " has " + std::to_string(p.coefficient_count) +
                          " coefficients, its triangle " + std::to_string(n));
  }
  std::string why;
  if (!decode_coefficients(p.coefficients, n, q, &why)) {
    return say(error, "patch " + p.id.to_string() + ": " + why);
  }
  return true;
}

// Every face of id's band above its last level is subdivided, so that the vertices new at
// levels id.level()+1 .. last_level exist; the forest adds what the restriction needs.
void ClientCore::refine_band(TriangleId id, int last_level) {
  forest_->insert(id);
  for (int l = id.level(); l < last_level; ++l) {
    const uint64_t first = id.range_min(l).index(), last = id.range_max(l).index();
    for (uint64_t i = first; i <= last; ++i) forest_->refine(TriangleId::from_index(l, i));
  }
}

void ClientCore::store_gammas(TriangleId id, int last_level, std::span<const int64_t> q,
                              double quantum) {
  gamma_.resize(forest_->vertex_count(), 0.0);
  const std::vector<IdEdge> edges = patch_edges(*geometry_, id, last_level);
  for (size_t i = 0; i < edges.size(); ++i) {
    // The midpoint of edge e of a face is corner e of its central child (base_shape.h).
    const uint32_t t = *forest_->find(edges[i].id);
    const uint32_t v = forest_->corners(forest_->child(t, 0))[edges[i].edge];
    gamma_[v] = static_cast<double>(q[i]) * quantum;
  }
}

bool ClientCore::apply_deep_patch(const PatchInput& p, std::string* error) {
  const BaseShape& shape = forest_->shape();
  const int a = p.id.level(), band = info_.deep_band;
  if (band == 0) return say(error, "this forest has no deep patches (deep_band 0)");
  if ((a - info_.level) % band != 0) {
    return say(error, "the deep patch's triangle " + p.id.to_string() + " is not at a deep level");
  }
  if (p.first_level != a + 1 || p.last_level != a + band) {
    return say(error, "deep patch " + p.id.to_string() + " should carry levels " +
                          std::to_string(a + 1) + ".." + std::to_string(a + band));
  }
  if (!(p.quantum > 0) || !std::isfinite(p.quantum) || p.quantum != info_.quantum) {
    return say(error, "deep patch " + p.id.to_string() + ": quantum must be the forest's");
  }
  std::vector<int64_t> q;
  std::string why;
  if (!decode_coefficients(p.coefficients, p.coefficient_count, q, &why)) {
    return say(error, "deep patch " + p.id.to_string() + ": " + why);
  }
  std::optional<DeepPatch> deep = decode_deep_patch(shape, p.id, band, p.mask, q, &why);
  if (!deep) return say(error, "deep patch " + p.id.to_string() + ": " + why);
  deep_patches_.insert_or_assign(p.id.raw(), std::move(*deep));
  synthesised_ = false;
  return true;
}

bool ClientCore::apply_patch(const PatchInput& p, std::string* error) {
  if (!belongs_to(forest_->shape(), p.id)) {
    return say(error, "the patch's triangle is not one of this shape");
  }
  if (p.id.level() >= info_.level) return apply_deep_patch(p, error);
  std::vector<int64_t> q;
  if (!validate(p, q, error)) return false;
  refine_band(p.id, p.last_level);
  store_gammas(p.id, p.last_level, q, p.quantum);
  HeldPatch& held = patches_[p.id.raw()];
  held_coefficients_ -= held.count;
  held_bytes_ -= held.coefficients.size();
  held.coefficients.assign(p.coefficients.begin(), p.coefficients.end());
  held.count = p.coefficient_count;
  held.quantum = p.quantum;
  held.last_level = p.last_level;
  held_coefficients_ += held.count;
  held_bytes_ += held.coefficients.size();
  synthesised_ = false;
  return true;
}

size_t ClientCore::remove_patch(TriangleId id) {
  if (!id.valid()) return 0;
  size_t removed = 0;
  for (auto it = patches_.begin(); it != patches_.end();) {
    if (id.contains(TriangleId::from_raw(it->first))) {
      held_coefficients_ -= it->second.count;
      held_bytes_ -= it->second.coefficients.size();
      it = patches_.erase(it);
      ++removed;
    } else {
      ++it;
    }
  }
  for (auto it = deep_patches_.begin(); it != deep_patches_.end();) {
    if (id.contains(TriangleId::from_raw(it->first))) {
      it = deep_patches_.erase(it);
      ++removed;
      synthesised_ = false;
    } else {
      ++it;
    }
  }
  if (removed > 0) rebuild();
  return removed;
}

// A fresh forest with the held patches applied coarse to fine (they were checked on arrival).
void ClientCore::rebuild() {
  forest_ = std::make_unique<SparseForest>(info_.shape, restriction_for(info_.basis));
  geometry_ = std::make_unique<IdGeometryCache>(forest_->shape());
  transform_.reset();
  gamma_.assign(info_.root_lambda.begin(), info_.root_lambda.end());
  std::vector<TriangleId> order;
  for (const auto& [raw, held] : patches_) order.push_back(TriangleId::from_raw(raw));
  std::stable_sort(order.begin(), order.end(),
                   [](TriangleId a, TriangleId b) { return a.level() < b.level(); });
  std::vector<int64_t> q;
  for (TriangleId id : order) {
    const HeldPatch& held = patches_.at(id.raw());
    decode_coefficients(held.coefficients, held.count, q, nullptr);
    refine_band(id, held.last_level);
    store_gammas(id, held.last_level, q, held.quantum);
  }
  gamma_.resize(forest_->vertex_count(), 0.0);
  synthesised_ = false;
}

// Kept across patches and extended with what they added (only the new vertices' filters, for
// the local lifting rule and the unlifted bases), instead of made again for every mesh.
const SparseTransform& ClientCore::transform() {
  if (!transform_) {
    SparseQuadrature q;
    q.lifting = info_.lifting;
    transform_ = std::make_unique<SparseTransform>(*forest_, info_.basis, q);
  } else {
    transform_->extend();
  }
  return *transform_;
}

size_t ClientCore::synthesise_values(std::vector<double>& lambda) {
  const SparseTransform& t = transform();
  lambda.assign(gamma_.begin(), gamma_.end());
  lambda.resize(t.coefficient_count(), 0.0);
  t.synthesise(lambda);
  return lambda.size();
}

const Mesh& ClientCore::synthesise() {
  if (synthesised_) return mesh_;
  synthesise_values(lambda_);
  build_mesh();
  synthesised_ = true;
  return mesh_;
}

// Whether the client draws t subdivided: the forest holds t's children and the client holds the
// patch whose band that subdivision belongs to. Triangles refined only because the restriction
// needs their vertices for a neighbour's stencils (section 4.1) are drawn whole: what is drawn is
// then exactly what the bounds speak of, leaves at patch levels (docs/http.md).
bool ClientCore::drawn_subdivided(uint32_t t) const {
  const SparseForest& f = *forest_;
  if (!f.subdivided(t)) return false;
  const TriangleId id = f.id(t);
  int a = 0;
  for (int p : patch_levels_) {
    if (p <= id.level()) a = p;
  }
  return patches_.contains(id.parent(a).raw());
}

void ClientCore::collect_drawn(uint32_t t, std::vector<uint32_t>& leaves) const {
  if (!drawn_subdivided(t)) {
    leaves.push_back(t);
    return;
  }
  for (int c = 0; c < 4; ++c) collect_drawn(forest_->child(t, c), leaves);
}

void ClientCore::build_mesh() {
  const SparseForest& f = *forest_;
  std::vector<uint32_t> base;
  for (uint32_t r = 0; r < f.shape().root_count(); ++r) collect_drawn(r, base);
  build_deep(base);
  const uint32_t n = f.vertex_count();
  const auto all = static_cast<uint32_t>(n + deep_->value.size());
  mesh_.positions.resize(size_t{3} * all);
  mesh_.points.resize(size_t{3} * all);
  mesh_.heights.resize(all);
  mesh_.levels.resize(all);
  mesh_.values.assign(lambda_.begin(), lambda_.begin() + n);
  mesh_.values.insert(mesh_.values.end(), deep_->value.begin(), deep_->value.end());
  for (uint32_t v = 0; v < all; ++v) {
    const Vec3& p = position(v);
    for (int k = 0; k < 3; ++k) {
      const double x = k == 0 ? p.x : k == 1 ? p.y : p.z;
      mesh_.points[3 * v + k] = x;
      mesh_.positions[3 * v + k] = static_cast<float>(x);
    }
    mesh_.heights[v] = static_cast<float>(mesh_.values[v]);
    mesh_.levels[v] = static_cast<uint8_t>(v < n ? f.vertex_level(v) : deep_->level[v - n]);
  }
  // The drawn leaves: the forest's, those of level L the deep patches refine replaced by theirs.
  std::vector<std::array<uint32_t, 3>> leaves;
  mesh_.deepest_level = 0;
  for (uint32_t t : base) {
    const TriangleId id = f.id(t);
    if (id.level() == info_.level && deep_->subdivided.contains(id.raw())) {
      collect_deep(id, leaves);
    } else {
      leaves.push_back(f.corners(t));
      mesh_.deepest_level = std::max(mesh_.deepest_level, id.level());
    }
  }
  // A hanging vertex on a leaf's edge is a corner of a finer drawn leaf next to it.
  drawn_vertex_.assign(all, false);
  for (const auto& c : leaves) {
    for (uint32_t v : c) drawn_vertex_[v] = true;
  }
  mesh_.indices.clear();
  mesh_.drawn_leaves = leaves.size();
  for (const auto& c : leaves) emit_leaf(c[0], c[1], c[2]);
}

const Vec3& ClientCore::position(uint32_t v) const {
  const uint32_t n = forest_->vertex_count();
  return v < n ? forest_->position(v) : deep_->position[v - n];
}

// The held deep patches, coarse to fine, on the drawn leaves of level L: a patch whose face has
// no corners yet (the patches above it not held) is not drawn.
void ClientCore::build_deep(const std::vector<uint32_t>& base_leaves) {
  const SparseForest& f = *forest_;
  deep_ = std::make_unique<DeepMesh>();
  deep_->first = f.vertex_count();
  for (uint32_t t : base_leaves) {
    if (f.id(t).level() == info_.level) deep_->corners.emplace(f.id(t).raw(), f.corners(t));
  }
  std::vector<const DeepPatch*> order;
  for (const auto& [raw, patch] : deep_patches_) order.push_back(&patch);
  std::stable_sort(order.begin(), order.end(), [](const DeepPatch* x, const DeepPatch* y) {
    return x->id.level() < y->id.level();
  });
  for (const DeepPatch* patch : order) {
    if (!deep_->corners.contains(patch->id.raw())) continue;
    for (TriangleId face : patch->subdivided) {  // preorder: a face's corners come first
      const std::array<uint32_t, 3> c = deep_->corners.at(face.raw());
      std::array<uint32_t, 3> m{};
      for (int e = 0; e < 3; ++e)
        m[e] = deep_midpoint(*patch, face, e, c[(e + 1) % 3], c[(e + 2) % 3]);
      for (int k = 0; k < 4; ++k)
        deep_->corners.insert_or_assign(face.child(k).raw(), child_of(c, m, k));
      deep_->subdivided.insert(face.raw());
    }
  }
}

// The midpoint of edge (x, y), edge `edge` of `face`: made once, (v_x + v_y) / 2 + gamma quantum.
uint32_t ClientCore::deep_midpoint(const DeepPatch& patch, TriangleId face, int edge, uint32_t x,
                                   uint32_t y) {
  DeepMesh& d = *deep_;
  const auto [it, fresh] = d.midpoint.try_emplace(DeepMesh::edge_key(x, y), 0);
  if (!fresh) return it->second;
  auto value = [&](uint32_t v) { return v < d.first ? lambda_[v] : d.value[v - d.first]; };
  // decode_deep_patch checked that the patch carries every midpoint of its subdivided faces.
  const int64_t g = patch.gamma_of(edge_owner(forest_->shape(), face, edge)).value_or(0);
  const Vec3 p = edge_midpoint(position(x), position(y));
  d.position.push_back(p);
  d.value.push_back(linear_prediction(value(x), value(y)) + static_cast<double>(g) * info_.quantum);
  d.level.push_back(static_cast<uint8_t>(face.level() + 1));
  it->second = d.first + static_cast<uint32_t>(d.value.size() - 1);
  return it->second;
}

void ClientCore::collect_deep(TriangleId id, std::vector<std::array<uint32_t, 3>>& leaves) {
  if (!deep_->subdivided.contains(id.raw())) {
    leaves.push_back(deep_->corners.at(id.raw()));
    mesh_.deepest_level = std::max(mesh_.deepest_level, id.level());
    return;
  }
  for (int c = 0; c < 4; ++c) collect_deep(id.child(c), leaves);
}

// The drawn vertex at the midpoint of edge (x, y): the forest's, or one below L.
std::optional<uint32_t> ClientCore::mesh_midpoint(uint32_t x, uint32_t y) const {
  const SparseForest& f = *forest_;
  std::optional<uint32_t> mid;
  if (x < deep_->first && y < deep_->first)
    mid = f.find_vertex(edge_midpoint(f.position(x), f.position(y)));
  if (!mid) {
    const auto it = deep_->midpoint.find(DeepMesh::edge_key(x, y));
    if (it != deep_->midpoint.end()) mid = it->second;
  }
  if (mid && drawn_vertex_[*mid]) return mid;
  return std::nullopt;
}

// Triangle (a, b, c), counter-clockwise, drawn as core's leaf_fan.h cuts a leaf: an edge (bit set
// in `real`) is split where it holds a drawn vertex at its midpoint, which happens exactly when
// the face across it is drawn subdivided deeper (a Linear forest is not restricted, so a neighbour
// may be several levels finer). `emit(a, b, c)` is called for every piece drawn.
template <typename Emit>
void ClientCore::split_leaf(uint32_t a, uint32_t b, uint32_t c, unsigned real, Emit& emit) const {
  auto drawn_midpoint = [&](uint32_t x, uint32_t y) { return mesh_midpoint(x, y); };
  fan_leaf(a, b, c, real, drawn_midpoint, emit);
}

void ClientCore::emit_leaf(uint32_t a, uint32_t b, uint32_t c) {
  auto emit = [this](uint32_t x, uint32_t y, uint32_t z) {
    mesh_.indices.insert(mesh_.indices.end(), {x, y, z});
  };
  split_leaf(a, b, c, kAllEdges, emit);
}

// The held coefficients by triangle ids, for core's point synthesis walker: an absent vertex's
// gamma is zero, as in the sparse transform.
class ClientCore::HeldCoefficients final : public CoefficientSource {
 public:
  explicit HeldCoefficients(const ClientCore& core) : core_(core) {}
  double base_lambda(uint32_t k) const override { return core_.info_.root_lambda[k]; }
  double vertex_gamma(TriangleId owner, int edge) const override {
    const auto m = core_.midpoint(owner, edge);
    return m && *m < core_.gamma_.size() ? core_.gamma_[*m] : 0.0;
  }
  // With a local rule (kLocal, kLocalRefined) the walker takes the weights from ids, as
  // SparseTransform does, to the bit; with the paper's rule, the transform's local approximation
  // (client_core.h).
  std::optional<std::array<double, 2>> lifting_weights(TriangleId owner, int edge) const override {
    if (core_.info_.lifting != LiftingIntegrals::kFinest) return std::nullopt;
    const auto m = core_.midpoint(owner, edge);
    if (!m) return std::array<double, 2>{0, 0};  // absent: its gamma is zero anyway
    return core_.transform_->lifting_weights(*m);
  }

 private:
  const ClientCore& core_;
};

std::optional<uint32_t> ClientCore::midpoint(TriangleId owner, int edge) const {
  const auto t = forest_->find(owner);
  if (!t || !forest_->subdivided(*t)) return std::nullopt;
  // The midpoint of edge e of a face is corner e of its central child (base_shape.h).
  return forest_->corners(forest_->child(*t, 0))[edge];
}

// The deepest present triangle that has vertex v as a corner, and v's slot in it: lambda there is
// what the sparse synthesis gives v (no gamma deeper touches it). Corner s of a face is corner s
// of its child s + 1 (base_shape.h), and the faces around v at a level are its corner ring.
Corner ClientCore::deepest_corner(uint32_t v) {
  const SparseForest& f = *forest_;
  Corner at;
  if (f.vertex_level(v) == 0) {
    const BaseShape& shape = f.shape();
    for (uint32_t r = 0; r < shape.root_count() && !at.valid(); ++r) {
      for (int s = 0; s < 3; ++s) {
        if (shape.faces[r][static_cast<size_t>(s)] == v) at = {TriangleId::root(r), s};
      }
    }
  } else {
    const IdEdge o = f.origin(v);
    at = {o.id.child(0), o.edge};
  }
  for (;;) {
    const CornerRing ring = corner_ring(*geometry_, at);
    bool deeper = false;
    for (int k = 0; k < ring.count && !deeper; ++k) {
      const auto t = f.find(ring.corner[k].face);
      if (t && f.subdivided(*t)) {
        at = {ring.corner[k].face.child(ring.corner[k].slot + 1), ring.corner[k].slot};
        deeper = true;
      }
    }
    if (!deeper) return at;
  }
}

double ClientCore::elevation(LatLon p) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!std::isfinite(p.lat) || !std::isfinite(p.lon) || std::abs(p.lat) > 90) return nan;
  const Vec3 u = to_unit_vector(p);
  const SparseForest& f = *forest_;
  std::optional<TriangleId> id = locate(f.shape(), u, 0);
  if (!id) return nan;
  synthesise();  // the drawn leaves and their hanging vertices
  uint32_t t = *f.find(*id);
  // Down the drawn quadtree to the leaf: O(level) steps, each a location at the next level.
  while (drawn_subdivided(t)) {
    const int next = f.id(t).level() + 1;
    const std::optional<TriangleId> child = locate(f.shape(), u, next);
    if (!child || child->parent() != f.id(t)) break;
    t = *f.find(*child);
  }
  // The piece of the leaf that the mesh draws around u (fanned through the hanging midpoints):
  // the one whose smallest gnomonic barycentric weight of u is largest.
  std::array<uint32_t, 3> best{};
  double best_weight = -std::numeric_limits<double>::infinity();
  auto consider = [&](uint32_t a, uint32_t b, uint32_t c) {
    const Vec3 &pa = position(a), &pb = position(b), &pc = position(c);
    const double w =
        std::min({triple(u, pb, pc), triple(u, pc, pa), triple(u, pa, pb)}) / triple(pa, pb, pc);
    if (w > best_weight) {
      best_weight = w;
      best = {a, b, c};
    }
  };
  if (const auto deep = deep_leaf(f.id(t), u)) {
    // Below L the mesh's values are the deep patches' own (Linear from the synthesised corners).
    split_leaf((*deep)[0], (*deep)[1], (*deep)[2], kAllEdges, consider);
    return interpolate_gnomonic(u, position(best[0]), position(best[1]), position(best[2]),
                                mesh_.values[best[0]], mesh_.values[best[1]],
                                mesh_.values[best[2]]);
  }
  const auto& c = f.corners(t);
  split_leaf(c[0], c[1], c[2], kAllEdges, consider);
  if (info_.lifting == LiftingIntegrals::kFinest && is_lifted(info_.basis)) transform();
  // Each corner's value, walked from the coefficients in O(level) (point_synthesis.h), without a
  // synthesis of the whole forest.
  const PointSynthesis walk(info_.shape, info_.basis, info_.lifting, info_.level);
  const HeldCoefficients held(*this);
  std::array<double, 3> value{};
  for (int k = 0; k < 3; ++k) {
    if (best[k] >= f.vertex_count()) {  // a deep neighbour's midpoint hanging on the leaf's edge
      value[k] = mesh_.values[best[k]];
      continue;
    }
    const Corner at = deepest_corner(best[k]);
    value[k] = walk.corner_values(held, at.face, at.face.level())[at.slot];
  }
  return interpolate_gnomonic(u, position(best[0]), position(best[1]), position(best[2]), value[0],
                              value[1], value[2]);
}

// The drawn leaf below L that holds u, when the level-L leaf `id` is refined by deep patches.
std::optional<std::array<uint32_t, 3>> ClientCore::deep_leaf(TriangleId id, const Vec3& u) const {
  if (id.level() != info_.level || !deep_->subdivided.contains(id.raw())) return std::nullopt;
  while (deep_->subdivided.contains(id.raw())) {
    const std::optional<TriangleId> child = locate(forest_->shape(), u, id.level() + 1);
    if (!child || child->parent() != id) break;
    id = *child;
  }
  return deep_->corners.at(id.raw());
}

Stats ClientCore::stats() const {
  Stats s;
  s.coefficients = held_coefficients_;
  s.patches = patches_.size() + deep_patches_.size();
  s.vertices = forest_->vertex_count() + (deep_ ? deep_->value.size() : 0);
  uint64_t deep_bytes = 0;
  for (const auto& [raw, p] : deep_patches_) {
    s.coefficients += p.gamma.size();
    deep_bytes += p.gamma.capacity() * sizeof(int64_t) + p.midpoint.capacity() * sizeof(IdEdge) +
                  p.subdivided.capacity() * sizeof(TriangleId) + sizeof(DeepPatch) + 64;
  }
  if (deep_) {
    deep_bytes += (deep_->position.capacity() * sizeof(Vec3) +
                   deep_->value.capacity() * sizeof(double) + deep_->level.capacity()) +
                  (deep_->midpoint.size() + deep_->subdivided.size()) * 32 +
                  deep_->corners.size() * 40;
  }
  s.triangles = mesh_.indices.size() / 3;
  s.drawn_leaves = mesh_.drawn_leaves;
  s.bytes_held =
      forest_->memory_bytes() + held_bytes_ +
      patches_.size() * (sizeof(HeldPatch) + 4 * sizeof(void*)) +
      (gamma_.capacity() + lambda_.capacity() + mesh_.values.capacity()) * sizeof(double) +
      (mesh_.positions.capacity() + mesh_.heights.capacity()) * sizeof(float) +
      mesh_.levels.capacity() + mesh_.indices.capacity() * sizeof(uint32_t) +
      (transform_ ? transform_->memory_bytes() : 0) + geometry_->memory_bytes() + deep_bytes +
      mesh_.points.capacity() * sizeof(double);
  return s;
}

}  // namespace spherelet::client
