#pragma once

// The refined local rule for the lifted vertex bases' integrals (basis.h's
// LiftingIntegrals::kLocalRefined; section 3.5), one rule computed by two engines that agree to
// the bit: on ids (RefinedIntegrals: sparse forests, point synthesis, clients) and on the arrays of
// a dense forest (refined_integrals: VertexTransform).
//
// The one-point rule at a vertex's own level (kLocal) is exact for the hat functions but not for
// the other scaling functions: Butterfly's integrals differ from it by a few per cent around the
// base vertices, Quadratic's by a factor of 0.5 to 3.5 (even of sign on the tetrahedron) near the
// coordinate planes, where its weights stop being about 1/4 each to reproduce the squares, at
// every level. The rule takes the refinement relation (section 3.5)
//
//   phi_{l,v} = phi_{l+1,v} + sum_m s~_{l,v,m} phi_{l+1,m}
//
// a few levels down from the vertex's own level, over every vertex m whose stencil holds v (of a
// forest or not: virtual vertices, from ids), and the one-point rule there:
//
//   J_n(l, v) = A_n(v)                                                 when l = n,
//   J_n(l, v) = [sum_(m, k) s~_k(m) J_n(l+1, m)] + J_n(l+1, v)         when l < n,
//
// with A_n(v) a third of the area of each level-n face around v, summed in the order of the
// faces' numbers from zero (quadrature.h's vertex_areas, bit for bit), and the terms (m, k) of the
// bracket, m new at level l+1 and k a slot of its prediction (prediction.h, after the
// hemisphere's boundary rules) that reads v, added one at a time from zero in the order of the
// dense forest's vertex numbers (m's owner's number, then the owner's edge:
// GeodesicForest::subdivide) and then of k; v's own term last. That is the order in which a
// coarsening loop over the dense forest's new vertices meets them, and one that a vertex and its
// ids determine, so both engines round alike (own term last lets the dense engine's virtual level
// sum its areas in one sweep). Then, with n = max(l + depth, floor),
//
//   I_{l,v} = J_n(l, v), extrapolated in n (Richardson) from J_{n-1}, J_{n-2} by the ratios of
//   RefinedRule (the errors of J_n shrink about 4x per level for Butterfly and Quadratic),
//
// and the lifting weights are section 3.5's s_{j,k,m} = I_{j+1,m} / (2 I_{j,k}). The depth is
// each predictor's (refined_rule); the floor keeps the coarse levels, where a vertex's support
// is a large part of the sphere and a few levels say little, to start at level 6.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/basis.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/id_geometry.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

struct PredictionStencil;  // vertex_transform.h

// The rule of one predictor.
struct RefinedRule {
  int depth = 0;                  // levels of refinement below a vertex's own
  int floor = 6;                  // the start level is never above this one
  int extrapolations = 0;         // Richardson steps, 0..2
  std::array<double, 2> ratio{};  // the error ratio per level each step removes
};
// Linear: depth 0 (the hat functions' one-point rule is exact on flat triangles), one step of
// 1/16. Butterfly: depth 1, one step of 1/4. Quadratic: depth 3, steps of 1/4 and 1/8.
// REQUIRES: kind != Predictor::kLazy.
const RefinedRule& refined_rule(Predictor kind);
// n = max(level + depth, floor).
int refined_start(const RefinedRule& rule, int level);
// I from fold[i] = J_{start - i}(level, v), read for i <= min(extrapolations, start - level).
double refined_estimate(const RefinedRule& rule, int level, int start,
                        const std::array<double, 3>& fold);

// A_n(v) at corner v of level n: the thirds of the areas of the faces around v in the order of
// the faces' numbers, from zero; vertex_areas' bits. REQUIRES: as corner_ring.
double indexed_one_point(IdGeometryCache& geometry, Corner v);

// The rule on triangle ids: any vertex of any level, present in a forest or not, in time
// independent of the level (a few rings per level of depth). Values are memoised in fixed-size
// direct-mapped caches (2^log2_slots folds), so memory stays bounded and an answer does not
// depend on what was asked before. Not thread-safe: one per thread.
class RefinedIntegrals {
 public:
  // REQUIRES: kind != Predictor::kLazy. The levels up to table_level (at least the rule's
  // floor - depth) are read from a dense table of them made once per process (the dense rule
  // below, the same bits): a table to level 8 takes about 0.8 s, 400 MB while it is made and
  // 7 MB of values with a 40 MB index after, and spares a server the folds of the levels most
  // of its queries walk through.
  RefinedIntegrals(const BaseShape& shape, Predictor kind, int log2_slots = 15,
                   int table_level = 0);
  ~RefinedIntegrals();
  RefinedIntegrals(const RefinedIntegrals&) = delete;
  RefinedIntegrals& operator=(const RefinedIntegrals&) = delete;

  // I_{l,v}, l = v.face.level(). REQUIRES: belongs_to(shape, v.face), v.valid(); `position`
  // is v's (its bits: IdGeometryCache's).
  double at(Corner v);
  double at(Corner v, const Vec3& position);
  // J_start(l, v) (above), for tests. REQUIRES: start >= v.face.level().
  double fold(int start, Corner v, const Vec3& position);

  IdGeometryCache& geometry();
  int table_level() const;
  size_t memory_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Makes the process's dense table of the levels up to table_level (RefinedIntegrals) now, if no
// engine has yet, so that the first query that reads it does not wait for it. Thread-safe.
void make_refined_table(ShapeKind shape, Predictor kind, int table_level);

// The rule on a dense forest: calls visit(l, I_{l,.}) with I_{l,v} for every vertex v <
// vertex_count(l), for l = 0, 1, ..., forest.level() in turn. `prediction[j]` is the stencil of
// the vertices new at level j+1 (VertexTransform::prediction(j)) for j < forest.level(), of
// `kind`. The folds run over the forest's arrays, or, below its finest level, over a deeper
// temporary forest when that has at most `temporary_vertices` vertices, else over one virtual
// level made from the finest one's faces, and deeper than that on ids (RefinedIntegrals; only
// Quadratic's depth 3 goes there: slow, docs/core.md). Every way gives the same bits.
inline constexpr uint64_t kRefinedTemporaryVertices = 3'000'000;  // icosahedron level 9
void refined_integrals(const GeodesicForest& forest, Predictor kind,
                       std::span<const PredictionStencil> prediction,
                       const std::function<void(int, std::span<const double>)>& visit,
                       uint64_t temporary_vertices = kRefinedTemporaryVertices);

}  // namespace spherelet
