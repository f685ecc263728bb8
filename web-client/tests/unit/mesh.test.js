import { test } from 'node:test';
import assert from 'node:assert/strict';
import { buildMesh } from '../../src/mesh.js';
import { EARTH_RADIUS_M, toUnitVector } from '../../src/geo.js';

// An octahedron, one triangle per octant, wound both ways.
const unit = Float32Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1]);
const tris = Uint32Array.from([0, 1, 2, 1, 3, 2, 3, 4, 2, 4, 0, 2, 1, 0, 5, 3, 1, 5, 4, 3, 5, 0, 4, 5]);

test('heights lift the vertices by height times exaggeration over the earth radius', () => {
  const heights = Float32Array.from([0, 6371.0088, -6371.0088, 0, 0, 0]);
  const m = buildMesh({ positions: unit, heights, indices: tris, deepestLevel: 0 }, 10);
  assert.ok(Math.abs(m.positions[4] - 1.01) < 1e-6);
  assert.ok(Math.abs(m.positions[8] - 0.99) < 1e-6);
  assert.equal(m.triangleCount, 8);
});

test('normals point outwards whatever the winding', () => {
  const flipped = Uint32Array.from(tris);
  for (let t = 0; t < 12; t += 3) [flipped[t + 1], flipped[t + 2]] = [flipped[t + 2], flipped[t + 1]];
  const m = buildMesh({ positions: unit, heights: new Float32Array(6), indices: flipped, deepestLevel: 0 }, 1);
  for (let i = 0; i < 6; ++i) {
    const d = m.normals[3 * i] * unit[3 * i] + m.normals[3 * i + 1] * unit[3 * i + 1] + m.normals[3 * i + 2] * unit[3 * i + 2];
    assert.ok(d > 0.5, `vertex ${i}: ${d}`);
  }
});

// A level-20-sized grid (6.7 m triangles) over the Himalaya, its heights a plane sloping 1 in 10
// up to the east, at 1x: the hillshade's normals must tilt as the slope does. From the lifted
// positions' Float32 copy (0.38 m steps near radius 1) they were off by up to 1.78 degrees; from
// doubles 0.66, what the core's Float32 unit vectors leave.
test('normals of a deep level keep the slope: computed from doubles, not Float32 positions', () => {
  const N = 20;
  const step = ((6.7 / EARTH_RADIUS_M) * 180) / Math.PI;
  const unitGrid = [];
  const heights = [];
  for (let i = 0; i < N; ++i) {
    for (let j = 0; j < N; ++j) {
      unitGrid.push(...toUnitVector(28 + i * step, 86 + (j * step) / Math.cos((28 * Math.PI) / 180)));
      heights.push(5000 + 0.1 * j * 6.7);
    }
  }
  const indices = [];
  for (let i = 0; i + 1 < N; ++i) {
    for (let j = 0; j + 1 < N; ++j) {
      const a = i * N + j;
      indices.push(a, a + 1, a + N, a + 1, a + N + 1, a + N);
    }
  }
  const m = buildMesh({
    positions: Float32Array.from(unitGrid), // as the core gives them
    heights: Float32Array.from(heights),
    indices: Uint32Array.from(indices),
    deepestLevel: 20,
  }, 1);
  const up = toUnitVector(28, 86);
  const east = [-up[1], up[0], 0].map((x) => x / Math.hypot(up[0], up[1]));
  const slope = (Math.atan(0.1) * 180) / Math.PI;
  let worst = 0;
  for (let i = 1; i + 1 < N; ++i) {
    for (let j = 1; j + 1 < N; ++j) {
      const k = 3 * (i * N + j);
      const towardEast = m.normals[k] * east[0] + m.normals[k + 1] * east[1] + m.normals[k + 2] * east[2];
      const tilt = (-Math.asin(towardEast) * 180) / Math.PI; // rising to the east: tilted west
      worst = Math.max(worst, Math.abs(tilt - slope));
    }
  }
  assert.ok(worst < 0.8, `normals off the ${slope.toFixed(2)} degree slope by up to ${worst} degrees`);
});

// A regional forest's mesh keeps the triangles whose centroid lies in its footprint: of the
// octahedron's eight, the footprint over the octant of lat 0..90, lon 0..90 keeps exactly the one
// spanning it (its centroid at lat 35.26, lon 45), and one across the antimeridian keeps the two
// octants of the northern hemisphere that straddle lon 180.
test('a regional forest draws only the triangles whose centroid is in its footprint', () => {
  const heights = new Float32Array(6);
  const one = buildMesh({ positions: unit, heights, indices: tris, deepestLevel: 0 }, 1, [1, 1, 89, 89]);
  assert.deepEqual(Array.from(one.indices), [0, 1, 2]);
  assert.equal(one.triangleCount, 1);
  const across = buildMesh({ positions: unit, heights, indices: tris, deepestLevel: 0 }, 1, [91, 0, -91, 90]);
  assert.deepEqual(Array.from(across.indices), [1, 3, 2, 3, 4, 2]);
  const none = buildMesh({ positions: unit, heights, indices: tris, deepestLevel: 0 }, 1, [10, 10, 20, 20]);
  assert.equal(none.triangleCount, 0);
  const all = buildMesh({ positions: unit, heights, indices: tris, deepestLevel: 0 }, 1, null);
  assert.equal(all.triangleCount, 8);
});

// And not those whose centroid is in a hole: of the octahedron's eight, a hole over the octant of
// lat 0..90, lon 0..90 takes out exactly the triangle spanning it, with or without a footprint.
test('a regional forest draws no triangle whose centroid is in a hole', () => {
  const heights = new Float32Array(6);
  const hole = (lat, lon) => lat > 0 && lon > 0 && lon < 90;
  const holed = buildMesh({ positions: unit, heights, indices: tris, deepestLevel: 0 }, 1, null, hole);
  assert.equal(holed.triangleCount, 7);
  for (let t = 0; t < holed.indices.length; t += 3) {
    assert.notDeepEqual(Array.from(holed.indices.slice(t, t + 3)), [0, 1, 2]);
  }
  const both = buildMesh({ positions: unit, heights, indices: tris, deepestLevel: 0 }, 1, [1, 1, 89, 89], hole);
  assert.equal(both.triangleCount, 0);
});
