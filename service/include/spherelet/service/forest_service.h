#pragma once

// ForestService: the one facade of the engine that the server uses (the OSRM pattern): a forest
// store opened for serving, with its patches, the region rule that keeps the error promise
// (docs/design.md, "The error bound"; docs/http.md), and point evaluation. Thread-safe: every
// method is const and may run on any number of threads at once.

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "spherelet/core/base_shape.h"
#include "spherelet/core/basis.h"
#include "spherelet/core/region.h"
#include "spherelet/core/sphere.h"
#include "spherelet/core/triangle_id.h"
#include "spherelet/store/forest_store.h"

namespace spherelet {

struct Elevation {
  // Against the source (format version 3): what a client holding region(max_error) draws at the
  // point, the flat triangle of level `level` between its corners synthesised from the
  // coefficients at levels <= level. Before: the representation at the point from those
  // coefficients, synthesised to the finest level.
  double value = 0;
  // Against the source: |value - source| <= bound at the source's samples and the synthesised
  // vertices of that triangle. Before: |value - full-resolution representation| <= bound there.
  double bound = 0;
  int level = 0;  // the finest level of coefficients used
};

class ForestService {
 public:
  // Opens the store and makes what evaluation needs. Nullopt with one sentence in *error.
  static std::unique_ptr<ForestService> open(const std::string& path, std::string* error);
  ~ForestService();

  const ForestStore& store() const { return *store_; }
  const ForestHeader& header() const { return store_->header(); }
  // The store's digest (ForestStore::digest): the forest's version, for ETags.
  const std::string& digest() const { return store_->digest(); }
  // The patch levels, coarse to fine (ForestStore::patch_levels).
  const std::vector<int>& patch_levels() const { return store_->patch_levels(); }

  // Whether patch(id) or deep_patch(id) has a patch, without cutting it (so that a 304 costs
  // nothing): `id` is a face of the shape at a patch level, or has a deep patch.
  bool has_patch(TriangleId id) const;
  // The patch of `id`, or nullopt if `id` is not a patch triangle of this forest.
  std::optional<PatchView> patch(TriangleId id) const { return store_->patch(id); }
  // The deep patch of `id` (format version 4; deep_patch.h), or nullopt. Any id may be asked.
  std::optional<DeepPatchView> deep_patch(TriangleId id) const { return store_->deep_patch(id); }

  // The patches a client must apply, coarse to fine (by level, then id), so that its synthesis
  // differs from the full-resolution representation by at most max_error at every vertex inside
  // `box` (docs/design.md, "The error bound"). With `have`, leaves out those the same query
  // at max_error = *have selects (a client holding them still lacks only the rest). With `deep`
  // (format version 4), then the deep patches below the base level, coarse to fine, so that the
  // bound against the source reaches the forest's tolerance rather than the base's (Linear below
  // L: a deep patch needs its ancestors' patches only, no closure). A regional forest's walk
  // keeps to its footprint (forest_store.h): outside it, no patch (the closure of a chosen one
  // may reach over the edge).
  // REQUIRES: check_box(box) is nullopt; max_error >= 0; *have >= 0 (all finite).
  std::vector<TriangleId> region(const LatLonBox& box, double max_error,
                                 std::optional<double> have = std::nullopt,
                                 bool deep = false) const;
  // Whether the forest has data in `box`: always for a forest of the whole sphere, else where the
  // box meets its footprint (forest_store.h).
  bool meets(const LatLonBox& box) const {
    return !header().footprint || header().footprint->meets(box);
  }
  // The bound a region stream honours: max_error, or the tolerance it cannot go below (the
  // base's, or with `deep` the whole forest's; 0 against the representation).
  double region_bound(double max_error, bool deep) const;

  // The value at `p` that a client holding region(max_error) around p draws (see Elevation), in
  // O(level). Nullopt outside the shape (the hemisphere's south), and outside a regional forest's
  // footprint or in its holes. REQUIRES: max_error >= 0. Throws std::runtime_error for a patch on
  // the point's path that does not decode.
  std::optional<Elevation> elevation(LatLon p, double max_error) const;
  // elevation() at each of `points`, in order, in three passes (each point's drawn face, the
  // distinct faces' corners synthesised in batches of neighbours, then each point drawn): points
  // in the same face share the synthesis of its corners and neighbouring faces their vertices
  // (a tile's 65,536 pixels fall in a few hundred faces), so a batch of points close together
  // costs far less than its points one by one. REQUIRES: max_error >= 0.
  std::vector<std::optional<Elevation>> elevations(std::span<const LatLon> points,
                                                   double max_error) const;
  // The same at unit vectors (to_unit_vector's: a grid makes them from its rows' and columns'
  // sines and cosines). REQUIRES: max_error >= 0; each |q| = 1.
  std::vector<std::optional<Elevation>> elevations(std::span<const Vec3> q, double max_error) const;

  // Makes now the process-wide tables elevation() reads (PointSynthesis::prepare: about a second
  // at level 10), so that a server's first tile or point does not wait for them.
  void prepare() const;

  // Whether elevation() reads the store alone (store_synthesis.h), without dense tables.
  bool sparse_elevation() const;

 private:
  struct Engine;
  ForestService() = default;
  class CornerMemo;
  struct DrawnFace {
    TriangleId face;  // the flat triangle drawn, or with `deep` the base leaf drawn below
    double bound = 0;
    int level = 0;
    bool deep = false;
  };
  class DrawnFinder;
  // The values at each face's corners synthesised with the gammas up to its level, in one walk.
  // REQUIRES: faces non-empty, all of one level.
  std::vector<std::array<double, 3>> corner_values(std::span<const TriangleId> faces) const;
  std::optional<Elevation> representation_at(LatLon p, double max_error) const;

  std::unique_ptr<ForestStore> store_;
  std::unique_ptr<Engine> engine_;
};

// region() one patch level at a time, coarse to fine: its result cut where the level changes, so
// that a stream can send the coarse patches before the fine ones are chosen. The choice at a
// patch level depends only on the coarser levels' (the depth-first rule descends level by level,
// and the closure stays within a level), so each step costs what its own level costs.
class RegionWalk {
 public:
  // REQUIRES as region(). The service must outlive the walk.
  RegionWalk(const ForestService& service, const LatLonBox& box, double max_error,
             std::optional<double> have = std::nullopt, bool deep = false);
  ~RegionWalk();
  RegionWalk(const RegionWalk&) = delete;
  RegionWalk& operator=(const RegionWalk&) = delete;

  // The next non-empty patch level's triangles, sorted by id, appended to `out`; false once every
  // level is done (nothing appended).
  bool next(std::vector<TriangleId>& out);

 private:
  struct Selection;
  std::unique_ptr<Selection> want_, held_;
};

}  // namespace spherelet
