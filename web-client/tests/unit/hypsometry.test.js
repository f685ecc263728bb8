import { test } from 'node:test';
import assert from 'node:assert/strict';
import { RAMP_SIZE, colourAt, isLandColour, isOceanColour, rampTexels } from '../../src/hypsometry.js';

test('sea floor is blue and darker with depth; land is not blue', () => {
  for (const h of [-8000, -4000, -1000, -50, 0]) assert.ok(isOceanColour(...colourAt(h)), `${h}: ${colourAt(h)}`);
  assert.ok(colourAt(-8000)[2] < colourAt(-100)[2]);
  for (const h of [0.5, 200, 1500, 3000]) {
    assert.ok(isLandColour(...colourAt(h)), `${h}: ${colourAt(h)}`);
    assert.ok(!isOceanColour(...colourAt(h)), `${h}: ${colourAt(h)}`);
  }
});

test('heights outside the ramp and NaN get its ends or sea level, never garbage', () => {
  assert.deepEqual(colourAt(20000), colourAt(9000));
  assert.deepEqual(colourAt(-20000), colourAt(-11000));
  assert.deepEqual(colourAt(NaN), colourAt(0));
});

test('the ramp texture samples the same colours', () => {
  const t = rampTexels();
  assert.equal(t.length, RAMP_SIZE * 4);
  const at = (h) => {
    const i = Math.floor(((h + 11000) / 20000) * RAMP_SIZE);
    return [t[4 * i], t[4 * i + 1], t[4 * i + 2]];
  };
  assert.ok(isOceanColour(...at(-3000)));
  assert.ok(isLandColour(...at(1200)));
});
