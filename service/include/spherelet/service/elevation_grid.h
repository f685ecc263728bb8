#pragma once

// Grids of elevations from a forest, for clients that do not speak wavelets (docs/http.md, "Tiles",
// "Grids"): Web Mercator tiles and longitude/latitude grids, each value what a client holding the
// region's patches at the grid's error draws at the point (ForestService::elevations), so that a
// grid's stated bound is the region rule's own.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "spherelet/core/region.h"
#include "spherelet/service/forest_service.h"
#include "spherelet/service/web_mercator.h"

namespace spherelet {

struct ElevationGrid {
  int width = 0, height = 0;
  // Row by row from the north edge, west to east; NaN where the forest has no data.
  std::vector<double> values;
  // The largest of the points' bounds against the source (ForestService::elevations); 0 if the
  // forest covers none of them.
  double bound = 0;
  int level = 0;  // the finest level of coefficients any point used
};

// The error a tile is drawn at: half the ground width of a pixel at the tile's central latitude,
// about what a screen shows of it, on a body of `radius` metres (the forest's, ForestHeader).
double tile_max_error(const TileAddress& t, int pixels, double radius = kEarthRadius);

// The finest zoom worth asking of the forest: the first whose pixels, `pixels` to a tile, are no
// wider at the equator than an edge of its finest triangles (beyond it a map client overzooms).
int tile_max_zoom(const ForestService& service, int pixels);

// The tile's pixels, `pixels` x `pixels`, sampled at their centres (Web Mercator), at max_error.
// REQUIRES: check_tile(t, 30) is nullopt; pixels > 0; max_error >= 0.
ElevationGrid tile_grid(const ForestService& service, const TileAddress& t, int pixels,
                        double max_error);

// `box` as width x height cells of equal longitude and latitude steps (west > east crosses the
// antimeridian), sampled at their centres, at max_error.
// REQUIRES: check_box(box) is nullopt; width, height > 0; max_error >= 0.
ElevationGrid box_grid(const ForestService& service, const LatLonBox& box, int width, int height,
                       double max_error);

// `box` as columns x rows vertices evenly spaced from its west to its east edge and from its north
// to its south edge, both included (the posts of a heightmap or a mesh, so that two boxes that
// share an edge share its vertices exactly), at max_error. REQUIRES: check_box(box) is nullopt;
// columns, rows >= 2; max_error >= 0.
ElevationGrid vertex_grid(const ForestService& service, const LatLonBox& box, int columns, int rows,
                          double max_error);

// Cesium's geographic tiling scheme (quantized-mesh): two tiles at zoom 0, each zoom halving
// them, x eastwards from 180 W, y northwards from the south pole (TMS).
// Why (z, x, y) is no tile of it up to max_zoom, or nullopt.
std::optional<std::string> check_geographic_tile(const TileAddress& t, int max_zoom);
// Its box. REQUIRES: check_geographic_tile(t, 30) is nullopt.
LatLonBox geographic_tile_box(const TileAddress& t);
// The first zoom whose tiles of `posts` x `posts` vertices space them no wider than the forest's
// finest triangles' edges (at the equator).
int geographic_max_zoom(const ForestService& service, int posts);
// The geometric error Cesium assumes of a heightmap tile of `posts` posts at zoom z
// (getEstimatedLevelZeroGeometricErrorForAHeightmap: the ellipsoid's largest radius, 6,378,137 m
// for WGS 84, a quarter turn over the two zoom-0 tiles' posts, halved per zoom).
double geographic_tile_error(int z, int posts, double equatorial_radius);

// The longitude step of box_grid's cells: (east - west) / width, going east across the
// antimeridian when west > east.
double box_width_degrees(const LatLonBox& box);

}  // namespace spherelet
