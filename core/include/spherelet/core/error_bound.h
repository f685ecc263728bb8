#pragma once

// Error bounds for truncated expansions, the arithmetic behind ../shared/DESIGN.md's promise.
//
// Leaving out the gammas of the levels above c changes the synthesis at a vertex v by
// sum_m gamma_m psi_m(v). Running the synthesis with every weight and every gamma replaced by its
// magnitude (and nothing below level c) gives, by the triangle inequality at each lifting step,
//   U_c(v) >= sum_{m new above c} |gamma_m| |psi_m(v)|,
// a bound that holds whichever subset of those gammas a client lacks. The stop bound of a face T
// of level c is the largest U_c over the finest vertices of T.

#include <span>
#include <vector>

#include "spherelet/core/huge_page_allocator.h"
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

// The largest of `finest` (one value per finest vertex) over the vertices of each face of level
// j, faces in quadtree order. REQUIRES: 0 <= j <= L.
std::vector<float> face_maxima(const GeodesicForest& forest, std::span<const double> finest, int j);

}  // namespace spherelet
