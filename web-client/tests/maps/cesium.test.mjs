// CesiumJS (npm cesium) on spherelet's quantized-mesh terrain (issue 17): the real `spherelet
// serve` on an etopo60 forest built here, a page it serves with CesiumTerrainProvider.fromUrl on
// /v1/quantized-mesh/, in Debian's headless Chromium.
//
//   SPHERELET=build/ci/cli/spherelet node --test web-client/tests/maps/cesium.test.mjs
//
// sampleTerrainMostDetailed at Everest, the Dead Sea and a mid-Atlantic point agrees with the
// raster's bilinear surface (etopo60.py, scipy: nothing of spherelet's) within the bound the
// server stated for the finest tile holding the point, plus the tile's height step; the globe is
// drawn (a screenshot, $SPHERELET_E2E_OUT/cesium-everest.png, whose pixels must vary).

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { cpSync, mkdirSync, mkdtempSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { CHROMIUM_ARGS, startServer, stopServer } from '../support/serve.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../../..');
const bin = path.resolve(repo, process.env.SPHERELET ?? 'build/ci/cli/spherelet');
const out = path.resolve(repo, process.env.SPHERELET_E2E_OUT ?? 'build/e2e');
const cesium = path.resolve(here, '../../node_modules/cesium/Build/Cesium');
const ETOPO60 = 'NETCDF:"/usr/share/ferret-vis/data/etopo60.cdf":ROSE';

const PAGE = `<!doctype html>
<html><head><meta charset="utf-8"><title>spherelet in CesiumJS</title>
<script>window.CESIUM_BASE_URL = '/Cesium/';</script>
<script src="/Cesium/Cesium.js"></script>
<link rel="stylesheet" href="/Cesium/Widgets/widgets.css">
<style>html, body, #globe { margin: 0; width: 100%; height: 100%; }</style></head>
<body><div id="globe"></div><script>
window.ready = (async () => {
  const terrain = await Cesium.CesiumTerrainProvider.fromUrl(location.origin + '/v1/quantized-mesh/',
                                                             { requestVertexNormals: true });
  const widget = new Cesium.CesiumWidget('globe', {
    terrainProvider: terrain, baseLayer: false, skyBox: false, skyAtmosphere: false,
    contextOptions: { webgl: { preserveDrawingBuffer: true } },
  });
  widget.scene.globe.enableLighting = true;
  widget.scene.globe.baseColor = Cesium.Color.fromCssColorString('#d8d0c0');
  widget.camera.setView({
    destination: Cesium.Cartesian3.fromDegrees(86.925, 26.6, 90000),
    orientation: { heading: 0, pitch: Cesium.Math.toRadians(-25), roll: 0 },
  });
  window.terrain = terrain;
  window.widget = widget;
  window.sample = async (places) => {
    const positions = places.map((p) => Cesium.Cartographic.fromDegrees(p.lon, p.lat));
    const done = await Cesium.sampleTerrainMostDetailed(terrain, positions);
    return done.map((c) => c.height);
  };
  window.settled = () => new Promise((resolve) => {
    const check = () => (widget.scene.globe.tilesLoaded ? resolve() : setTimeout(check, 100));
    check();
  });
})();
</script></body></html>`;

let work;
let server;
let base;
let browser;
let page;
const tileBounds = []; // {z, x, y, bound} of every mesh the page fetched
const consoleLines = [];

before(async () => {
  assert.ok(existsSync(bin), `no spherelet binary at ${bin} (set SPHERELET)`);
  assert.ok(existsSync(path.join(cesium, 'Cesium.js')), 'no cesium: npm ci in web-client');
  mkdirSync(out, { recursive: true });
  work = mkdtempSync(path.join(tmpdir(), 'spherelet-cesium-'));
  const web = path.join(work, 'web');
  mkdirSync(web);
  writeFileSync(path.join(web, 'index.html'), PAGE);
  cpSync(cesium, path.join(web, 'Cesium'), { recursive: true });
  const forest = path.join(work, 'etopo60.forest');
  execFileSync(
    bin,
    ['build', '--input', ETOPO60, '--output', forest, '--level', '6', '--tolerance', '20', '--max-level', '12'],
    { stdio: ['ignore', 'ignore', 'inherit'], timeout: 300_000 },
  );
  ({ server, base } = await startServer(bin, forest, web));
  browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: CHROMIUM_ARGS });
  page = await browser.newPage({ viewport: { width: 800, height: 600 } });
  page.on('console', (m) => consoleLines.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => consoleLines.push(`pageerror: ${e.message}`));
  page.on('response', (r) => {
    const m = /\/v1\/quantized-mesh\/(\d+)\/(\d+)\/(\d+)\.terrain/.exec(r.url());
    if (m && r.status() === 200) {
      tileBounds.push({ z: +m[1], x: +m[2], y: +m[3], bound: Number(r.headers()['x-spherelet-bound']) });
    }
  });
});

after(async () => {
  writeFileSync(path.join(out, 'cesium-console.log'), `${consoleLines.join('\n')}\n`);
  if (browser) await browser.close();
  await stopServer(server);
  if (work) rmSync(work, { recursive: true, force: true });
});

// The geographic (TMS) tile of zoom z holding (lat, lon), written here.
function tileOf(z, lat, lon) {
  const d = 180 / 2 ** z;
  return { x: Math.min(Math.floor((lon + 180) / d), 2 ** (z + 1) - 1), y: Math.min(Math.floor((lat + 90) / d), 2 ** z - 1) };
}

test('CesiumJS samples spherelet terrain within the tiles\' bounds, and draws it', { timeout: 300_000 }, async () => {
  await page.goto(`${base}/`);
  await page.evaluate(() => window.ready);
  const places = [
    { name: 'Everest', lat: 27.988, lon: 86.925 },
    { name: 'Dead Sea', lat: 31.5, lon: 35.5 },
    { name: 'mid-Atlantic', lat: 0.3, lon: -30.3 },
  ];
  const heights = await page.evaluate((p) => window.sample(p), places);
  const truth = JSON.parse(
    execFileSync('/usr/bin/python3', [path.join(here, 'etopo60.py')], {
      input: JSON.stringify(places.map((p) => [p.lat, p.lon])),
    }).toString(),
  );
  const figures = { places: [] };
  for (const [i, p] of places.entries()) {
    const holding = tileBounds.filter((t) => {
      const c = tileOf(t.z, p.lat, p.lon);
      return c.x === t.x && c.y === t.y;
    });
    assert.ok(holding.length > 0, `${p.name}: no mesh holding the point was fetched`);
    const finest = holding.reduce((a, b) => (b.z > a.z ? b : a));
    // Heights travel as 1/32767 of the tile's range: at most 11 km / 32767 = 0.34 m a step.
    const bound = finest.bound + 0.34;
    figures.places.push({ ...p, cesium: heights[i], source: truth[i], bound, tile: finest });
    assert.ok(
      Math.abs(heights[i] - truth[i]) <= bound,
      `${p.name}: Cesium ${heights[i]} m, source ${truth[i].toFixed(1)} m, bound ${bound.toFixed(1)} m`,
    );
  }
  await page.evaluate(() => window.settled());
  await page.screenshot({ path: path.join(out, 'cesium-everest.png') });
  const colours = await page.evaluate(() => {
    const canvas = window.widget.scene.canvas;
    const gl = window.widget.scene.context._gl;
    const px = new Uint8Array(canvas.width * canvas.height * 4);
    gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const seen = new Set();
    for (let i = 0; i < px.length; i += 4 * 97) seen.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
    return seen.size;
  });
  figures.colours = colours;
  writeFileSync(path.join(out, 'cesium-figures.json'), `${JSON.stringify(figures, null, 2)}\n`);
  assert.ok(colours > 20, `the globe has only ${colours} colours: no relief drawn`);
  assert.ok(!consoleLines.some((l) => l.startsWith('pageerror')), consoleLines.join('\n'));
});
