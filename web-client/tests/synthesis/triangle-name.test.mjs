// Triangle names in JavaScript (src/synthesis/triangle-name.js) as core/.../triangle_id.h
// defines them: the bit layout, the round trip, and strict refusal of anything else.

import { test } from 'node:test';
import assert from 'node:assert/strict';

import { triangleIdFromName, triangleLevel, triangleName } from '../../src/synthesis/triangle-name.js';

test('a root is its index in the top 5 bits and the sentinel at bit 58', () => {
  assert.equal(triangleIdFromName('07'), (7n << 59n) | (1n << 58n));
  assert.equal(triangleLevel(triangleIdFromName('07')), 0);
});

test('each level adds two bits and moves the sentinel down two', () => {
  // 07-0312: children 0, 3, 1, 2 at levels 1..4, sentinel at bit 58 - 8.
  const want = (7n << 59n) | (0n << 57n) | (3n << 55n) | (1n << 53n) | (2n << 51n) | (1n << 50n);
  assert.equal(triangleIdFromName('07-0312'), want);
  assert.equal(triangleLevel(want), 4);
  assert.equal(triangleName(want), '07-0312');
});

test('names round-trip at every level up to 29', () => {
  let name = '19-';
  for (let level = 1; level <= 29; level++) {
    name += String(level % 4);
    assert.equal(triangleName(triangleIdFromName(name)), name);
    assert.equal(triangleLevel(triangleIdFromName(name)), level);
  }
});

test('parsing refuses what the server refuses', () => {
  for (const bad of ['', '7', '20', '07-', '07-4', '07-0312x', ' 07', '07-' + '0'.repeat(30), 'x7']) {
    assert.throws(() => triangleIdFromName(bad), /not a triangle name/, bad);
  }
  assert.throws(() => triangleName(0n), /not a triangle id/);
});
