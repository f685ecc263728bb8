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
    const row = Math.round((lat - lat0) / dlat);
    // Longitudes are ambiguous by whole turns: the one within half a step west of column 0 or
    // east of it, as the server reads them.
    let east = (lon - lon0 + dlon / 2) % 360;
    if (east < 0) east += 360;
    const col = Math.floor(east / dlon);
    if (!(row >= 0 && row < height && col >= 0 && col < width)) return false;
    const runs = rows.get(row);
    if (!runs) return false;
    for (let k = 0; k < runs.length; k += 2) {
      if (col < runs[k]) return false;
      if (col < runs[k + 1]) return true;
    }
    return false;
  };
}
