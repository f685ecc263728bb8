import { test } from 'node:test';
import assert from 'node:assert/strict';
import { DEFAULT_VIEW, footprintView, forestInfoPath, forestName, readHashText } from '../../src/controls.js';

test('the hash names a forest only as the server takes names', () => {
  assert.equal(readHashText('#lat=1&forest=mars').forest, 'mars');
  assert.equal(readHashText('#lat=1').forest, undefined);
  assert.equal(forestName('moon.lola-118m_v2'), 'moon.lola-118m_v2');
  for (const bad of ['', 'a/b', 'a@1', '../info', '..', '.', '-x', 'x'.repeat(65), null]) {
    assert.equal(forestName(bad), undefined, String(bad));
  }
});

test("a named forest's info is under its name; the default's is the bare route", () => {
  assert.equal(forestInfoPath('mars'), '/v1/forests/mars/info');
  assert.equal(forestInfoPath(undefined), '/v1/info');
});

// Seen from `altitude` radii above its centre, a 45 degree camera takes in a half-width of
// atan(altitude * tan(22.5 degrees)) of arc, about: the footprint's larger side must fit.
test("a regional forest opens above its footprint's centre, all of it in view", () => {
  const alps = footprintView({ west: 5, south: 44, east: 11, north: 48 });
  assert.equal(alps.lat, 46);
  assert.equal(alps.lon, 8);
  const halfView = (alps.altitude * Math.tan(Math.PI / 8) * 180) / Math.PI;
  assert.ok(halfView >= (6 * Math.cos((46 * Math.PI) / 180)) / 2, `altitude ${alps.altitude}`);
  assert.ok(alps.altitude < 0.2);
  // Across the antimeridian: the centre is on it, not on the far side of the earth.
  const fiji = footprintView({ west: 170, south: -20, east: -170, north: -10 });
  assert.equal(Math.abs(fiji.lon), 180);
  // A footprint larger than the default view is seen from the default altitude.
  assert.equal(footprintView({ west: -170, south: -80, east: 170, north: 80 }).altitude, DEFAULT_VIEW.altitude);
});
