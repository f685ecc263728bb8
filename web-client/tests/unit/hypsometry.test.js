import { test } from 'node:test';
import assert from 'node:assert/strict';
import { isLandColour, isOceanColour, tint } from '../../src/hypsometry.js';

const srgb = (h) => {
  const c = new Float32Array(3);
  tint(h, c, 0);
  return [...c].map((x) => Math.round(255 * (x <= 0.0031308 ? 12.92 * x : 1.055 * x ** (1 / 2.4) - 0.055)));
};

test('sea floor is blue and darker with depth; land is not blue', () => {
  for (const h of [-8000, -4000, -1000, -50]) assert.ok(isOceanColour(...srgb(h)), `${h}: ${srgb(h)}`);
  assert.ok(srgb(-8000)[2] < srgb(-100)[2]);
  for (const h of [1, 200, 1500, 3000]) {
    assert.ok(isLandColour(...srgb(h)), `${h}: ${srgb(h)}`);
    assert.ok(!isOceanColour(...srgb(h)), `${h}: ${srgb(h)}`);
  }
});

test('heights outside the table and NaN get the nearest colour, never garbage', () => {
  assert.deepEqual(srgb(20000), srgb(9000));
  assert.deepEqual(srgb(-20000), srgb(-11000));
  assert.ok(srgb(NaN).every((x) => x >= 0 && x <= 255));
});
