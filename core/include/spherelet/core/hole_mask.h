#pragma once

// HoleMask: where a regional forest's raster has no data (its NODATA holes), on the raster's own
// grid of sample centres (docs/design.md, "Regional forests"). The forest's surface is filled
// there for the wavelet transform, from the holes' rims; the service answers null there instead
// of the filled value. A point is in a hole when the sample nearest it (rounding its row and its
// column) is one; beyond the grid nothing is a hole.
//
// Kept as each row's holes: sorted, disjoint column ranges [begin, end), so that a survey's few
// voids cost a few numbers a row and a lookup is a binary search in its row.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "spherelet/core/sphere.h"

namespace spherelet {

class HoleMask {
 public:
  // The grid: the centre of sample (0, 0), the steps between centres in degrees (dlat < 0 for
  // rows from north to south; dlon > 0) and the size.
  struct Grid {
    double lon0 = 0, lat0 = 0, dlon = 1, dlat = -1;
    int width = 0, height = 0;
  };
  using Ranges = std::vector<std::pair<uint32_t, uint32_t>>;  // [begin, end) columns

  // From one flag per sample, row-major. REQUIRES: holes.size() == width * height.
  HoleMask(const Grid& grid, const std::vector<bool>& holes);
  // From each row's ranges as a file holds them; nullopt with one sentence in *error when the
  // grid is not a grid (non-finite, zero steps, no rows) or a row's ranges are not sorted,
  // disjoint, non-empty and within the width.
  static std::optional<HoleMask> from_rows(const Grid& grid, std::vector<Ranges> rows,
                                           std::string* error);

  bool hole_at(LatLon p) const;
  const Grid& grid() const { return grid_; }
  const Ranges& row(int r) const { return rows_[static_cast<size_t>(r)]; }
  uint64_t hole_count() const { return count_; }

 private:
  HoleMask() = default;
  Grid grid_;
  std::vector<Ranges> rows_;
  uint64_t count_ = 0;
};

}  // namespace spherelet
