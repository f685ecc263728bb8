#pragma once

// Error bounds for truncated expansions, the arithmetic behind the error
// promise (docs/design.md, "The error bound"; docs/http.md).
//
// Leaving out the gammas of the levels above c changes the synthesis at a vertex v by
// sum_m gamma_m psi_m(v). Running the synthesis with every weight and every gamma replaced by its
// magnitude (and nothing below level c) gives, by the triangle inequality at each lifting step,
//   U_c(v) >= sum_{m new above c} |gamma_m| |psi_m(v)|,
// a bound that holds whichever subset of those gammas a client lacks. The stop bound of a face T
// of level c is the largest U_c over the finest vertices of T.

#include <atomic>
#include <cstdint>
#include <span>
#include <vector>

#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/patch_layout.h"
#include "spherelet/core/vertex_transform.h"

namespace spherelet {

// U_c at every finest vertex, from the gammas of `coefficients` (the transform's prefix layout;
// the scaling coefficients below vertex_count(c) are ignored). REQUIRES: 0 <= c <= L,
// coefficients.size() >= vertex_count(L).
FlatVector<double> truncation_magnitude(const VertexTransform& t,
                                        std::span<const double> coefficients, int c);

// The stop bounds of several cuts in one pass: result[k] = face_maxima(forest, U_{cuts[k]},
// cuts[k]), to the bit, with the magnitude syntheses sharing their stencil reads and the
// prediction split over the cores. Memory: cuts.size() doubles per finest vertex.
// REQUIRES: cuts ascending, each in [0, L]; coefficients.size() >= vertex_count(L).
std::vector<std::vector<float>> stop_bounds(const VertexTransform& t,
                                            std::span<const double> coefficients,
                                            std::span<const int> cuts);

// The stop bounds a forest file stores (docs/http.md, "Why the bound holds"), in two steps so that
// the builder can free the patch layout between them. With a_0 < ... < a_n the patch levels, S_P
// the synthesis of patch P's gammas alone and M the magnitude synthesis from a_n to L (as in
// truncation_magnitude), the bound of a face T of level a_k is the largest over T's finest
// vertices of
//   B_k = M( X_k at the vertices of level a_n, |gamma| above a_n ),
//   X_k(u) = sum of |S_P(u)| over the patches P of the levels a_k .. a_{n-1}   (X_n = 0).
// Beyond a_n the coarse patches' syntheses are pure prediction, so B_k >= sum over the patches P
// of levels >= a_k of |S_P(v)|: a bound on the error of lacking any set of whole patches above
// the cut that keeps the cancellation inside each coarse patch (the magnitude synthesis throws it
// away at every level it runs). B_n is U_{a_n}, to the bit.
//
// X_k for k < n, one vertex array of level a_n each. Each comes from one signed synthesis per
// colour of separated_colours(forest, a_k, 2 reach + 3), `reach` bounding how many steps across
// edges of level a_k a patch's synthesis reaches (closure_rings): two patches of one colour then
// never touch the same vertex. The sums do not depend on the core count.
// REQUIRES: &layout.forest() == &t.forest(); coefficients.size() >= vertex_count(L).
std::vector<FlatVector<double>> coarse_patch_magnitudes(const VertexTransform& t,
                                                        const PatchLayout& layout,
                                                        std::span<const double> coefficients,
                                                        int reach);
// The bounds B_k, one vector per patch level, faces in quadtree order. REQUIRES: patch_levels as
// PatchLayout's, coarse = coarse_patch_magnitudes(...) of the same forest and coefficients.
std::vector<std::vector<float>> patch_stop_bounds(const VertexTransform& t,
                                                  std::span<const int> patch_levels,
                                                  std::span<const double> coefficients,
                                                  std::span<const FlatVector<double>> coarse);

// The same channels B_k, kept at the vertices a client draws when it stops at a face T of level
// a_k and draws it flat (bounds against the source, format version 3; source_bound.h): T's
// corners, where it may lack the patches from a_k on (B_k), and the vertices inside T's edges,
// which finer neighbours hang there and which a client draws only when it holds the bands down to
// their own level (B at the first patch level at or above the vertex's level; 0 for vertices new
// in the finest band). The vertices inside T are not drawn when T is, so their B_k (the detail
// lacked, up to the whole relief) does not count. REQUIRES: as patch_stop_bounds.
std::vector<std::vector<float>> patch_drawn_bounds(const VertexTransform& t,
                                                   std::span<const int> patch_levels,
                                                   std::span<const double> coefficients,
                                                   std::span<const FlatVector<double>> coarse);

// The faces of level j coloured greedily in quadtree order so that two faces of one colour are
// more than `separation` steps apart across edges of level j (the hemisphere's walk does not
// cross its missing faces). Colours are 0, 1, ... REQUIRES: 0 <= j <= L, separation >= 0.
std::vector<uint32_t> separated_colours(const GeodesicForest& forest, int j, int separation);

// The largest of `finest` (one value per finest vertex) over the vertices of each face of level
// j, faces in quadtree order. REQUIRES: 0 <= j <= L.
std::vector<float> face_maxima(const GeodesicForest& forest, std::span<const double> finest, int j);

// The nearest float at or above `bound`: how every bound is stored, never below the true one.
float bound_to_float(double bound);

// slot = max(slot, bound_to_float(v)) for a slot holding a non-negative float's bits, by
// compare-and-swap: non-negative floats order as their bits, so workers can share slots and the
// result is the same whatever the order. REQUIRES: v >= 0.
void atomic_max_bound(std::atomic<uint32_t>& slot, double v);

}  // namespace spherelet
