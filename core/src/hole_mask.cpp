#include "spherelet/core/hole_mask.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace spherelet {

HoleMask::HoleMask(const Grid& grid, const std::vector<bool>& holes) : grid_(grid) {
  assert(holes.size() == static_cast<size_t>(grid.width) * static_cast<size_t>(grid.height));
  rows_.resize(static_cast<size_t>(grid.height));
  for (int r = 0; r < grid.height; ++r) {
    const size_t first = static_cast<size_t>(r) * static_cast<size_t>(grid.width);
    for (uint32_t c = 0; c < static_cast<uint32_t>(grid.width); ++c) {
      if (!holes[first + c]) continue;
      Ranges& row = rows_[static_cast<size_t>(r)];
      if (!row.empty() && row.back().second == c) {
        ++row.back().second;
      } else {
        row.emplace_back(c, c + 1);
      }
      ++count_;
    }
  }
}

std::optional<HoleMask> HoleMask::from_rows(const Grid& grid, std::vector<Ranges> rows,
                                            std::string* error) {
  auto fail = [error](const char* why) {
    if (error) *error = why;
    return std::nullopt;
  };
  for (double v : {grid.lon0, grid.lat0, grid.dlon, grid.dlat}) {
    if (!std::isfinite(v)) return fail("its hole mask's grid is not finite");
  }
  if (!(grid.dlon > 0) || grid.dlat == 0 || grid.width < 1 || grid.height < 1 ||
      rows.size() != static_cast<size_t>(grid.height)) {
    return fail("its hole mask's grid is invalid");
  }
  HoleMask m;
  m.grid_ = grid;
  for (const Ranges& row : rows) {
    uint32_t end = 0;
    for (const auto& [b, e] : row) {
      if (b < end || e <= b || e > static_cast<uint32_t>(grid.width))
        return fail("its hole mask's ranges are invalid");
      end = e;
      m.count_ += e - b;
    }
  }
  m.rows_ = std::move(rows);
  return m;
}

bool HoleMask::hole_at(LatLon p) const {
  const double row = std::round((p.lat - grid_.lat0) / grid_.dlat);
  // Longitudes are ambiguous by whole turns: the one within half a step west of column 0 or east.
  double east = std::fmod(p.lon - grid_.lon0 + grid_.dlon / 2, 360.0);
  if (east < 0) east += 360;
  const double col = std::floor(east / grid_.dlon);
  if (!(row >= 0 && row < grid_.height && col >= 0 && col < grid_.width)) return false;
  const Ranges& ranges = rows_[static_cast<size_t>(row)];
  const auto c = static_cast<uint32_t>(col);
  // The first range ending after c holds it if it begins at or before c.
  const auto it = std::upper_bound(ranges.begin(), ranges.end(), c,
                                   [](uint32_t x, const auto& range) { return x < range.second; });
  return it != ranges.end() && it->first <= c;
}

}  // namespace spherelet
