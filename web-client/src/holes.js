// A regional forest's NODATA holes (/v1/info's `holes`, proto/spherelet/v1/info.proto's
// HoleMask): the samples' grid and each row's runs of hole samples. The server answers null
// where the nearest sample is a hole (core/include/spherelet/core/hole_mask.h); the globe draws
// nothing there, with the same rule for the nearest sample.

// A lookup `(lat, lon) => bool` for /v1/info's `holes`, or null when there are none.
export function holeLookup(holes) {
  if (!holes || !holes.runs || holes.runs.length === 0) return null;
  const { lon0, lat0, dlon, dlat, width, height } = holes;
  const rows = new Map();  // row -> [begin, end, begin, end, ...] from west to east
  for (let i = 0; i + 2 < holes.runs.length; i += 3) {
    const r = holes.runs[i];
    if (!rows.has(r)) rows.set(r, []);
    rows.get(r).push(holes.runs[i + 1], holes.runs[i + 2]);
  }
  return (lat, lon) => {
    // Halves away from zero, as C++'s std::round (Math.round(-0.5) is -0, which is row 0).
    const q = (lat - lat0) / dlat;
    const row = Math.sign(q) * Math.round(Math.abs(q));
    // Longitudes are ambiguous by whole turns: the one within half a step west of column 0 or
    // east of it, as the server reads them.
    let east = (lon - lon0 + dlon / 2) % 360;
    if (east < 0) east += 360;
    const col = Math.floor(east / dlon);
    if (!(row >= 0 && row < height && col >= 0 && col < width)) return false;
    const runs = rows.get(row);
    if (!runs) return false;
    // The first run ending after col holds it if it begins at or before col (a binary search).
    let lo = 0, hi = runs.length / 2;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (runs[2 * mid + 1] <= col) lo = mid + 1;
      else hi = mid;
    }
    return lo < runs.length / 2 && runs[2 * lo] <= col;
  };
}
