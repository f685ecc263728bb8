#pragma once

// The canonical order of patch_layout.h computed from triangle ids alone, for a client that holds
// no dense forest (the browser's sparse forest): which edge midpoints, named by the face of level
// l-1 and the edge, the gammas of a patch belong to. Walking the faces of each level of the band in
// quadtree order and their edges 0, 1, 2, a midpoint is the patch's when its face owns the edge:
// the face with the smaller quadtree index of the two that share it, or the only one on the
// hemisphere's rim (patch_layout.h, "Ownership"). PatchLayout::patch_vertices gives the same
// vertices in the same order (tested by position on every shape).
//
// Nothing here sizes a table by 4^level of the forest: a patch costs time proportional to the
// faces inside its own triangle.

#include <vector>

#include "spherelet/core/id_geometry.h"
#include "spherelet/core/point_location.h"
#include "spherelet/core/triangle_id.h"

namespace spherelet {

// The patch levels, coarse to fine, of a forest of finest level L cut in bands of `band` levels
// aligned on L (patch_layout.h, "Bands"): {0, 1, 4, 7} for L = 10, band 3. Empty unless
// 1 <= band and 1 <= L <= TriangleId::kMaxLevel.
std::vector<int> patch_levels_for(int finest_level, int band);
// The last level of the band a patch of `level` refines, or -1 when `level` is not a patch level.
int band_end_for(int finest_level, int band, int level);

// The owned midpoints of the patch of t, whose band ends at `last_level`, in canonical order: each
// is (face of level l-1, edge), its vertex the midpoint of that edge (corner `edge` of the face's
// central child). REQUIRES: belongs_to(geometry's shape, t), t.level() < last_level <= 29.
std::vector<IdEdge> patch_edges(IdGeometryCache& geometry, TriangleId t, int last_level);
std::vector<IdEdge> patch_edges(const BaseShape& shape, TriangleId t, int last_level);

}  // namespace spherelet
