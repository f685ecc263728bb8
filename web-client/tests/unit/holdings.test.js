import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Holdings } from '../../src/holdings.js';

const WORLD = [-180, -90, 180, 90];
const NEPAL = [80, 26, 90, 31];
const PERU = [-80, -15, -70, -5];

test('a patch is applied once however many streams bring it', () => {
  const h = new Holdings();
  const a = h.begin(WORLD, 400, { pinned: true });
  assert.equal(h.add(a, '1'), true);
  assert.equal(h.add(a, '1'), false);
  h.complete(a);
  const b = h.begin(NEPAL, 50);
  assert.equal(h.add(b, '1'), false);
  assert.equal(h.add(b, '2'), true);
  assert.equal(h.patchCount, 2);
});

test('the basis of a request is the held box that contains it with the least max_error', () => {
  const h = new Holdings();
  const world = h.begin(WORLD, 400, { pinned: true });
  h.complete(world);
  assert.equal(h.basisFor(NEPAL), world);
  const nepal = h.begin(NEPAL, 50);
  assert.equal(h.basisFor(NEPAL), world, 'an incomplete stream is no basis');
  h.complete(nepal);
  assert.equal(h.basisFor([84, 27, 86, 29]), nepal);
  assert.equal(h.basisFor(PERU), world);
});

test('detail that left the view is freed, what the view still meets is kept', () => {
  const h = new Holdings();
  const world = h.begin(WORLD, 400, { pinned: true });
  h.add(world, 'root');
  h.complete(world);
  const nepal = h.begin(NEPAL, 50);
  h.add(nepal, 'n1');
  h.add(nepal, 'n2');
  h.add(nepal, 'root');
  h.complete(nepal);
  const peru = h.begin(PERU, 50);
  h.add(peru, 'p1');
  h.complete(peru);
  assert.deepEqual(h.release([-85, -20, -65, 0]).sort(), ['n1', 'n2']);
  assert.ok(h.holds('root') && h.holds('p1') && !h.holds('n1'));
  assert.equal(h.basisFor(NEPAL), world);
});

test('a finer stream of a box folds in the coarser one it was asked against', () => {
  const h = new Holdings();
  const world = h.begin(WORLD, 400, { pinned: true });
  h.complete(world);
  const coarse = h.begin(NEPAL, 100);
  h.add(coarse, 'c');
  h.complete(coarse);
  const fine = h.begin(NEPAL, 25); // asked with have=100: only what coarse lacks
  h.add(fine, 'f');
  h.complete(fine);
  assert.equal(h.records.length, 2);
  assert.equal(h.basisFor(NEPAL), fine);
  assert.deepEqual(h.release(PERU).sort(), ['c', 'f']);
});
