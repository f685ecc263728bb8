import { test } from 'node:test';
import assert from 'node:assert/strict';
import { boundText, datasetText, deepestLevelText } from '../../src/panel.js';

const OLD = { shape: 'icosahedron', basis: 'lifted-butterfly', level: 10, units: 'm' };
const DEEP = { ...OLD, bound_kind: 'source', tolerance: 12, max_level: 19 };

test('the bound says against what it holds: the source, or the forest for older forests', () => {
  assert.equal(boundText(12, DEEP), '12.0 m against the source');
  assert.equal(boundText(2896, DEEP), '2.90 km against the source');
  assert.equal(boundText(256, OLD), '256 m against the forest');
  assert.equal(boundText(256, { ...OLD, bound_kind: 'representation' }), '256 m against the forest');
  // Nothing complete held yet for the view.
  assert.equal(boundText(null, DEEP), '–');
});

test('the bound shown is max(max_error, T) of what is held, as the worker reports it', async () => {
  const { boundFor } = await import('../../src/forest.js');
  // A view asked at 45 m (above T) and one at T itself: the floor keeps requests at T or more.
  assert.equal(boundText(boundFor(DEEP, 45), DEEP), '45.0 m against the source');
  assert.equal(boundText(boundFor(DEEP, 12), DEEP), '12.0 m against the source');
  // Held below T (an older client's request, say): the server's bound is T.
  assert.equal(boundText(boundFor(DEEP, 2.83), DEEP), '12.0 m against the source');
  assert.equal(boundText(boundFor(OLD, 2.83), OLD), '2.83 m against the forest');
});

test("the deepest level in sight has the forest's deepest level beside it", () => {
  assert.equal(deepestLevelText(14, DEEP), '14 (forest: 19)');
  assert.equal(deepestLevelText(8, OLD), '8 (forest: 10)');
  // Before /v1/info, the level alone.
  assert.equal(deepestLevelText(3, null), '3');
});

test('the dataset line gives the levels and the tolerance when the forest has them', () => {
  assert.equal(datasetText(OLD), 'icosahedron, lifted-butterfly, level 10');
  assert.equal(datasetText(DEEP), 'icosahedron, lifted-butterfly, levels 10 to 19, T 12.0 m');
  const regional = { ...DEEP, footprint: { west: 175.5, south: -20, east: -175.5, north: -10.5 } };
  assert.equal(datasetText(regional),
    'icosahedron, lifted-butterfly, levels 10 to 19, T 12.0 m; regional: 175.5 E..175.5 W, 20 S..10.5 S');
});
