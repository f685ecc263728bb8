#pragma once

// SparseTransform: analysis and synthesis on a sparse forest (sparse_forest.h) for every basis,
// with the filters that rest on integrals computed from what the forest holds (SparseQuadrature),
// and section 5's thresholding of its coefficients.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "spherelet/core/basis.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/sparse_forest.h"
#include "spherelet/core/threshold.h"

namespace spherelet {

// How the filters that rest on integrals are computed (section 3.5's I_{j,k} for the lifted
// vertex bases; the face bases' areas and, for lifted Bio-Haar, the moments of x^2, y^2, z^2).
struct SparseQuadrature {
  // -1: at each vertex's or face's finest present level, then coarsened as the dense transform
  //     coarsens (time and memory proportional to the forest). Where the forest is complete to
  //     its finest level these are the dense forest's values; elsewhere they are the same rules
  //     applied to a coarser local mesh.
  // >= forest.level(): as the dense forest of that level computes them, so that the transform
  //     equals WaveletTransform on GeodesicForest(shape, level). Time and memory grow as 4^level
  //     near coarse vertices: for tests and small levels.
  // For the lifted vertex bases with lifting == kLocal, `level` does not matter: I_{j,k} is the
  // one-point rule at level j, computed from the ids around the vertex whether or not those faces
  // are present, so the weights equal the dense transform's with kLocal on any forest. The same
  // holds for kLocalRefined (lifting_integrals.h), whose I_{j,k} come from ids a few levels
  // below j.
  int level = -1;
  LiftingIntegrals lifting = LiftingIntegrals::kFinest;
};

// Analysis and synthesis on a sparse forest, one slot per vertex (vertex bases) or per triangle
// (face bases) in the forest's numbering:
// - Vertex bases: before analysis and after synthesis, slot v holds lambda of vertex v at the
//   finest level it is present at; after analysis, the base vertices' slots hold lambda_0 and
//   every other slot the gamma of the level the vertex is new at.
// - Face bases: before analysis, a leaf's slot holds its lambda (its average; interior slots are
//   ignored); after synthesis every triangle's slot holds its lambda. After analysis the roots
//   hold lambda_0, child m = 1..3 of a subdivided face holds gamma_{j,m} (section 3.6 stores them
//   "with the children") and every central child holds 0.
// Given the same filters (SparseQuadrature{L}, or for the vertex bases SparseQuadrature{.lifting =
// kLocal} against the dense transform with kLocal, and likewise kLocalRefined), synthesis gives
// the values of the dense
// synthesis at level L of the same coefficients with every absent one zero, and analysis inverts
// it.
class SparseTransform {
 public:
  // Throws std::invalid_argument when the forest's restriction is weaker than the basis needs or
  // the quadrature level is below the forest's. The forest must outlive the transform; refining
  // it afterwards makes analyse/synthesise throw until extend() is called.
  SparseTransform(const SparseForest& forest, Basis basis, SparseQuadrature quadrature = {});

  // Brings the transform up to date after its forest was refined, with the filters a transform
  // made afresh on the forest would have, to the bit (identical()). A forest only grows and a
  // new vertex is numbered after every old one, so each level's lists are extended in place:
  // - vertex bases: only the new vertices' stencils are made (an old vertex's sites were present
  //   when it was made, section 4.1, and do not move);
  // - lifted vertex bases with the local rules (kLocal, kLocalRefined): only the new vertices'
  //   weights, since I_{j,k} comes from ids alone, so no old weight changes;
  //   with the paper's rule (integrals at the finest present level) every weight is made again;
  // - face bases: everything is made again (areas of refined leaves change).
  // Throws as the constructor does (a quadrature level now below the forest's).
  void extend();
  // Whether both hold the same filters to the bit (for tests of extend()).
  bool identical(const SparseTransform& other) const;

  Basis basis() const { return basis_; }
  LiftingIntegrals lifting_integrals() const { return lifting_; }
  const SparseForest& forest() const { return *forest_; }
  size_t coefficient_count() const;

  // In place. Throw std::invalid_argument for an array shorter than coefficient_count() or a
  // forest changed since the transform was made.
  void analyse(std::span<double> c) const;
  void synthesise(std::span<double> c) const;

  // The primal lifting weights s_{j,v1,m}, s_{j,v2,m} of vertex m (section 3.5); zero for the
  // unlifted bases and the base vertices.
  std::array<double, 2> lifting_weights(uint32_t m) const;
  // The lifted Bio-Haar weights of a subdivided triangle t, as FaceTransform::lifting_weights.
  std::span<const double, 9> face_lifting_weights(uint32_t t) const;

  // sqrt(supp psi) of each slot's wavelet as section 5 (threshold.h) takes it, 0 for the slots of
  // scaling coefficients and central children.
  FlatVector<double> supports() const;

  // Bytes held by the filters.
  size_t memory_bytes() const;

 private:
  struct VertexLevel {
    std::vector<uint32_t> vertex;  // vertices new at level j+1
    std::vector<uint32_t> site;    // sites per vertex, `sites` each
    std::vector<double> weight;    // Quadratic only, 4 per vertex
    std::vector<double> lift;      // lifted only: s_v1, s_v2 per vertex
  };
  struct FaceLevel {
    std::vector<uint32_t> face;                 // subdivided faces of level j
    std::vector<std::array<uint32_t, 3>> aunt;  // lifted only
    std::vector<std::array<double, 9>> lift;    // lifted only
  };

  void check(std::span<const double> c) const;
  void build_vertex();
  void add_vertices(uint32_t first);
  void add_stencils(const std::vector<size_t>& from);
  void build_lifting_at_level(int stop);
  void build_lifting_locally();
  void build_lifting_by_local_rule(const std::vector<size_t>& from);
  void build_lifting_by_refined_rule(const std::vector<size_t>& from);
  void build_face(SparseQuadrature q);
  std::vector<std::array<double, 3>> face_quadrature(
      const std::vector<std::vector<uint32_t>>& by_level, SparseQuadrature q);
  void build_face_lifting(const std::vector<std::array<double, 3>>& moment);
  void predict(std::span<double> c, int j, double sign) const;
  void update(std::span<double> c, int j, double sign) const;
  void face_average(std::span<double> c, int j) const;
  void face_split(std::span<double> c, int j) const;
  void face_lift(std::span<double> c, int j, double sign) const;

  friend FlatVector<double> synthesise_on_dense(const SparseTransform& t, std::span<const double> c,
                                                const GeodesicForest& dense);

  const SparseForest* forest_;
  Basis basis_;
  SparseQuadrature quadrature_;
  LiftingIntegrals lifting_;
  int sites_ = 0;
  uint32_t triangles_ = 0, vertices_ = 0;  // the forest's size when the transform was made
  std::vector<VertexLevel> vertex_levels_;
  std::vector<FaceLevel> face_levels_;
  std::vector<double> area_;          // face bases: per triangle
  std::vector<uint32_t> lift_index_;  // vertex: per vertex, its entry in its level's lists
};

// Section 5's thresholding of an analysed sparse array: zeroes each gamma with
// |gamma| sqrt(supp psi) < eps * range; counts as threshold.h does (kept: nonzero gammas plus the
// root scaling coefficients; total: all coefficients, i.e. vertices, or roots + 3 per subdivided
// triangle).
ThresholdCount apply_threshold(const SparseTransform& t, std::span<double> c, double eps,
                               double range);

}  // namespace spherelet
