import { test } from 'node:test';
import assert from 'node:assert/strict';
import { buildMesh } from '../../src/mesh.js';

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
