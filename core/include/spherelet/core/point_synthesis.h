#pragma once

// Point synthesis: the value of a wavelet expansion at one point, straight from its coefficients,
// in O(level) time and memory, without synthesising the forest. The answer is the one that
// point_evaluation.h gives on the array that WaveletTransform::synthesise makes to the finest
// level L (gnomonic barycentric interpolation for vertex bases, constant per finest triangle for
// face bases), optionally with every gamma new at levels > cut treated as zero: the
// level-of-detail answer a server gives for a requested accuracy.
//
// Synthesis (section 3.2) is local: a scaling coefficient lambda_{j+1,k} depends only on a few
// coefficients of level j near k. Walking from the point's finest triangle up to the roots
// collects, per level, the (vertex or face, level) pairs the answer depends on; this set stays of
// bounded size because stencils have bounded radius, so the cost is O(level). Walking back down
// computes exactly those lambdas.
//
// Vertex bases (sections 3.4, 3.5) are walked on triangle ids alone, by one walker (PointSynthesis)
// whatever holds the coefficients: a dense array (DenseCoefficients), a forest file (the store's
// StoreGammas) or a client's patches. A vertex of level j is a corner of a level-j triangle id;
// a corner of a level-(j+1) face is either old (the parent's vertex its child keeps) or the
// midpoint of one of the parent's edges, predicted from the sites of Figure 5 around the edge's
// owner (id_stencil.h). An old vertex u keeps lambda_{j,u} minus the primal lifting terms
// s_{j,u,m} gamma_{j,m} of the new vertices m on its edges (SynthesisI); a new vertex m gets
// gamma_{j,m} plus its prediction (SynthesisII). The lifting weights come from the source when it
// holds them (the paper's rule needs the whole forest), otherwise from the local rule's integrals
// of the rings of ids around each vertex (id_geometry.h), or the refined local rule's from ids a
// few levels below it (lifting_integrals.h). Geometry comes from IdGeometryCache,
// bit-identical to the dense forest's, so the walker agrees with the dense transform to rounding.
//
// Face bases (section 3.6) are walked on a dense forest: the path of triangles from the root down,
// plus, for lifted Bio-Haar, the aunts that lift each parent's gammas.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/basis.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/triangle_id.h"
#include "spherelet/core/vec3.h"
#include "spherelet/core/wavelet_transform.h"

namespace spherelet {

// Where point synthesis reads coefficients, named by triangle ids. Implementations must be safe
// to call from several threads at once; an absent coefficient is zero.
class CoefficientSource {
 public:
  virtual ~CoefficientSource() = default;
  // lambda_{0,k}: base vertex k (vertex bases) or root k (face bases).
  virtual double base_lambda(uint32_t k) const = 0;
  // Vertex bases: gamma of the vertex new at level owner.level() + 1 at the midpoint of edge
  // `edge` of `owner`, the face that owns that midpoint (id_stencil.h's edge_owner).
  virtual double vertex_gamma(TriangleId owner, int edge) const = 0;
  // Face bases: gamma_{j,1..3} of `face` (of level j) for its children 1, 2, 3. None by default.
  virtual std::array<double, 3> face_gammas(TriangleId face) const;
  // The lifted vertex bases' weights {s_{j,v1,m}, s_{j,v2,m}} of that same vertex m (v1, v2 the
  // corners (edge + 1) % 3 and (edge + 2) % 3 of `owner`), when the source holds them; nullopt
  // (the default) lets the walker take them by the local rules from ids (basis.h's kLocal and
  // kLocalRefined).
  virtual std::optional<std::array<double, 2>> lifting_weights(TriangleId owner, int edge) const;
};

// What one query did, for benchmarks and the O(level) claim.
struct PointSynthesisCount {
  size_t lambdas = 0;       // (vertex or face, level) values computed
  size_t coefficients = 0;  // coefficient reads from the source
};

// The walker of the vertex bases on triangle ids. Thread-safe: scratch is per call, and the
// geometry and integral caches are per thread.
class PointSynthesis {
 public:
  // REQUIRES (throws std::invalid_argument): a vertex basis, 0 <= level <= TriangleId::kMaxLevel.
  // With the paper's lifting rule (kFinest) every source must supply lifting_weights (the walker
  // throws std::logic_error when one does not): its integrals rest on the whole forest.
  PointSynthesis(ShapeKind shape, Basis basis, LiftingIntegrals lifting, int level);

  const BaseShape& shape() const { return *shape_; }
  // Makes now the process-wide tables its walks read (the refined rule's integrals of the levels
  // down to level() - 2, at most 8: about a second at level 10), so that a server's first query
  // does not wait for them. Thread-safe.
  void prepare() const;
  int level() const { return level_; }

  // The value at p synthesised to level(), with the gammas new at levels > cut_level taken as
  // zero (cut_level = level() keeps every gamma). nullopt outside the shape (the hemisphere's
  // south) or for a non-finite (or zero) point. Throws std::invalid_argument for cut_level
  // outside 0..level(). When `count` is given, the work done is added to it.
  std::optional<double> value_at(const CoefficientSource& c, LatLon p, int cut_level,
                                 PointSynthesisCount* count = nullptr) const;
  std::optional<double> value_at(const CoefficientSource& c, const Vec3& p, int cut_level,
                                 PointSynthesisCount* count = nullptr) const;

  // lambda_{t.level()} at the three corners of t (in its slot order), with the gammas new at
  // levels > cut_level taken as zero. REQUIRES: belongs_to(shape(), t), t.level() <= level(),
  // 0 <= cut_level <= level() (throws std::invalid_argument otherwise).
  std::array<double, 3> corner_values(const CoefficientSource& c, TriangleId t, int cut_level,
                                      PointSynthesisCount* count = nullptr) const;
  // corner_values of each of `tops`, in order, in one walk that computes each vertex the tops'
  // corners depend on once (neighbouring triangles share most: a tile's few thousand triangles
  // cost about what their distinct vertices do, not a walk from the roots each). Equal to
  // corner_values of each alone, bit for bit. REQUIRES: every top belongs_to(shape()), all of one
  // level <= level(), 0 <= cut_level <= level() (throws std::invalid_argument otherwise).
  std::vector<std::array<double, 3>> corner_values(const CoefficientSource& c,
                                                   std::span<const TriangleId> tops, int cut_level,
                                                   PointSynthesisCount* count = nullptr) const;

  // value_at for a unit vector q, taken as it is. REQUIRES: |q| = 1, 0 <= cut_level <= level().
  std::optional<double> value_at_unit(const CoefficientSource& c, const Vec3& q, int cut_level,
                                      PointSynthesisCount* count = nullptr) const;

 private:
  void check_cut(int cut_level) const;

  const BaseShape* shape_;
  Basis basis_;
  LiftingIntegrals lifting_;
  int level_;
};

// The prefix layout of wavelet_transform.h, read in place (nothing is copied; `c` must outlive
// it), with the transform's own lifting weights. Throws std::invalid_argument when `c` is shorter
// than the forest's finest level needs.
class DenseCoefficients final : public CoefficientSource {
 public:
  DenseCoefficients(const WaveletTransform& transform, std::span<const double> c);

  double base_lambda(uint32_t k) const override { return c_[k]; }
  double vertex_gamma(TriangleId owner, int edge) const override;
  std::array<double, 3> face_gammas(TriangleId face) const override;
  std::optional<std::array<double, 2>> lifting_weights(TriangleId owner, int edge) const override;

 private:
  // The dense number of the vertex at the midpoint of edge `edge` of `owner`.
  uint32_t midpoint(TriangleId owner, int edge) const;

  const WaveletTransform* transform_;
  const GeodesicForest* forest_;
  std::span<const double> c_;
};

// The value at p of the expansion with coefficients `c` on `transform`'s forest: PointSynthesis
// for the vertex bases, the dense face walk for the face bases; as PointSynthesis::value_at.
std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    LatLon p, int cut_level, PointSynthesisCount* count = nullptr);
std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    const Vec3& p, int cut_level,
                                    PointSynthesisCount* count = nullptr);

// Every gamma kept: cut_level = the forest's level.
std::optional<double> synthesise_at(const WaveletTransform& transform, const CoefficientSource& c,
                                    LatLon p);

}  // namespace spherelet
