#pragma once

// Cesium's quantized-mesh-1.0 terrain format (docs/http.md, "Quantized mesh"): a header (the
// tile's centre, height range, bounding sphere and horizon occlusion point, in body-fixed
// Cartesian metres on the body's ellipsoid), the vertices' u, v (0..32767 across the tile) and
// heights (0..32767 across the range) zigzag-delta coded, triangles by high-water-mark indices, the
// four edges' vertex lists (from which Cesium builds its skirts), and the oct-encoded vertex
// normals extension. Here the mesh is a rows x columns grid of posts over a geographic tile.

#include <string>
#include <string_view>

#include "spherelet/core/region.h"
#include "spherelet/service/elevation_grid.h"

namespace spherelet::server {

// The ellipsoid a tile's header and vertices are placed on: semi-axes a (equatorial) and b
// (polar), and its first eccentricity squared 1 - b^2 / a^2 (WGS 84's as defined, not as computed
// from the rounded b).
struct MeshEllipsoid {
  double a = 6378137.0, b = 6356752.3142451793;  // WGS 84, the ellipsoid Cesium draws the earth on
  double e2 = 6.69437999014e-3;
};
// The earth's: WGS 84 (the forest's radius is the earth's mean radius, but Cesium's globe is WGS
// 84); any other body's: the sphere of the forest's radius, the datum its heights are above
// (CesiumJS draws it on new Ellipsoid(r, r, r)).
MeshEllipsoid mesh_ellipsoid(std::string_view body, double radius);

// `g` (vertex_grid over `box`, rows from the north) as a quantized-mesh-1.0 tile, with the
// octvertexnormals extension when `normals`, on ellipsoid `e`. NaN posts are written at 0 m.
// REQUIRES: g.width, g.height >= 2; g from vertex_grid(box).
std::string encode_quantized_mesh(const ElevationGrid& g, const LatLonBox& box, bool normals,
                                  const MeshEllipsoid& e = {});

}  // namespace spherelet::server
