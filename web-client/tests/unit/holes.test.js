import { test } from 'node:test';
import assert from 'node:assert/strict';
import { holeLookup } from '../../src/holes.js';

// A mask as /v1/info sends it, from one flag per sample (row-major): each row's runs.
function maskOf(grid, flags) {
  const runs = [];
  for (let r = 0; r < grid.height; ++r) {
    for (let c = 0; c < grid.width; ) {
      if (!flags[r * grid.width + c]) { ++c; continue; }
      const begin = c;
      while (c < grid.width && flags[r * grid.width + c]) ++c;
      runs.push(r, begin, c);
    }
  }
  return { ...grid, runs };
}

// The nearest sample by brute force: the row and the column whose centres are closest in
// latitude and in longitude (the difference taken round the circle), each on its own.
function nearestByBruteForce(grid, lat, lon) {
  let row = -1, col = -1, dr = Infinity, dc = Infinity;
  for (let r = 0; r < grid.height; ++r) {
    const d = Math.abs(lat - (grid.lat0 + r * grid.dlat));
    if (d < dr) { dr = d; row = r; }
  }
  for (let c = 0; c < grid.width; ++c) {
    const x = Math.abs((((lon - (grid.lon0 + c * grid.dlon)) % 360) + 540) % 360 - 180);
    if (x < dc) { dc = x; col = c; }
  }
  const inside = dr <= Math.abs(grid.dlat) / 2 && dc <= grid.dlon / 2;
  return inside ? { row, col } : null;
}

let seed = 11;
const random = () => ((seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);

// Random holes on a grid over Asia and on one across the antimeridian: at 20,000 random points
// (many beyond the grid) the lookup says hole exactly where the nearest sample is one.
test('a hole is where the nearest sample is one, across the antimeridian too', () => {
  for (const grid of [
    { lon0: 60.5, lat0: 49.5, dlon: 1, dlat: -1, width: 50, height: 40 },
    { lon0: 170.25, lat0: -10.25, dlon: 0.5, dlat: -0.5, width: 40, height: 30 },
  ]) {
    const flags = Array.from({ length: grid.width * grid.height }, () => random() < 0.3);
    const hole = holeLookup(maskOf(grid, flags));
    let holes = 0;
    for (let i = 0; i < 20000; ++i) {
      const lat = grid.lat0 + (random() * 1.4 - 0.2) * grid.dlat * grid.height;
      const lon = grid.lon0 + (random() * 1.4 - 0.2) * grid.dlon * grid.width;
      const wrapped = ((lon + 540) % 360) - 180;
      const n = nearestByBruteForce(grid, lat, wrapped);
      const expected = n !== null && flags[n.row * grid.width + n.col];
      assert.equal(hole(lat, wrapped), expected, `${lat}, ${wrapped}`);
      holes += expected;
    }
    assert.ok(holes > 2000, `${holes} points in holes`);
  }
});

// Half a step beyond the first row (and column) is outside the grid, not in row 0: rounding goes
// away from zero, as the server's.
test('half a step beyond the grid is outside it', () => {
  const hole = holeLookup({ lon0: 10, lat0: 50, dlon: 1, dlat: -1, width: 3, height: 3, runs: [0, 0, 3] });
  assert.equal(hole(50, 10), true);
  assert.equal(hole(50.49, 10), true);
  assert.equal(hole(50.5, 10), false);
  assert.equal(hole(50, 9.49), false);
});

test('no holes, no lookup', () => {
  assert.equal(holeLookup(undefined), null);
  assert.equal(holeLookup({ lon0: 0, lat0: 0, dlon: 1, dlat: -1, width: 2, height: 2, runs: [] }), null);
});
