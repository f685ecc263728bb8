// End to end (issue 5): the real `spherelet serve` on a forest built here from Debian's etopo60,
// serving the built page (web-client/dist), driven in Debian's headless Chromium through
// playwright-core, with CHROMIUM_ARGS (tests/support/serve.mjs: with them Debian's chromium runs
// WebGL2 headless, in software on swiftshader).
//
//   SPHERELET=build/ci/cli/spherelet node --test web-client/tests/e2e/globe.test.mjs
//
// Screenshots go to $SPHERELET_E2E_OUT (default build/e2e/), with figures.json: the time from
// navigation to the first globe on screen (issue 5's target: <= 1 s on loopback), measured, not
// asserted.

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { CHROMIUM_ARGS, startServer } from '../support/serve.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../../..');
const bin = path.resolve(repo, process.env.SPHERELET ?? 'build/ci/cli/spherelet');
const dist = path.resolve(repo, 'web-client/dist');
const out = path.resolve(repo, process.env.SPHERELET_E2E_OUT ?? 'build/e2e');
const ETOPO60 = 'NETCDF:"/usr/share/ferret-vis/data/etopo60.cdf":ROSE';
// Deep enough for zooming to sharpen under bounds against the source: at level 8 the first view
// of etopo60 already needs the finest level somewhere (T is 752 m there).
const LEVEL = 10;
const WIDTH = 1024;
const HEIGHT = 720;

let work;
let forestFile;
let server;
let base;
let browser;
let page;
const figures = {};
const consoleLines = [];

before(async () => {
  assert.ok(existsSync(bin), `no spherelet binary at ${bin} (set SPHERELET)`);
  assert.ok(existsSync(path.join(dist, 'index.html')), `no built page in ${dist}: npm run build`);
  mkdirSync(out, { recursive: true });
  work = mkdtempSync(path.join(tmpdir(), 'spherelet-e2e-'));
  forestFile = path.join(work, 'etopo60.forest');
  execFileSync(bin, ['build', '--input', ETOPO60, '--output', forestFile, '--level', String(LEVEL)], {
    stdio: ['ignore', 'ignore', 'inherit'],
    timeout: 120_000,
  });
  ({ server, base } = await startServer(bin, forestFile, dist));
  browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: CHROMIUM_ARGS });
  page = await browser.newPage({ viewport: { width: WIDTH, height: HEIGHT } });
  page.on('console', (m) => consoleLines.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => consoleLines.push(`pageerror: ${e.message}`));
});

after(async () => {
  writeFileSync(path.join(out, 'figures.json'), `${JSON.stringify(figures, null, 2)}\n`);
  writeFileSync(path.join(out, 'console.log'), `${consoleLines.join('\n')}\n`);
  if (browser) await browser.close();
  if (server) {
    server.kill('SIGTERM');
    await new Promise((resolve) => server.once('exit', resolve));
  }
  if (work) rmSync(work, { recursive: true, force: true });
});

async function settle(label, timeout = 60_000) {
  try {
    await page.waitForFunction(() => window.spherelet && window.spherelet.idle(), null, {
      timeout,
      polling: 100,
    });
  } catch (e) {
    const state = await page.evaluate(() => JSON.stringify(window.spherelet?.stats)).catch(() => '');
    throw new Error(`${label}: the globe did not settle in ${timeout} ms (${state}; ${e.message})`);
  }
  // One more frame, so that the settled mesh is on the canvas.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  return page.evaluate(() => ({
    ...window.spherelet.stats,
    view: window.spherelet.view,
    visibleDeepestLevel: window.spherelet.visibleDeepestLevel,
    panelDeepestLevel: Number(document.getElementById('stat-deepest-level').dataset.value),
    panelDeepestText: document.getElementById('stat-deepest-level').textContent,
    panelBound: Number(document.getElementById('stat-bound').dataset.value),
    panelBoundText: document.getElementById('stat-bound').textContent,
  }));
}

// The canvas's pixels, read in the page (the WebGL buffer is preserved), on a 128 x 90 grid.
function pixels() {
  return page.evaluate(() => {
    const src = document.getElementById('globe');
    const c = document.createElement('canvas');
    c.width = 128;
    c.height = 90;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0, c.width, c.height);
    return Array.from(g.getImageData(0, 0, c.width, c.height).data);
  });
}

// Independent of the page's own colour code: ocean is clearly blue, land clearly green or brown.
function classify(rgba) {
  let ocean = 0;
  let land = 0;
  for (let i = 0; i < rgba.length; i += 4) {
    const [r, g, b] = [rgba[i], rgba[i + 1], rgba[i + 2]];
    if (b > r + 40 && b >= g) ocean += 1;
    else if ((g > b + 15 || r > b + 15) && r + g + b > 80) land += 1;
  }
  const n = rgba.length / 4;
  return { ocean: ocean / n, land: land / n };
}

// Canvas pixels of the background colour (#05070d) at full resolution: where the globe fills the
// screen, any is a hole or a crack. With `crop` < 1, only those in the middle `crop` of the
// canvas's width and height.
function backgroundPixels(p = page, crop = 1) {
  return p.evaluate((crop) => {
    const src = document.getElementById('globe');
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let y = 0; y < c.height; ++y) {
      if (Math.abs(y - c.height / 2) > (crop * c.height) / 2) continue;
      for (let x = 0; x < c.width; ++x) {
        if (Math.abs(x - c.width / 2) > (crop * c.width) / 2) continue;
        const i = 4 * (y * c.width + x);
        if (d[i] < 16 && d[i + 1] < 16 && d[i + 2] < 28) n += 1;
      }
    }
    return n;
  }, crop);
}

function meanDifference(a, b) {
  let sum = 0;
  for (let i = 0; i < a.length; i += 4) {
    sum += Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]);
  }
  return sum / ((a.length / 4) * 3);
}

let first;
let firstPixels;

test('the globe renders ocean and land colours after navigation', { timeout: 90_000 }, async () => {
  // Far out and at the coarsest tolerance, so that zooming has levels left to bring.
  await page.goto(`${base}/#lat=20&lon=60&alt=3.5&tol=8`);
  await page.waitForFunction(() => window.spherelet && window.spherelet.firstGlobeMs !== null, null, {
    timeout: 30_000,
  });
  figures.firstGlobeMs = await page.evaluate(() => window.spherelet.firstGlobeMs);
  // Where the time went (ms from the navigation's start): the entry script, three.js evaluated,
  // the renderer made, /v1/info and the core in the worker; and the machine's load meanwhile.
  figures.firstGlobeMarks = await page.evaluate(() => window.spherelet.marks);
  // The worker's side, on the same clock: its start, core and info ready, the world stream's
  // request, first bytes and end, the first mesh from patches posted.
  figures.workerMarks = await page.evaluate(() => window.spherelet.stats?.startedAt?.marks ?? null);
  figures.loadAverage = (await import('node:os')).loadavg();
  first = await settle('first view');
  figures.firstView = first;
  await page.screenshot({ path: path.join(out, '1-globe.png') });
  firstPixels = await pixels();
  const share = classify(firstPixels);
  figures.firstShare = share;
  assert.ok(share.ocean > 0.05, `ocean pixels ${share.ocean}`);
  assert.ok(share.land > 0.02, `land pixels ${share.land}`);
  assert.deepEqual(await page.evaluate(() => window.spherelet.errors), []);
  assert.ok(first.deepestLevel >= 1, `deepest level ${first.deepestLevel}`);
  // The panel shows the deepest level in sight, which the whole mesh's bounds.
  assert.equal(first.panelDeepestLevel, first.visibleDeepestLevel);
  assert.ok(first.visibleDeepestLevel >= 1 && first.visibleDeepestLevel <= first.deepestLevel,
    `visible ${first.visibleDeepestLevel}, mesh ${first.deepestLevel}`);
  const panel = await page.locator('#stat-max-error').getAttribute('data-value');
  assert.equal(Number(panel), first.maxError);
});

// A screenshot (PNG bytes) on the same 128 x 90 grid as pixels(), decoded in the page.
function screenshotPixels(png) {
  return page.evaluate(async (src) => {
    const img = new Image();
    await new Promise((resolve, reject) => {
      img.onload = resolve;
      img.onerror = reject;
      img.src = src;
    });
    const c = document.createElement('canvas');
    c.width = 128;
    c.height = 90;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0, c.width, c.height);
    return Array.from(g.getImageData(0, 0, c.width, c.height).data);
  }, `data:image/png;base64,${png.toString('base64')}`);
}

// The first frame (src/first-frame.js) with main.js withheld, so that three.js never loads: it
// alone must put the globe on screen, and the same picture as three's (same shaders, tints and
// camera), or the first globe the page reports would not be the globe.
test('boot.js draws the first globe by itself, as three draws it', { timeout: 60_000 }, async () => {
  assert.ok(firstPixels, 'needs the first view');
  const context = await browser.newContext({ viewport: { width: WIDTH, height: HEIGHT } });
  try {
    const alone = await context.newPage();
    await alone.route(/\/assets\/main-[^/]*\.js$/, (route) => route.abort());
    await alone.goto(`${base}/#lat=20&lon=60&alt=3.5&tol=8`);
    await alone.waitForFunction(() => window.sphereletMarks?.firstFrameGlobe !== undefined, null,
      { timeout: 30_000 });
    await alone.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    assert.equal(await alone.evaluate(() => window.spherelet), undefined, 'three.js loaded');
    const png = await alone.screenshot({ path: path.join(out, '1-first-frame.png') });
    const shot = await screenshotPixels(png);
    const share = classify(shot);
    figures.firstFrameShare = share;
    assert.ok(share.ocean > 0.05, `ocean pixels ${share.ocean}`);
    assert.ok(share.land > 0.02, `land pixels ${share.land}`);
    // Right of the panel (which is empty without main.js), against three's settled canvas.
    const right = (rgba) => rgba.filter((_, i) => (i >> 2) % 128 >= 40);
    const diff = meanDifference(right(shot), right(firstPixels));
    figures.firstFrameDifference = diff;
    assert.ok(diff < 4, `the first frame differs from three's globe by ${diff} on average`);
  } finally {
    await context.close();
  }
});

test('zooming onto the Himalaya brings more patches, a lower max_error, a deeper level', {
  timeout: 120_000,
}, async () => {
  assert.ok(first, 'needs the first view');
  // Over Nepal from far, then the wheel (the real input path) down towards it.
  await page.evaluate(() => {
    location.hash = '#lat=28&lon=86&alt=2.2';
  });
  await settle('over Nepal');
  await page.mouse.move(WIDTH / 2, HEIGHT / 2);
  const before = await page.evaluate(() => window.spherelet.view.altitude);
  await page.keyboard.press('+');
  await page.keyboard.press('ArrowLeft');
  const keyed = await settle('keys');
  assert.ok(keyed.view.altitude < before, `'+' did not zoom (${keyed.view.altitude})`);
  assert.ok(keyed.view.lon !== 86, 'an arrow did not pan');
  await page.keyboard.press('ArrowRight'); // back over Nepal
  for (let i = 0; i < 7; ++i) {
    await page.mouse.wheel(0, -240);
    await page.waitForTimeout(50);
  }
  const zoomed = await settle('zoomed in');
  figures.zoomedView = zoomed;
  await page.screenshot({ path: path.join(out, '2-himalaya.png') });
  assert.ok(zoomed.view.altitude < 0.2, `altitude ${zoomed.view.altitude}`);
  assert.ok(zoomed.patchesHeld > first.patchesHeld, `${zoomed.patchesHeld} <= ${first.patchesHeld}`);
  assert.ok(zoomed.maxError < first.maxError, `${zoomed.maxError} >= ${first.maxError}`);
  assert.ok(zoomed.deepestLevel > first.deepestLevel, `${zoomed.deepestLevel} <= ${first.deepestLevel}`);
  assert.ok(zoomed.visibleDeepestLevel > first.visibleDeepestLevel,
    `visible ${zoomed.visibleDeepestLevel} <= ${first.visibleDeepestLevel}`);
  assert.equal(zoomed.panelDeepestLevel, zoomed.visibleDeepestLevel);
  // The forest's bounds hold against the source (format version 3): the bound is that of the
  // stream the view is held at, no more than what the view asked for (never below T).
  assert.equal(zoomed.panelDeepestText, `${zoomed.visibleDeepestLevel} (forest: ${LEVEL})`);
  assert.ok(zoomed.panelBound <= zoomed.maxError, `bound ${zoomed.panelBound}, asked ${zoomed.maxError}`);
  assert.equal(zoomed.panelBound, zoomed.bound);
  assert.match(zoomed.panelBoundText, / against the source$/);
  assert.ok(zoomed.bytesReceived > first.bytesReceived);
  const diff = meanDifference(firstPixels, await pixels());
  figures.pictureDifference = diff;
  assert.ok(diff > 10, `the picture barely changed (${diff})`);
  assert.deepEqual(await page.evaluate(() => window.spherelet.errors), []);
});

test('a click reads out latitude, longitude and an elevation that /v1/elevation agrees with', {
  timeout: 60_000,
}, async () => {
  await page.mouse.click(WIDTH / 2 + 37, HEIGHT / 2 - 21);
  await page.waitForFunction(() => window.spherelet.picks.some((p) => !p.pending), null, {
    timeout: 10_000,
  });
  const pick = await page.evaluate(() => window.spherelet.picks.find((p) => !p.pending));
  await page.screenshot({ path: path.join(out, '3-click.png') });
  assert.ok(Math.abs(pick.lat - 28) < 1 && Math.abs(pick.lon - 86) < 1, JSON.stringify(pick));
  assert.ok(Number.isFinite(pick.elevation), JSON.stringify(pick));
  const text = await page.locator('#pick').textContent();
  assert.match(text, new RegExp(`${Math.round(pick.elevation)} m`));
  const url = `${base}/v1/elevation?lat=${pick.lat}&lon=${pick.lon}&max_error=${pick.maxError}`;
  const server = await (await fetch(url)).json();
  figures.pick = { pick, server };
  // Both are within max_error of the full-resolution representation (docs/design.md, "The error
  // bound"): the client's by the region rule, the server's by its bound.
  const allowed = pick.maxError + server.bound + 1e-6;
  assert.ok(Math.abs(pick.elevation - server.value) <= allowed,
    `client ${pick.elevation} m, server ${server.value} m, allowed ${allowed} m`);
});

test('no holes or cracks at the antimeridian, the poles and across levels', { timeout: 180_000 }, async () => {
  const places = [
    ['antimeridian', 0, 180],
    ['north-pole', 89.5, 0],
    ['south-pole', -89.5, 90],
    ['himalaya', 28, 86],
  ];
  figures.holes = {};
  for (const [name, lat, lon] of places) {
    // Close enough that the globe fills the screen, at the finest tolerance (levels mix).
    await page.evaluate(([la, lo]) => {
      location.hash = `#lat=${la}&lon=${lo}&alt=0.3&tol=1&exag=10`;
    }, [lat, lon]);
    const s = await settle(name);
    await page.screenshot({ path: path.join(out, `4-${name}.png`) });
    const holes = await backgroundPixels();
    figures.holes[name] = { holes, box: s.view.box, deepestLevel: s.deepestLevel, maxError: s.maxError };
    assert.equal(holes, 0, `${name}: ${holes} background pixels inside the globe`);
    if (name === 'antimeridian') assert.ok(s.view.box[0] > s.view.box[2], `box ${s.view.box}`);
    if (name.endsWith('pole')) assert.ok(s.view.box[0] === -180 && s.view.box[2] === 180);
  }
  assert.deepEqual(await page.evaluate(() => window.spherelet.errors), []);
});

test('detail that left the view is freed', { timeout: 60_000 }, async () => {
  const atHimalaya = await page.evaluate(() => window.spherelet.stats);
  await page.evaluate(() => {
    location.hash = '#lat=-13&lon=-72&alt=0.08&tol=2&exag=10'; // the Andes, far from it
  });
  const andes = await settle('the Andes');
  figures.freed = { before: atHimalaya.patchesFreed, after: andes.patchesFreed };
  assert.ok(andes.patchesFreed > atHimalaya.patchesFreed, JSON.stringify(figures.freed));
  assert.ok(andes.patchesHeld < andes.patchesReceived, 'every patch ever received is still held');
});

// Two fingers through CDP's touch input (Chromium turns the touches into pointer events, as a
// phone's would): spreading them zooms in by the ratio of their distances, as the wheel zooms,
// and the finer view brings finer patches; pinching back zooms out again.
test('a pinch zooms like the wheel (touch events through CDP)', { timeout: 90_000 }, async () => {
  await page.evaluate(() => {
    location.hash = '#lat=28&lon=86&alt=2.2&tol=2&exag=10';
  });
  const start = await settle('before the pinch');
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Emulation.setTouchEmulationEnabled', { enabled: true, maxTouchPoints: 5 });
  const [cx, cy] = [WIDTH / 2, HEIGHT / 2];
  const pinch = async (from, to) => {
    const points = (d) => [{ x: cx - d, y: cy, id: 0 }, { x: cx + d, y: cy + 0.5 * d, id: 1 }];
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: points(from) });
    for (let k = 1; k <= 8; ++k) {
      const d = from + ((to - from) * k) / 8;
      await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: points(d) });
      await page.waitForTimeout(20);
    }
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
  };
  const picks = await page.evaluate(() => window.spherelet.picks.length);
  await pinch(40, 160);
  const spread = await settle('after spreading two fingers');
  const ratio = spread.view.altitude / start.view.altitude;
  figures.pinch = { start: start.view, spread: spread.view, ratio };
  // The altitude scales with the inverse of the fingers' distance: 40 -> 160 px is 4x closer.
  assert.ok(Math.abs(ratio - 0.25) < 0.01, `altitude ratio ${ratio}, expected 0.25`);
  assert.ok(spread.maxError < start.maxError, `${spread.maxError} >= ${start.maxError}`);
  assert.ok(spread.patchesHeld > start.patchesHeld, `${spread.patchesHeld} <= ${start.patchesHeld}`);
  assert.equal(await page.evaluate(() => window.spherelet.picks.length), picks, 'a pinch is not a click');
  await pinch(160, 40);
  const back = await settle('after pinching back');
  figures.pinch.back = back.view;
  assert.ok(Math.abs(back.view.altitude / start.view.altitude - 1) < 0.01,
    `altitude ${back.view.altitude}, started at ${start.view.altitude}`);
  await cdp.send('Emulation.setTouchEmulationEnabled', { enabled: false });
  await cdp.detach();
  assert.deepEqual(await page.evaluate(() => window.spherelet.errors), []);
});

// Rec. 709 luma of each pixel of a pixels() grid.
function luminance(rgba) {
  const out = new Array(rgba.length / 4);
  for (let i = 0; i < rgba.length; i += 4) {
    out[i >> 2] = 0.2126 * rgba[i] + 0.7152 * rgba[i + 1] + 0.0722 * rgba[i + 2];
  }
  return out;
}

function standardDeviation(xs) {
  const mean = xs.reduce((a, b) => a + b, 0) / xs.length;
  return Math.sqrt(xs.reduce((a, x) => a + (x - mean) ** 2, 0) / xs.length);
}

// One view with the hillshade on and off (the panel's checkbox, the real input path): the
// luminance's standard deviation of each, and the hillshade's own share, the standard deviation
// of shaded / unshaded pixel by pixel (the same mesh, the same tints: what the light does).
async function shadedAndNot(label, hash) {
  await page.evaluate((h) => {
    location.hash = h;
  }, `${hash}&shade=1`);
  const view = await settle(`${label}, shaded`);
  await page.screenshot({ path: path.join(out, `7-${label}.png`) });
  const on = luminance(await pixels());
  await page.locator('#shading').click();
  await settle(`${label}, unshaded`);
  assert.match(await page.evaluate(() => location.hash), /&shade=0/);
  await page.screenshot({ path: path.join(out, `7-${label}-unshaded.png`) });
  const off = luminance(await pixels());
  await page.locator('#shading').click();
  await settle(`${label}, shaded again`);
  const ratio = on.map((x, i) => x / Math.max(off[i], 1)).filter((_, i) => off[i] > 8);
  return {
    sdShaded: standardDeviation(on),
    sdUnshaded: standardDeviation(off),
    hillshade: standardDeviation(ratio),
    maxError: view.maxError,
    visibleDeepestLevel: view.visibleDeepestLevel,
  };
}

// Issue 16: relief legible in a view straight down, from a light in each point's own frame
// (north-west, 45 degrees up), so the centre of any view shows it. On this forest (etopo60: one
// sample a degree) a 1,900 km high view holds enough samples for relief; closer, it has none.
test('a view straight down shows the relief: the hillshade adds contrast over mountains', {
  timeout: 180_000,
}, async () => {
  if (page.url() === 'about:blank') await page.goto(`${base}/#lat=20&lon=60&alt=3.5`);
  figures.hillshade = {};
  const mountains = await shadedAndNot('nadir-himalaya', '#lat=30&lon=88&alt=0.3&tol=2&exag=10');
  figures.hillshade.himalaya = mountains;
  const flat = await shadedAndNot('nadir-pacific', '#lat=-30&lon=-100&alt=0.3&tol=2&exag=10');
  figures.hillshade.flatSea = flat;
  const low = await shadedAndNot('nadir-himalaya-1x', '#lat=30&lon=88&alt=0.3&tol=2&exag=1');
  figures.hillshade.himalaya1x = low;
  // The brief's view (318 km over Everest at 1x): measured, not asserted here, since etopo60 has
  // two or three samples across it.
  figures.hillshade.everest1x = await shadedAndNot('nadir-everest-1x', '#lat=28&lon=86&alt=0.05&tol=2&exag=1');
  // Measured (2026-12-20, swiftshader): sd 41.3 shaded against 39.3 (+5 %); the shade's own sd
  // 0.066 over the Himalaya, 0.017 over the flat sea, 0.0072 at 1x.
  assert.ok(mountains.sdShaded > 1.03 * mountains.sdUnshaded,
    `over the Himalaya the luminance's sd is ${mountains.sdShaded} shaded, ${mountains.sdUnshaded} not`);
  assert.ok(mountains.hillshade > 0.04, `the hillshade changes the Himalaya by ${mountains.hillshade}`);
  assert.ok(mountains.hillshade > 3 * flat.hillshade,
    `the hillshade: ${mountains.hillshade} over the Himalaya, ${flat.hillshade} over the flat sea`);
  // The exaggeration steepens the relief and so the shading (1x: the same patches, held); small
  // slopes scale with it, so about 10 times.
  assert.ok(mountains.hillshade > 4 * low.hillshade,
    `the hillshade: ${mountains.hillshade} at 10x, ${low.hillshade} at 1x`);
  assert.deepEqual(await page.evaluate(() => window.spherelet.errors), []);
});

// A forest whose bounds hold against the source (format version 3), with its /v1/info changed on
// the way to a tolerance of our choosing (T = 500 m, max_level 11 beside the base level LEVEL):
// the panel says against what the bound holds and the forest's deepest level, and max_error stops
// at T however close the view.
test('a forest with bounds against the source: the panel says so and max_error stops at T', {
  timeout: 120_000,
}, async () => {
  const context = await browser.newContext({ viewport: { width: WIDTH, height: HEIGHT } });
  try {
    await context.route('**/v1/info', async (route) => {
      const response = await route.fetch();
      const info = await response.json();
      await route.fulfill({
        response,
        json: { ...info, bound_kind: 'source', tolerance: 500, min_max_error: 500, max_level: 11 },
      });
    });
    const p = await context.newPage();
    await p.goto(`${base}/#lat=28&lon=86&alt=0.05&tol=2&exag=10`);
    await p.waitForFunction(() => window.spherelet && window.spherelet.idle(), null,
      { timeout: 60_000, polling: 100 });
    const s = await p.evaluate(() => ({
      stats: window.spherelet.stats,
      view: window.spherelet.view,
      visible: window.spherelet.visibleDeepestLevel,
      errors: window.spherelet.errors,
      dataset: document.querySelector('[data-field=dataset]').textContent,
      bound: document.getElementById('stat-bound').textContent,
      boundValue: Number(document.getElementById('stat-bound').dataset.value),
      deepest: document.getElementById('stat-deepest-level').textContent,
    }));
    await p.screenshot({ path: path.join(out, '8-source-bounds.png') });
    figures.sourceBounds = s;
    assert.deepEqual(s.errors, []);
    // 367 m a pixel at 2 px and 10x asks for 64 m; T is all there is.
    assert.equal(s.view.maxError, 500);
    assert.equal(s.stats.maxError, 500);
    assert.equal(s.boundValue, 500);
    assert.equal(s.bound, '500 m against the source');
    assert.equal(s.deepest, `${s.visible} (forest: 11)`);
    assert.match(s.dataset, new RegExp(`levels ${LEVEL} to 11, T 500 m$`));
  } finally {
    await context.close();
  }
});

// A forest refined below its base level to a tolerance (format version 4, deep patches): zoomed
// in over the Himalaya the globe keeps sharpening below the base level, the worker asks its
// regions with deep=1, and the panel's bound reaches the forest's tolerance.
test('a forest refined below its base level: zooming sharpens below it, down to T', {
  timeout: 180_000,
}, async () => {
  const forest = path.join(work, 'etopo60-deep.forest');
  execFileSync(bin, ['build', '--input', ETOPO60, '--output', forest, '--level', '6',
    '--tolerance', '50', '--max-level', '12', '--deep-band', '2'], {
    stdio: ['ignore', 'ignore', 'inherit'],
    timeout: 120_000,
  });
  const deep = await startServer(bin, forest, dist);
  const context = await browser.newContext({ viewport: { width: WIDTH, height: HEIGHT } });
  try {
    const info = await (await fetch(`${deep.base}/v1/info`)).json();
    assert.ok(info.max_level > info.level && Number(info.deep_patches) > 0);
    const regions = [];
    const p = await context.newPage();
    p.on('request', (r) => {
      if (r.url().includes('/region?')) regions.push(r.url()); // under the versioned base
    });
    await p.goto(`${deep.base}/#lat=28&lon=86&alt=0.02&tol=2&exag=10`);
    await p.waitForFunction(() => window.spherelet && window.spherelet.idle(), null,
      { timeout: 90_000, polling: 100 });
    const s = await p.evaluate(() => ({
      stats: window.spherelet.stats,
      visible: window.spherelet.visibleDeepestLevel,
      errors: window.spherelet.errors,
      boundValue: Number(document.getElementById('stat-bound').dataset.value),
      deepest: document.getElementById('stat-deepest-level').textContent,
    }));
    await p.screenshot({ path: path.join(out, '9-deep-levels.png') });
    figures.deepLevels = { ...s, regions: regions.length, info: { level: info.level,
      max_level: info.max_level, tolerance: info.tolerance, base_tolerance: info.base_tolerance } };
    assert.deepEqual(s.errors, []);
    assert.ok(regions.length > 0 && regions.every((u) => u.includes('deep=1')), regions.join(' '));
    assert.ok(s.visible > info.level, `visible deepest ${s.visible}, base level ${info.level}`);
    assert.equal(s.deepest, `${s.visible} (forest: ${info.max_level})`);
    // The view asks for less than the base's tolerance; what it holds meets the forest's T.
    assert.ok(info.base_tolerance > 2 * info.tolerance);
    assert.equal(s.stats.maxError, info.tolerance);
    assert.equal(s.boundValue, info.tolerance);
  } finally {
    await context.close();
    deep.server.kill('SIGTERM');
  }
});

// etopo60's forest over Asia, 50 x 40 cells of a degree (60..110 E, 10..50 N), exported as
// `format` to `out`; and a raster built on its own as a regional forest (level 6, refined to 50 m).
function exportAsia(out, format) {
  execFileSync(bin, ['export', forestFile, '--bbox=60,10,110,50', '--width', '50', '--height', '40',
    '--max-error', '0', '--format', format, '--out', out],
  { stdio: ['ignore', 'ignore', 'inherit'], timeout: 60_000 });
}

function buildRegional(input, output) {
  execFileSync(bin, ['build', '--input', input, '--output', output, '--level', '6',
    '--tolerance', '50', '--max-level', '10'], { stdio: ['ignore', 'ignore', 'inherit'], timeout: 60_000 });
  return output;
}

// A regional forest (docs/design.md, "Regional forests"): 50 x 40 samples over Asia, exported
// from the etopo60 forest with `spherelet export` and built on their own. The page opens above
// the footprint (no view in the hash) and draws nothing outside it: from the same view, the
// globe of the whole earth leaves far fewer background pixels than the regional one, whose
// middle is still land.
test('a regional forest: the page opens above its footprint and draws nothing outside it', {
  timeout: 180_000,
}, async () => {
  const tif = path.join(work, 'asia.tif');
  const regional = path.join(work, 'asia.forest');
  exportAsia(tif, 'geotiff');
  const asia = await startServer(bin, buildRegional(tif, regional), dist);
  const context = await browser.newContext({ viewport: { width: WIDTH, height: HEIGHT } });
  try {
    const info = await (await fetch(`${asia.base}/v1/info`)).json();
    assert.deepEqual(info.footprint, { west: 60.5, south: 10.5, east: 109.5, north: 49.5 });
    const look = async (url) => {
      const p = await context.newPage();
      await p.goto(url);
      await p.waitForFunction(() => window.spherelet && window.spherelet.idle(), null,
        { timeout: 90_000, polling: 100 });
      await p.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
      const seen = {
        background: (await backgroundPixels(p)) / (WIDTH * HEIGHT),
        middle: await backgroundPixels(p, 0.2),
        ...(await p.evaluate(() => ({ view: window.spherelet.view, errors: window.spherelet.errors }))),
      };
      return { p, seen };
    };
    const r = await look(`${asia.base}/`);
    await r.p.screenshot({ path: path.join(out, '10-regional.png') });
    const v = r.seen.view;
    assert.deepEqual(r.seen.errors, []);
    assert.ok(Math.abs(v.lat - 30) < 1e-6 && Math.abs(v.lon - 85) < 1e-6, JSON.stringify(v));
    const g = await look(`${base}/#lat=30&lon=85&alt=${v.altitude}`);
    figures.regional = { regional: r.seen, global: g.seen };
    assert.equal(r.seen.middle, 0, 'the footprint itself is drawn');
    assert.ok(r.seen.background > g.seen.background + 0.1,
      `background: regional ${r.seen.background}, global ${g.seen.background}`);
  } finally {
    await context.close();
    asia.server.kill('SIGTERM');
  }
});

// A regional forest's NODATA hole (docs/http.md, "Regional forests"): 50 x 40 samples over Asia
// as an ASCII grid whose 6 x 4 samples over Tibet are NODATA. /v1/info gives the hole, and the
// page draws no triangle whose centroid's nearest sample is in it, while the ring of samples
// round it is drawn.
test('a regional forest: nothing is drawn in its NODATA hole, its rim is', {
  timeout: 180_000,
}, async () => {
  const grid = path.join(work, 'asia.json');
  exportAsia(grid, 'json');
  const { values } = JSON.parse(readFileSync(grid, 'utf8'));
  // Sample (row, col) is centred on 49.5 - row N, 60.5 + col E; rows from the north.
  const inHole = (lat, lon) => lat > 30 && lat < 34 && lon > 84 && lon < 90;
  const rows = [];
  for (let r = 0; r < 40; ++r) {
    const row = [];
    for (let c = 0; c < 50; ++c) row.push(inHole(49.5 - r, 60.5 + c) ? -9999 : values[r * 50 + c].toFixed(1));
    rows.push(row.join(' '));
  }
  const asc = path.join(work, 'asia-holed.asc');
  writeFileSync(asc, ['ncols 50', 'nrows 40', 'xllcorner 60', 'yllcorner 10', 'cellsize 1',
    'NODATA_value -9999', ...rows, ''].join('\n'));
  const asia = await startServer(bin, buildRegional(asc, path.join(work, 'asia-holed.forest')), dist);
  const context = await browser.newContext({ viewport: { width: WIDTH, height: HEIGHT } });
  try {
    const info = await (await fetch(`${asia.base}/v1/info`)).json();
    assert.equal(info.hole_samples, '24');
    assert.deepEqual(info.holes.runs, [16, 24, 30, 17, 24, 30, 18, 24, 30, 19, 24, 30]);
    const p = await context.newPage();
    await p.goto(`${asia.base}/#lat=32&lon=87&alt=0.3`);
    await p.waitForFunction(() => window.spherelet && window.spherelet.idle(), null,
      { timeout: 90_000, polling: 100 });
    await p.screenshot({ path: path.join(out, '11-regional-hole.png') });
    // Each drawn triangle's centroid, as latitude and longitude, sorted by the nearest sample.
    const seen = await p.evaluate(() => {
      const { positions, indices } = window.spherelet.drawn;
      const near = { hole: 0, rim: 0 };
      for (let t = 0; t < indices.length; t += 3) {
        let x = 0, y = 0, z = 0;
        for (let k = 0; k < 3; ++k) {
          x += positions[3 * indices[t + k]];
          y += positions[3 * indices[t + k] + 1];
          z += positions[3 * indices[t + k] + 2];
        }
        const lat = (Math.atan2(z, Math.hypot(x, y)) * 180) / Math.PI;
        const lon = (Math.atan2(y, x) * 180) / Math.PI;
        const row = Math.round(49.5 - lat), col = Math.round(lon - 60.5);
        const hole = row >= 16 && row <= 19 && col >= 24 && col <= 29;
        const rim = !hole && row >= 15 && row <= 20 && col >= 23 && col <= 30;
        near.hole += hole;
        near.rim += rim;
      }
      return { ...near, errors: window.spherelet.errors };
    });
    figures.hole = seen;
    assert.deepEqual(seen.errors, []);
    assert.equal(seen.hole, 0, 'triangles drawn in the hole');
    assert.ok(seen.rim > 20, `only ${seen.rim} triangles drawn round the hole`);
  } finally {
    await context.close();
    asia.server.kill('SIGTERM');
  }
});

// Several forests on one server (docs/http.md, "Forests"): the globe asks every region under the
// versioned base /v1/info names, the panel offers the forests, and choosing the other one starts
// the page again on it (#forest=NAME), its regions under that forest's versioned base.
test('several forests: regions under the versioned base, and the switch loads the other', {
  timeout: 180_000,
}, async () => {
  const coarse = path.join(work, 'etopo60-coarse.forest');
  execFileSync(bin, ['build', '--input', ETOPO60, '--output', coarse, '--level', '6',
    '--quantum', '4'], { stdio: ['ignore', 'ignore', 'inherit'], timeout: 120_000 });
  const two = await startServer(bin, [`earth=${forestFile}`, `coarse=${coarse}`], dist);
  const context = await browser.newContext({ viewport: { width: WIDTH, height: HEIGHT } });
  try {
    const list = await (await fetch(`${two.base}/v1/forests`)).json();
    const baseOf = (name) => list.forests.find((f) => f.name === name).base;
    const regions = [];
    const p = await context.newPage();
    p.on('request', (r) => {
      if (r.url().includes('/region?')) regions.push(r.url());
    });
    const idle = () => p.waitForFunction(() => window.spherelet && window.spherelet.idle(), null,
      { timeout: 90_000, polling: 100 });
    await p.goto(`${two.base}/#lat=20&lon=60&alt=2.2`);
    await idle();
    assert.ok(regions.length > 0);
    for (const u of regions) assert.ok(u.startsWith(`${two.base}${baseOf('earth')}/region?`), u);
    await p.waitForFunction(() => !document.getElementById('forest-switch').hidden);
    const options = await p.$$eval('#forest option', (os) => os.map((o) => o.value));
    assert.deepEqual(options, ['earth', 'coarse']);
    regions.length = 0;
    await Promise.all([p.waitForEvent('load'), p.selectOption('#forest', 'coarse')]);
    await idle();
    const shown = await p.evaluate(() => ({ name: window.spherelet.info.name, hash: location.hash,
      errors: window.spherelet.errors, level: window.spherelet.info.level }));
    figures.forests = { ...shown, regions: regions.length };
    assert.deepEqual(shown.errors, []);
    assert.equal(shown.name, 'coarse');
    assert.equal(shown.level, 6);
    assert.ok(shown.hash.includes('forest=coarse'), shown.hash);
    assert.ok(regions.length > 0);
    for (const u of regions) assert.ok(u.startsWith(`${two.base}${baseOf('coarse')}/region?`), u);
  } finally {
    await context.close();
    two.server.kill('SIGTERM');
  }
});

// Issue 5: "works in current Chromium and Firefox". Debian's firefox-esr (scripts/setup.sh installs
// it with xvfb) in a virtual X server, driven over WebDriver BiDi by tests/firefox/check.mjs:
// the view settles with no error and the canvas shows ocean and land.
test('the globe renders in Firefox (firefox-esr under Xvfb)', { timeout: 200_000 }, async () => {
  const check = path.join(repo, 'web-client/tests/firefox/check.mjs');
  const shot = path.join(out, '6-firefox.png');
  const args = ['-a', '-s', '-screen 0 1280x800x24', process.execPath, '--experimental-websocket',
    check, `${base}/#lat=20&lon=60&alt=2.2`, shot];
  const { code, stdout, stderr } = await new Promise((resolve, reject) => {
    const child = spawn('xvfb-run', args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let o = '';
    let e = '';
    child.stdout.on('data', (d) => { o += d; });
    child.stderr.on('data', (d) => { e += d; });
    child.once('error', (err) => reject(new Error(`xvfb-run: ${err.message} (scripts/setup.sh installs firefox-esr and xvfb)`)));
    child.once('exit', (c) => resolve({ code: c, stdout: o, stderr: e }));
  });
  const last = stdout.trim().split('\n').pop() ?? '';
  try {
    figures.firefox = JSON.parse(last);
  } catch {
    figures.firefox = { output: stdout.slice(-2000), stderr: stderr.slice(-2000) };
  }
  assert.equal(code, 0, `firefox check failed: ${stdout.slice(-2000)} ${stderr.slice(-2000)}`);
});
