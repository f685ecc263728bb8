import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  boxContains,
  boxIntersects,
  coveringLonArc,
  deepestVisibleLevel,
  growBox,
  maxErrorFor,
  raySphere,
  snapBox,
  toLatLon,
  toUnitVector,
  visibleRegion,
} from '../../src/geo.js';

test('lat/lon round-trips through unit vectors in the core frame (z north, x at lon 0)', () => {
  assert.deepEqual(toUnitVector(90, 0).map((x) => Math.round(x * 1e12) / 1e12), [0, 0, 1]);
  assert.deepEqual(toUnitVector(0, 90).map((x) => Math.round(x * 1e12) / 1e12), [0, 1, 0]);
  for (const [lat, lon] of [[28, 85], [-33.9, 151.2], [0, 180], [-89, -179]]) {
    const ll = toLatLon(toUnitVector(lat, lon));
    assert.ok(Math.abs(ll.lat - lat) < 1e-9);
    assert.ok(Math.abs(ll.lon - lon) < 1e-9 || Math.abs(Math.abs(ll.lon - lon) - 360) < 1e-9);
  }
});

test('a box crossing the antimeridian contains and meets boxes on both sides of it', () => {
  const pacific = [170, -10, -170, 10]; // west > east
  assert.ok(boxContains(pacific, [175, -5, 179, 5]));
  assert.ok(boxContains(pacific, [-179, -5, -175, 5]));
  assert.ok(boxContains(pacific, [178, -5, -178, 5]));
  assert.ok(!boxContains(pacific, [0, -5, 10, 5]));
  assert.ok(!boxContains(pacific, [165, -5, 175, 5]));
  assert.ok(boxIntersects(pacific, [165, -5, 175, 5]));
  assert.ok(boxIntersects(pacific, [-175, 0, -160, 20]));
  assert.ok(!boxIntersects(pacific, [-160, 0, 160, 5]));
  assert.ok(!boxIntersects(pacific, [175, 20, 178, 30]));
});

test('the world contains every box and a box contains only what lies inside it', () => {
  const world = [-180, -90, 180, 90];
  assert.ok(boxContains(world, [170, -10, -170, 10]));
  assert.ok(boxContains(world, [-180, 80, 180, 90]));
  assert.ok(!boxContains([-10, -10, 10, 10], world));
  assert.ok(!boxContains([-10, -10, 10, 10], [-5, -5, 5, 11]));
});

test('the longitudes around the antimeridian are covered by an arc that crosses it', () => {
  const arc = coveringLonArc([175, -178, 179, -175]);
  assert.equal(arc.west, 175);
  assert.equal(arc.east, -175);
  assert.equal(arc.width, 10);
});

test('growing a box towards a pole takes every longitude', () => {
  assert.deepEqual(growBox([10, 80, 20, 88], 0.5), [-180, 76, 180, 90]);
  const grown = growBox([170, -10, -170, 10], 0.5);
  assert.deepEqual(grown, [160, -20, -160, 20]);
});

test('a snapped box holds the box it was snapped from', () => {
  for (const box of [[83.3, 26.1, 88.7, 30.2], [171.3, -12.2, -172.4, 3.3], [-10.1, -5, 12.3, 7]]) {
    const s = snapBox(box);
    assert.ok(boxContains(s, box), `${s} should contain ${box}`);
  }
});

test('a ray hits the unit sphere at its near side and misses beside it', () => {
  const hit = raySphere([3, 0, 0], [-1, 0, 0]);
  assert.deepEqual(hit, [1, 0, 0]);
  assert.equal(raySphere([3, 0, 0], [0, 1, 0]), null);
  assert.equal(raySphere([3, 0, 0], [1, 0, 0]), null);
});

// A pinhole camera at `eye` looking at the centre, north up, vertical field of view `fov`.
function camera(eye, fov = Math.PI / 4, aspect = 1) {
  const d = Math.hypot(...eye);
  const f = eye.map((x) => -x / d);
  const up0 = Math.abs(f[2]) > 0.99 ? [1, 0, 0] : [0, 0, 1];
  const right = norm(cross(f, up0));
  const up = cross(right, f);
  const t = Math.tan(fov / 2);
  const rayDir = (x, y) => norm([0, 1, 2].map((i) => f[i] + x * t * aspect * right[i] + y * t * up[i]));
  const project = (p) => {
    const q = [0, 1, 2].map((i) => p[i] - eye[i]);
    const z = dot(q, f);
    return [dot(q, right) / (z * t * aspect), dot(q, up) / (z * t)];
  };
  return { rayDir, project };
}
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => a.map((x) => x / Math.hypot(...a));

test('from far away the visible region is a hemisphere-sized box around the sub-camera point', () => {
  const eye = toUnitVector(0, 0).map((x) => x * 3.2);
  const { rayDir, project } = camera(eye);
  const r = visibleRegion(eye, rayDir, project);
  assert.ok(boxContains(r.box, [-60, -60, 60, 60]), `${r.box}`);
  assert.ok(!boxContains(r.box, [170, -5, 175, 5]), `${r.box}`);
  assert.ok(Math.abs(r.nearest - 2.2) < 1e-6);
});

test('close over the Himalaya the visible region is a few degrees around it', () => {
  const eye = toUnitVector(28, 85).map((x) => x * 1.02);
  const { rayDir, project } = camera(eye);
  const r = visibleRegion(eye, rayDir, project);
  assert.ok(boxContains(r.box, [84.6, 27.6, 85.4, 28.4]), `${r.box}`); // 127 km up: +-0.47 deg
  const width = r.box[2] - r.box[0];
  assert.ok(width > 0 && width < 3, `${r.box}`);
  assert.ok(r.box[3] - r.box[1] < 3, `${r.box}`);
});

test('at the lowest altitude the box is a few times the view, not a tenth of a degree around it', () => {
  // 1.3 km over Everest (controls.js's MIN_ALTITUDE), the page's 1024 x 720: 1.5 km x 1.1 km of
  // ground in sight, 0.015 x 0.0095 degrees.
  const eye = toUnitVector(28, 86).map((x) => x * 1.0002);
  const { rayDir, project } = camera(eye, Math.PI / 4, 1024 / 720);
  const { box } = visibleRegion(eye, rayDir, project);
  assert.ok(boxContains(box, [86 - 0.0076, 28 - 0.0047, 86 + 0.0076, 28 + 0.0047]), `${box}`);
  // The old minimum pad of 0.1 degrees made it 0.22 x 0.22 (330 times the ground in sight).
  const area = (box[2] - box[0]) * (box[3] - box[1]);
  assert.ok(area < 5 * 0.0153 * 0.0095, `${box}: ${area / (0.0153 * 0.0095)} times the view`);
});

test('looking at the antimeridian the box crosses it (west > east)', () => {
  const eye = toUnitVector(0, 180).map((x) => x * 1.05);
  const { rayDir, project } = camera(eye);
  const { box } = visibleRegion(eye, rayDir, project);
  assert.ok(box[0] > box[2], `${box}`);
  assert.ok(boxContains(box, [179, -1, -179, 1]), `${box}`);
});

test('looking at a pole the box reaches it and holds every longitude', () => {
  const eye = toUnitVector(85, 30).map((x) => x * 1.3);
  const { rayDir, project } = camera(eye);
  const { box } = visibleRegion(eye, rayDir, project);
  assert.equal(box[3], 90);
  assert.equal(box[0], -180);
  assert.equal(box[2], 180);
});

test('max_error is metres per pixel times the tolerance over the exaggeration, laddered down', () => {
  const base = { nearest: 0.01, fovY: Math.PI / 4, heightPx: 800, tolerance: 2, exaggeration: 1 };
  const a = maxErrorFor(base);
  assert.ok(Math.abs(a.metresPerPixel - (0.01 * 6371008.8 * 2 * Math.tan(Math.PI / 8)) / 800) < 1e-9);
  assert.ok(a.maxError <= a.metresPerPixel * 2 && a.maxError > a.metresPerPixel * 2 / Math.SQRT2);
  const exaggerated = maxErrorFor({ ...base, exaggeration: 10 });
  assert.ok(exaggerated.maxError < a.maxError / 5);
  const closer = maxErrorFor({ ...base, nearest: 0.001 });
  assert.ok(closer.maxError < a.maxError / 5);
  assert.equal(maxErrorFor({ ...base, floor: 1e6 }).maxError, 1e6);
});

test('the deepest visible level ignores vertices behind the globe and off screen', () => {
  const n = Math.hypot(0.9, 0.3, 0.3);
  const positions = Float32Array.from([
    1, 0, 0, // in front, centre of the screen: level 2
    -1, 0, 0, // behind the globe: level 9
    0.6, 0.8, 0, // facing the eye but off screen (clip x = 1.6): level 7
    0.9 / n, 0.3 / n, 0.3 / n, // in front, on screen: level 5
  ]);
  const levels = Uint8Array.from([2, 9, 7, 5]);
  // An orthographic view along -x from (3, 0, 0): clip x = 2y, clip y = 2z, w = 1 (column-major).
  const m = new Array(16).fill(0);
  m[4] = 2;
  m[9] = 2;
  m[15] = 1;
  assert.equal(deepestVisibleLevel(positions, levels, [3, 0, 0], m), 5);
  // The same from the other side (x mirrored): the level-9 vertex is in sight, the rest behind.
  m[4] = -2;
  assert.equal(deepestVisibleLevel(positions, levels, [-3, 0, 0], m), 9);
  // Behind the camera (w <= 0) nothing counts.
  m[15] = -1;
  assert.equal(deepestVisibleLevel(positions, levels, [3, 0, 0], m), 0);
});

test("the globe's radius is the forest's body's, the earth's without one", async () => {
  const geo = await import('../../src/geo.js');
  geo.setBodyRadius({ radius: 3396190 });
  assert.equal(geo.bodyRadius, 3396190);
  const mars = geo.maxErrorFor({ nearest: 0.01, fovY: Math.PI / 4, heightPx: 800, tolerance: 1, exaggeration: 1 });
  assert.ok(Math.abs(mars.metresPerPixel - (0.01 * 3396190 * 2 * Math.tan(Math.PI / 8)) / 800) < 1e-9);
  geo.setBodyRadius({ level: 10 });
  assert.equal(geo.bodyRadius, geo.EARTH_RADIUS_M);
  geo.setBodyRadius(null);
  assert.equal(geo.bodyRadius, geo.EARTH_RADIUS_M);
});
