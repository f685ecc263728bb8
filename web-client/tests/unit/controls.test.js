import { test } from 'node:test';
import assert from 'node:assert/strict';
import { forestInfoPath, forestName, readHashText } from '../../src/controls.js';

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
