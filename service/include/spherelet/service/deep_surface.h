#pragma once

// What a client draws below a forest's base level L (format version 4; deep_patch.h): from a base
// face's full-resolution corners down its deep patches to the point, the way a client applying
// them would. The Linear prediction below L makes each midpoint (v1 + v2) / 2 + gamma quantum, so
// the walk needs only the patches on the point's path and, at a leaf of the full forest, those of
// the neighbours whose midpoints hang on its edges.

#include <array>
#include <cstdint>
#include <optional>

#include "spherelet/core/deep_patch.h"
#include "spherelet/core/vec3.h"
#include "spherelet/store/forest_store.h"

namespace spherelet {

class DeepSurface {
 public:
  // REQUIRES: store.header().has_deep_levels(); the store outlives this.
  explicit DeepSurface(const ForestStore& store);

  struct Drawn {
    double value = 0;
    double bound = 0;  // against the source (docs/http.md, "Below the base level")
    int level = 0;     // of the face drawn
  };
  // At the unit vector q in base face f (of level L, at `position` (triangle_vertices' bits)
  // with `corner` its full-resolution corner values, what a client holding every base band
  // draws there): the first face on q's path whose
  // deep patch's stop bound meets max_error, drawn flat; else the leaf of the full forest, fanned
  // through its neighbours' midpoints, whose bound is the patch's applied bound or the forest's
  // measured tolerance, the smaller. Throws std::runtime_error for a deep patch that does not
  // decode. REQUIRES: q in f, |q| = 1, max_error >= 0.
  Drawn drawn(TriangleId f, const std::array<Vec3, 3>& position,
              const std::array<double, 3>& corner, const Vec3& q, double max_error) const;

 private:
  std::optional<DeepPatch> patch(TriangleId id) const;
  std::optional<DeepPatch> decode(TriangleId id) const;
  std::optional<int64_t> hanging_gamma(TriangleId leaf, int edge) const;
  // A leaf of the full forest with its edges' midpoints where its neighbours put them: points
  // 0-2 its corners, 3 + e the midpoint of edge e when has[e].
  struct Fan {
    std::array<Vec3, 6> pos;
    std::array<double, 6> val;
    std::array<bool, 3> has{};
  };
  const Fan& fan(TriangleId leaf, const std::array<Vec3, 3>& p,
                 const std::array<double, 3>& v) const;

  const ForestStore* store_;
  const BaseShape* shape_;
  uint64_t serial_;  // this surface's number in the process, for the per-thread patch cache
};

}  // namespace spherelet
