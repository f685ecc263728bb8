#pragma once

// PatchLayout: how a dense forest's wavelet coefficients are cut into patches named by triangle
// (docs/design.md, "Patches"; the file format is docs/format.md).
//
// Bands. The levels 1..L of wavelet coefficients are grouped in bands of `band` levels, aligned on
// the finest level: with L = 10 and band = 3 the patch levels are 0, 1, 4, 7 and the bands they
// refine are (0, 1], (1, 4], (4, 7], (7, 10]. A patch belongs to one triangle T at a patch level a
// and carries the gammas of the vertices new in the band (a, b] that T owns.
//
// Ownership. A vertex m new at level l is the midpoint of an edge of level l-1 shared by faces A
// and B (only A on the hemisphere's rim); the face with the smaller quadtree index owns it. Every
// vertex has exactly one owner, so patches partition the coefficients, and a client can tell which
// vertex each value belongs to from the triangle name alone.
//
// Canonical order inside a patch (also the order in the store): by level l = a+1 .. b, then by the
// owning face of level l-1 in quadtree order, then by edge 0, 1, 2 of that face.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/basis.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/triangle_id.h"

namespace spherelet {

class PatchLayout {
 public:
  // REQUIRES: 1 <= band; forest.level() >= 1.
  PatchLayout(const GeodesicForest& forest, int band);

  const GeodesicForest& forest() const { return *forest_; }
  int band() const { return band_; }
  int finest_level() const { return forest_->level(); }

  // The patch levels, coarse to fine, e.g. {0, 1, 4, 7} for L = 10, band 3.
  const std::vector<int>& patch_levels() const { return patch_levels_; }
  bool is_patch_level(int level) const;
  // The last level of the band that a patch of `level` refines. REQUIRES: is_patch_level(level).
  int band_end(int level) const;
  // The patch level whose band holds wavelet level l (the vertices new at l), 1 <= l <= L.
  int patch_level_of(int l) const;

  // The vertices whose gammas the patch of `t` carries, in canonical order.
  // REQUIRES: is_patch_level(t.level()) and t a face of the forest's shape.
  std::vector<uint32_t> patch_vertices(TriangleId t) const;
  // How many faces of `level` there are per root: 4^level.
  static uint64_t faces_per_root(int level) { return uint64_t{1} << (2 * level); }

 private:
  const GeodesicForest* forest_;
  int band_;
  std::vector<int> patch_levels_;
  std::vector<int> band_end_;  // per level 0..L, for patch levels; -1 otherwise
  // For each face f of level l-1 and edge e, the vertex at the edge's midpoint, with kOwned set
  // when f owns it: owned_mid_[l-1][3 f + e].
  static constexpr uint32_t kOwned = 0x80000000u;
  std::vector<FlatVector<uint32_t>> owned_mid_;
};

// Writes the dequantized gammas of the patch of `t` (packing `bytes` of n coefficients,
// coefficient_codec.h) into their slots of `c` (the transform's prefix layout). False with a
// reason if the bytes do not decode or n is not the layout's count for t; `c` is then unchanged.
// REQUIRES: c.size() >= the finest level's vertex count.
bool apply_patch(const PatchLayout& layout, TriangleId t, std::span<const uint8_t> bytes, size_t n,
                 double quantum, std::span<double> c, std::string* error);

// How many steps across edges of a patch level the region rule's closure walks from a chosen
// triangle T: the most steps from T to a triangle of T's level on which one of the wavelets of
// T's patch is not zero (patch_layout_test measures the supports and checks these counts).
int closure_rings(Basis basis, ShapeKind shape);

}  // namespace spherelet
