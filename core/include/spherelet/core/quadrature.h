#pragma once

// Quadrature on the forest: the weights that turn samples into integrals and the rules that turn
// a function into the scaling coefficients of the finest level.
// - Vertex bases take point values (the duals are Diracs, section 3.3); the lifted integrals
//   I_{L,k} use the one-point rule of section 3.5, the area a vertex stands for.
// - Face bases take averages over spherical triangles (the dual is area^-1 times the indicator,
//   section 3.6), here with the 3-point edge-midpoint rule.

#include <array>
#include <functional>
#include <span>

#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/huge_page_allocator.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

using SphereFunction = std::function<double(const Vec3&)>;

// Exact spherical areas of the faces of level j.
FlatVector<double> face_areas(const GeodesicForest& forest, int j);

// The one-point weight of every vertex of level j: a third of the areas of the faces around it.
// The weights sum to the shape's area.
FlatVector<double> vertex_areas(const GeodesicForest& forest, int j);

// The one-point weight of a vertex from the areas of the faces around it, given in any order: a
// third of each, summed smallest first, so that every walk around the vertex (the dense forest's,
// or a sparse client's from triangle ids) gives the same bits. The local lifting rule (basis.h)
// takes its integrals so. REQUIRES (throws std::invalid_argument): areas.size() <= kMaxRing.
inline constexpr size_t kMaxRing = 16;
double ring_weight(std::span<const double> areas);
// ring_weight at every vertex of level j, walking the faces around each vertex across its edges:
// vertex_areas' values to rounding, in ring_weight's bits.
FlatVector<double> ring_vertex_areas(const GeodesicForest& forest, int j);

// The points and (equal) weights of the face rule: the edge midpoints, projected.
std::array<Vec3, 3> face_rule_points(const Vec3& a, const Vec3& b, const Vec3& c);

// The averages of x^2, y^2 and z^2 over every face of level j by the face rule; they sum to 1 in
// each face. The moments of lifted Bio-Haar (section 3.6) start from these.
FlatVector<std::array<double, 3>> face_square_moments(const GeodesicForest& forest, int j);

// lambda_{j,k} for a vertex basis: f at the vertices of level j.
FlatVector<double> sample_vertices(const GeodesicForest& forest, int j, const SphereFunction& f);
// lambda_{j,k} for a face basis: the face rule's average of f over each face of level j.
FlatVector<double> sample_faces(const GeodesicForest& forest, int j, const SphereFunction& f);

}  // namespace spherelet
