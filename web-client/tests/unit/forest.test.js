import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  boundFor,
  coreLevel,
  forestTerms,
  maxErrorFloor,
  patchLevelsFor,
  regionQuery,
  viewMaxError,
} from '../../src/forest.js';
import { EARTH_RADIUS_M } from '../../src/geo.js';

// Today's server (format version 2): none of the new fields.
const OLD = { level: 10, band: 3, patch_levels: [0, 1, 4, 7], min_max_error: 0, units: 'm' };
// A format-3 forest: base level 10, refined to 19 where the source needs it, T = 12 m.
const DEEP = {
  ...OLD,
  bound_kind: 'source',
  tolerance: 12,
  max_level: 19,
  patch_levels: [0, 1, 4, 7, 10, 13, 16],
};

test('an info without the new fields is the old kind: bounds against the forest, no floor', () => {
  const t = forestTerms(OLD);
  assert.equal(t.boundKind, 'representation');
  assert.equal(t.tolerance, 0);
  assert.equal(t.maxLevel, 10);
  assert.equal(maxErrorFloor(OLD), 0);
  // The proto3 defaults a server may write for an old forest mean the same.
  const defaults = forestTerms({ ...OLD, bound_kind: '', tolerance: 0, max_level: 0 });
  assert.deepEqual(defaults, t);
  // And protobufjs's camelCase names are read too.
  const camel = forestTerms({ level: 10, boundKind: 'source', tolerance: 3, maxLevel: 14 });
  assert.equal(camel.boundKind, 'source');
  assert.equal(camel.tolerance, 3);
  assert.equal(camel.maxLevel, 14);
});

test('a source forest reads its kind, its tolerance and its deepest level', () => {
  const t = forestTerms(DEEP);
  assert.equal(t.boundKind, 'source');
  assert.equal(t.tolerance, 12);
  assert.equal(t.level, 10);
  assert.equal(t.maxLevel, 19);
  assert.equal(maxErrorFloor(DEEP), 12);
  // max_level never below the base level.
  assert.equal(forestTerms({ ...DEEP, max_level: 7 }).maxLevel, 10);
  // min_max_error still counts where it is the larger.
  assert.equal(maxErrorFloor({ ...DEEP, min_max_error: 20 }), 20);
});

// A format-4 forest: the base to level 10 (its own tolerance 900 m, min_max_error), refined
// below it to T = 20 m in deep patches of three levels.
const REFINED = {
  ...OLD,
  bound_kind: 'source',
  tolerance: 20,
  base_tolerance: 900,
  min_max_error: 900,
  max_level: 18,
  deep_patches: '25000',
  deep_band: 3,
};

test('a forest with deep patches is asked with deep=1 and floored at T, not the base', () => {
  assert.equal(forestTerms(REFINED).deep, true);
  assert.equal(regionQuery(REFINED), '&deep=1');
  assert.equal(maxErrorFloor(REFINED), 20);
  // Without deep patches (or an older server that sends neither field): as before.
  assert.equal(regionQuery(DEEP), '');
  assert.equal(regionQuery(OLD), '');
  assert.equal(maxErrorFloor({ ...REFINED, deep_patches: 0 }), 900);
  assert.equal(forestTerms({ ...REFINED, deep_band: 0 }).deep, false);
  // protobufjs's camelCase names too.
  assert.equal(regionQuery({ ...OLD, deepPatches: 4, deepBand: 2 }), '&deep=1');
  // The core is handed the base level: the deep patches are not bands of max_level.
  assert.equal(coreLevel(REFINED), 10);
});

// The page's camera: 45 degrees vertical field of view, 720 px tall.
const FOV = Math.PI / 4;
const view = (nearest, exaggeration = 1, tolerancePx = 2) =>
  ({ nearest, fovY: FOV, heightPx: 720, tolerancePx, exaggeration });
const metresPerPixel = (nearest) => (nearest * EARTH_RADIUS_M * 2 * Math.tan(FOV / 2)) / 720;

test('the requested max_error is metres per pixel x tolerance / exaggeration, floored at T', () => {
  // Far out: 2.2 radii away, 16.1 km per pixel; 2 px at 10x is 3.2 km, laddered to 2^(k/2) m.
  const far = viewMaxError(DEEP, view(2.2, 10));
  assert.ok(Math.abs(far.metresPerPixel - metresPerPixel(2.2)) < 1e-9);
  const raw = (metresPerPixel(2.2) * 2) / 10;
  assert.ok(far.maxError <= raw && far.maxError > raw / Math.SQRT2, `${far.maxError} for ${raw}`);
  assert.equal(Math.log2(far.maxError) * 2, Math.round(Math.log2(far.maxError) * 2));
  // Close (the lowest altitude, 1.3 km: 1.5 m per pixel, 3 m at 2 px): the old forest is asked
  // for what the pixels need, 2.83 m on the ladder ...
  const close = view(2e-4, 1);
  assert.equal(viewMaxError(OLD, close).maxError, 2 ** 1.5);
  // ... a forest built to T = 12 m for T, as nothing below it exists.
  assert.equal(viewMaxError(DEEP, close).maxError, 12);
  // The exaggeration and the pixel tolerance still move it above T, and only above T.
  // 12.7 km up: 14.7 m per pixel.
  assert.equal(viewMaxError(DEEP, view(2e-3, 1)).maxError, 2 ** 4.5); // 2 px: 29.3 m -> 22.6
  assert.equal(viewMaxError(DEEP, view(2e-3, 1, 8)).maxError, 2 ** 6.5); // 8 px: 117 m -> 90.5
  assert.equal(viewMaxError(DEEP, view(2e-3, 10)).maxError, 12); // 10x: 2.9 m -> T
  assert.equal(viewMaxError(OLD, view(2e-3, 10)).maxError, 2 ** 1.5); // no T: 2.83
});

test('no level cap: the requested max_error keeps falling as the view closes in', () => {
  // From 8 radii to the lowest altitude, each halving of the distance halves max_error (a level
  // deeper in a forest that has it), with nothing pinning it at a level-10 size (about 7 km).
  let previous = Infinity;
  for (let nearest = 8; nearest >= 2e-4; nearest /= 2) {
    const { maxError } = viewMaxError({ ...OLD, max_level: 20 }, view(nearest, 1));
    assert.ok(maxError < previous, `${maxError} at ${nearest}`);
    assert.ok(maxError <= 2 * metresPerPixel(nearest), `${maxError} at ${nearest}`);
    previous = maxError;
  }
  assert.ok(previous < 5, `${previous} m at the lowest altitude`);
});

test('the bound of a stream is the one the server said, else max(max_error, T)', () => {
  assert.equal(boundFor(DEEP, 30), 30);
  assert.equal(boundFor(DEEP, 12), 12);
  assert.equal(boundFor(DEEP, 4), 12); // asked below T: everything, bound T
  assert.equal(boundFor(OLD, 4), 4);
  assert.equal(boundFor(DEEP, 30, '17.5'), 17.5);
  assert.equal(boundFor(DEEP, 30, 'nonsense'), 30);
  assert.equal(boundFor(DEEP, 30, null), 30);
});

test("the core is reset to the forest's deepest level when the patch levels are its bands", () => {
  assert.deepEqual(patchLevelsFor(10, 3), [0, 1, 4, 7]);
  assert.deepEqual(patchLevelsFor(19, 3), [0, 1, 4, 7, 10, 13, 16]);
  assert.deepEqual(patchLevelsFor(29, 3).at(-1), 26);
  assert.deepEqual(patchLevelsFor(30, 3), []);
  assert.equal(coreLevel(OLD), 10);
  assert.equal(coreLevel(DEEP), 19);
  // Cut some other way than the core cuts (bands aligned on the base level): the base level, as
  // before, and the core says what it cannot take.
  assert.equal(coreLevel({ ...DEEP, max_level: 20 }), 10);
});

test('regions go under the versioned base /v1/info names, or /v1 from older servers', async () => {
  const { forestBase } = await import('../../src/forest.js');
  assert.equal(forestBase({ base: '/v1/forests/earth@45fd0a2242b5f189' }),
    '/v1/forests/earth@45fd0a2242b5f189');
  assert.equal(forestBase({ level: 10 }), '/v1');
  assert.equal(forestBase({ base: 'http://elsewhere/' }), '/v1');
  assert.equal(forestBase(null), '/v1');
});
