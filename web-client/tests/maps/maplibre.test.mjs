// MapLibre GL JS (npm maplibre-gl) on spherelet's raster-dem tiles (issue 17): the real
// `spherelet serve` on an etopo60 forest built here, a page it serves with spherelet's TileJSON as
// a `raster-dem` source, `terrain` on and a hillshade layer, in Debian's headless Chromium.
//
//   SPHERELET=build/ci/cli/spherelet node --test web-client/tests/maps/maplibre.test.mjs
//
// The map renders relief (a screenshot, $SPHERELET_E2E_OUT/maplibre-*.png, whose pixels must vary),
// and map.queryTerrainElevation at Everest, the Dead Sea and a mid-Atlantic point agrees with the
// raster's bilinear surface (etopo60.py, scipy: nothing of spherelet's) within the bound the
// server stated for the tiles that hold the point, plus the encoding's step.

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { copyFileSync, mkdirSync, mkdtempSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { CHROMIUM_ARGS, startServer, stopServer } from '../support/serve.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../../..');
const bin = path.resolve(repo, process.env.SPHERELET ?? 'build/ci/cli/spherelet');
const out = path.resolve(repo, process.env.SPHERELET_E2E_OUT ?? 'build/e2e');
const maplibre = path.resolve(here, '../../node_modules/maplibre-gl/dist');
const ETOPO60 = 'NETCDF:"/usr/share/ferret-vis/data/etopo60.cdf":ROSE';
const TERRARIUM_STEP = 1 / 256;

const PAGE = `<!doctype html>
<html><head><meta charset="utf-8"><title>spherelet in MapLibre</title>
<link rel="stylesheet" href="maplibre-gl.css"><script src="maplibre-gl.js"></script>
<style>html, body, #map { margin: 0; width: 100%; height: 100%; }</style></head>
<body><div id="map"></div><script>
const tiles = location.origin + '/v1/tiles/terrarium.json';
window.map = new maplibregl.Map({
  container: 'map',
  style: {
    version: 8,
    sources: {
      terrain: { type: 'raster-dem', url: tiles, encoding: 'terrarium', tileSize: 256 },
      shade: { type: 'raster-dem', url: tiles, encoding: 'terrarium', tileSize: 256 },
    },
    layers: [
      { id: 'ground', type: 'background', paint: { 'background-color': '#d8d0c0' } },
      { id: 'relief', type: 'hillshade', source: 'shade',
        paint: { 'hillshade-exaggeration': 1, 'hillshade-shadow-color': '#302010' } },
    ],
    terrain: { source: 'terrain', exaggeration: 1 },
  },
  center: [86.925, 27.988], zoom: 5, pitch: 50, bearing: 20,
  fadeDuration: 0,
  canvasContextAttributes: { preserveDrawingBuffer: true },
});
window.idle = () => new Promise((r) => window.map.once('idle', r));
</script></body></html>`;

let work;
let server;
let base;
let browser;
let page;
const tileBounds = []; // {z, x, y, bound} of every tile the page fetched
const consoleLines = [];

before(async () => {
  assert.ok(existsSync(bin), `no spherelet binary at ${bin} (set SPHERELET)`);
  assert.ok(existsSync(path.join(maplibre, 'maplibre-gl.js')), 'no maplibre-gl: npm ci in web-client');
  mkdirSync(out, { recursive: true });
  work = mkdtempSync(path.join(tmpdir(), 'spherelet-maplibre-'));
  const web = path.join(work, 'web');
  mkdirSync(web);
  writeFileSync(path.join(web, 'index.html'), PAGE);
  for (const f of ['maplibre-gl.js', 'maplibre-gl.css']) copyFileSync(path.join(maplibre, f), path.join(web, f));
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
    // TileJSON points under the forest's versioned base (/v1/forests/earth@VERSION/tiles/...).
    const m = /\/v1\/forests\/earth@[0-9a-f]+\/tiles\/terrarium\/(\d+)\/(\d+)\/(\d+)\.png/.exec(r.url());
    if (m && r.status() === 200) {
      tileBounds.push({ z: +m[1], x: +m[2], y: +m[3], bound: Number(r.headers()['x-spherelet-bound']) });
    }
  });
});

after(async () => {
  writeFileSync(path.join(out, 'maplibre-console.log'), `${consoleLines.join('\n')}\n`);
  if (browser) await browser.close();
  await stopServer(server);
  if (work) rmSync(work, { recursive: true, force: true });
});

// The XYZ tile of zoom z holding (lat, lon), by the Web Mercator formulas written here.
function tileOf(z, lat, lon) {
  const n = 2 ** z;
  const phi = (lat * Math.PI) / 180;
  const y = ((1 - Math.log(Math.tan(phi) + 1 / Math.cos(phi)) / Math.PI) / 2) * n;
  return { x: Math.floor(((lon + 180) / 360) * n), y: Math.floor(y) };
}

async function settle() {
  await page.evaluate(() => (window.map.loaded() && window.map.areTilesLoaded() ? null : window.idle()));
}

test('MapLibre renders spherelet terrain, and its elevations are within the tiles\' bounds', { timeout: 240_000 }, async () => {
  await page.goto(`${base}/`);
  await page.waitForFunction(() => window.map && window.map.loaded(), null, { timeout: 60_000 });
  await settle();
  const shot = await page.screenshot({ path: path.join(out, 'maplibre-everest.png') });
  // Relief is drawn: the hillshaded canvas is not one colour (a blank map would be).
  const spread = await page.evaluate(() => {
    const gl = window.map.painter.context.gl;
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const seen = new Set();
    for (let i = 0; i < px.length; i += 4 * 97) seen.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
    return seen.size;
  });
  assert.ok(shot.length > 10_000, 'a screenshot');
  const places = [
    { name: 'Everest', lat: 27.988, lon: 86.925, zoom: 9 },
    { name: 'Dead Sea', lat: 31.5, lon: 35.5, zoom: 9 },
    { name: 'mid-Atlantic', lat: 0.0, lon: -30.0, zoom: 7 },
  ];
  const truth = JSON.parse(
    execFileSync('/usr/bin/python3', [path.join(here, 'etopo60.py')], {
      input: JSON.stringify(places.map((p) => [p.lat, p.lon])),
    }).toString(),
  );
  const figures = { colours: spread, places: [] };
  for (const [i, p] of places.entries()) {
    await page.evaluate(({ lon, lat, zoom }) => window.map.jumpTo({ center: [lon, lat], zoom, pitch: 0 }), p);
    await settle();
    const got = await page.evaluate(({ lon, lat }) => window.map.queryTerrainElevation([lon, lat]), p);
    assert.ok(got !== null, `${p.name}: no terrain under the point`);
    // The finest tile fetched that holds the point (MapLibre draws a settled view with the finest
    // it loaded; were it a coarser one, whose bound is larger, this check would fail, not pass).
    const holding = tileBounds.filter((t) => {
      const c = tileOf(t.z, p.lat, p.lon);
      return c.x === t.x && c.y === t.y && t.z <= p.zoom + 2;
    });
    assert.ok(holding.length > 0, `${p.name}: no tile holding the point was fetched`);
    const finest = Math.max(...holding.map((t) => t.z));
    const bound = Math.max(...holding.filter((t) => t.z === finest).map((t) => t.bound)) + TERRARIUM_STEP;
    figures.places.push({ ...p, maplibre: got, source: truth[i], bound, tile: holding.find((t) => t.z === finest) });
    assert.ok(
      Math.abs(got - truth[i]) <= bound,
      `${p.name}: MapLibre ${got.toFixed(1)} m, source ${truth[i].toFixed(1)} m, bound ${bound.toFixed(1)} m`,
    );
  }
  writeFileSync(path.join(out, 'maplibre-figures.json'), `${JSON.stringify(figures, null, 2)}\n`);
  assert.ok(spread > 20, `the rendered map has only ${spread} colours: no relief drawn`);
  assert.ok(!consoleLines.some((l) => l.startsWith('pageerror')), consoleLines.join('\n'));
});
