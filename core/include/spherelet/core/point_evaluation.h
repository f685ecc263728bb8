#pragma once

// The value a dense expansion takes at any point, in O(level): locate the finest triangle that
// holds the point, then interpolate there. Vertex bases interpolate their finest scaling
// coefficients linearly along the triangle (gnomonic barycentric weights, exact along its great-
// circle edges); face bases are constant on each finest triangle (section 3.6).

#include <optional>
#include <span>

#include "spherelet/core/basis.h"
#include "spherelet/core/geodesic_forest.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/vec3.h"

namespace spherelet {

// Linear interpolation along the triangle (a, b, c) of the values la, lb, lc at the central
// projection of q onto its plane (gnomonic barycentric weights): exact along the great-circle
// edges, so that neighbouring triangles agree on their shared edge. Every point evaluation uses
// this one formula, so they agree to the bit.
inline double interpolate_gnomonic(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c,
                                   double la, double lb, double lc) {
  double w0 = triple(q, b, c), w1 = triple(q, c, a), w2 = triple(q, a, b);
  const double sum = w0 + w1 + w2;
  w0 /= sum;
  w1 /= sum;
  w2 /= sum;
  return w0 * la + w1 * lb + w2 * lc;
}

// `lambda` holds the finest level's scaling coefficients (a synthesised array): one per vertex
// for vertex bases, one per face for face bases. nullopt outside the shape (the hemisphere's
// south) or for a non-finite point. REQUIRES: lambda.size() >= the finest level's count.
std::optional<double> evaluate(const GeodesicForest& forest, Basis basis,
                               std::span<const double> lambda, LatLon p);

// The same value, for a walk through nearby points (a raster row, say): `hint` holds the finest
// face of the previous point (or any face, at first) and is updated. A point in that face or one of
// its edge neighbours costs a few products instead of a location from the root; any other falls
// back to evaluate(). Vertex bases only. REQUIRES: hint < the finest level's face count.
std::optional<double> evaluate_near(const GeodesicForest& forest, std::span<const double> lambda,
                                    LatLon p, uint32_t& hint);

}  // namespace spherelet
