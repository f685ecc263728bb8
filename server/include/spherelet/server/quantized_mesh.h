#pragma once

// Cesium's quantized-mesh-1.0 terrain format (docs/http.md, "Quantized mesh"): a header (the
// tile's centre, height range, bounding sphere and horizon occlusion point, on the WGS 84
// ellipsoid, ECEF metres), the vertices' u, v (0..32767 across the tile) and heights (0..32767
// across the range) zigzag-delta coded, triangles by high-water-mark indices, the four edges'
// vertex lists (from which Cesium builds its skirts), and the oct-encoded vertex normals
// extension. Here the mesh is a rows x columns grid of posts over a geographic tile.

#include <string>

#include "spherelet/core/region.h"
#include "spherelet/service/elevation_grid.h"

namespace spherelet::server {

// `g` (vertex_grid over `box`, rows from the north) as a quantized-mesh-1.0 tile, with the
// octvertexnormals extension when `normals`. NaN posts are written at 0 m.
// REQUIRES: g.width, g.height >= 2; g from vertex_grid(box).
std::string encode_quantized_mesh(const ElevationGrid& g, const LatLonBox& box, bool normals);

}  // namespace spherelet::server
