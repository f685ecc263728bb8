// The WebAssembly synthesis core against the native build of the same C++ and against the
// server's full-resolution representation, on a region stream from the real `spherelet serve`
// over a forest built from etopo60 (issue 5: "Node: the WASM synthesis gives the native core's
// values for the same patches"). Run by ctest (tests/CMakeLists.txt sets the paths):
//   SPHERELET=... SPHERELET_CLIENT=... SPHERELET_CLIENT_WASM=... node --test web-client/tests/synthesis/

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

import { loadCore } from '../../src/synthesis/core.js';
import { decodePatch, decodePatchStream, PatchStreamDecoder } from '../../src/synthesis/patch-stream.js';
import { triangleName } from '../../src/synthesis/triangle-name.js';
import { buildForest, env, getBytes, getJson, nativeClient, serve, tempDir } from './server.mjs';

// The Himalaya and Tibet: land, steep, at a bound that needs the finer bands.
const BOX = { west: 75, south: 25, east: 100, north: 40 };
const MAX_ERROR = 40;

let dir;
let server;
let info;
let region;
let wasm;

before(async () => {
  dir = tempDir();
  const forest = await buildForest(dir.path);
  server = await serve(forest);
  info = await getJson(`${server.url}/v1/info`);
  const bbox = [BOX.west, BOX.south, BOX.east, BOX.north].join(',');
  region = await getBytes(`${server.url}/v1/region?bbox=${bbox}&max_error=${MAX_ERROR}`);
  wasm = readFileSync(env('SPHERELET_CLIENT_WASM'));
});

after(async () => {
  if (server) await server.stop();
  if (dir) dir.remove();
});

async function loaded() {
  const core = await loadCore(wasm);
  core.reset(info);
  for (const p of decodePatchStream(region)) core.applyPatch(p);
  return core;
}

// boot.js compiles the module while it streams in and hands the worker a WebAssembly.Module.
test('a core made from a compiled module synthesises what one made from the bytes does', async () => {
  const fromBytes = await loaded();
  const fromModule = await loadCore(new WebAssembly.Module(wasm));
  fromModule.reset(info);
  for (const p of decodePatchStream(region)) fromModule.applyPatch(p);
  const a = fromBytes.synthesise({ values: true });
  const b = fromModule.synthesise({ values: true });
  assert.ok(b.vertexCount > 1000, `only ${b.vertexCount} vertices`);
  assert.deepEqual(b.values, a.values);
  assert.deepEqual(b.indices, a.indices);
});

test('the WASM synthesis equals the native core at every vertex', async () => {
  const core = await loaded();
  const mesh = core.synthesise({ values: true });
  const native = await nativeClient(dir.path, info, region);
  assert.ok(mesh.vertexCount > 1000, `only ${mesh.vertexCount} vertices`);
  assert.equal(mesh.vertexCount, native.summary.vertices);
  assert.equal(mesh.deepestLevel, info.level);
  assert.deepEqual(mesh.positions, native.positions);
  assert.deepEqual(mesh.indices, native.indices);
  let worst = 0;
  for (let v = 0; v < mesh.vertexCount; v++) {
    worst = Math.max(worst, Math.abs(mesh.values[v] - native.values[v]));
  }
  assert.ok(worst <= 1e-6, `WASM and native differ by ${worst} m`);
  for (let v = 0; v < mesh.vertexCount; v++) {
    assert.ok(Math.abs(mesh.heights[v] - mesh.values[v]) <= 1e-3 * (1 + Math.abs(mesh.values[v])));
  }
  const stats = core.stats();
  assert.equal(stats.patches, native.summary.patches);
  assert.equal(stats.coefficients, native.summary.coefficients);
  assert.equal(stats.vertices, mesh.vertexCount);
  assert.equal(stats.triangles, mesh.triangleCount);
  assert.ok(stats.bytesHeld > 0);
});

test('the mesh has no cracks: every edge is shared by two triangles, opposite ways', async () => {
  const core = await loaded();
  const { indices, vertexCount } = core.synthesise();
  const directed = new Map();
  const key = (a, b) => a * vertexCount + b;
  for (let i = 0; i < indices.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      const e = key(indices[i + k], indices[i + ((k + 1) % 3)]);
      directed.set(e, (directed.get(e) ?? 0) + 1);
    }
  }
  for (const [e, count] of directed) {
    assert.equal(count, 1, 'a directed edge used twice');
    const a = Math.floor(e / vertexCount);
    const b = e % vertexCount;
    assert.ok(directed.has(key(b, a)), `edge ${a}-${b} has one triangle (a crack)`);
  }
  // The drawn leaves are the held bands (client_core.h): vertices the restriction alone made are
  // synthesised but not drawn, so some may go unused; the base shape's never do.
  const used = new Uint8Array(vertexCount);
  for (const v of indices) used[v] = 1;
  for (let v = 0; v < 12; v++) assert.equal(used[v], 1, `base vertex ${v} not drawn`);
});

// The largest |client - full resolution| over a sample of the vertices inside BOX, for a client
// holding `stream` (the promise of docs/design.md, "The error bound": <= E at every vertex in
// the box).
async function promiseWorst(url, forestInfo, stream) {
  const core = await loadCore(wasm);
  core.reset(forestInfo);
  for (const p of decodePatchStream(stream)) core.applyPatch(p);
  const mesh = core.synthesise({ values: true });
  const degrees = (r) => (r * 180) / Math.PI;
  const inside = [];
  for (let v = 0; v < mesh.vertexCount; v++) {
    const [x, y, z] = mesh.positions64.subarray(3 * v, 3 * v + 3);
    const lat = degrees(Math.atan2(z, Math.hypot(x, y)));
    const lon = degrees(Math.atan2(y, x));
    if (lat > BOX.south && lat < BOX.north && lon > BOX.west && lon < BOX.east) {
      inside.push({ v, lat, lon });
    }
  }
  assert.ok(inside.length > 200, `only ${inside.length} vertices in the box`);
  // The server's full-resolution value (max_error=0) at the vertex's own position.
  const stride = Math.max(1, Math.floor(inside.length / 250));
  let worst = 0;
  let checked = 0;
  for (let i = 0; i < inside.length; i += stride) {
    const { v, lat, lon } = inside[i];
    const truth = await getJson(`${url}/v1/elevation?lat=${lat}&lon=${lon}&max_error=0`);
    worst = Math.max(worst, Math.abs(mesh.values[v] - truth.value));
    checked += 1;
  }
  assert.ok(checked > 100);
  return worst;
}

test('what the client synthesised keeps the error promise inside the box', async () => {
  const worst = await promiseWorst(server.url, info, region);
  assert.ok(worst <= MAX_ERROR + 1e-6, `the client is ${worst} m off (promise: ${MAX_ERROR} m)`);
  // Not vacuous: the client does not hold everything, so it is not exact everywhere.
  assert.ok(worst > 0, 'the client synthesis equals the full resolution at every sample');
});

test('a lifted forest keeps the promise with the lifting rule its file records', async () => {
  // The default earth basis: its weights rest on integrals (section 3.5); the forest records the
  // refined local rule, which the client computes from triangle ids exactly as the server's dense
  // transform.
  const forest = await buildForest(dir.path, { basis: 'lifted-butterfly' });
  const lifted = await serve(forest);
  try {
    const liftedInfo = await getJson(`${lifted.url}/v1/info`);
    assert.equal(liftedInfo.lifting_integrals, 'local-refined');
    const bbox = [BOX.west, BOX.south, BOX.east, BOX.north].join(',');
    const stream = await getBytes(`${lifted.url}/v1/region?bbox=${bbox}&max_error=${MAX_ERROR}`);
    const worst = await promiseWorst(lifted.url, liftedInfo, stream);
    assert.ok(worst <= MAX_ERROR + 1e-6, `the client is ${worst} m off (promise: ${MAX_ERROR} m)`);
    assert.ok(worst > 0, 'the client synthesis equals the full resolution at every sample');
    // Holding the whole max_error=0 stream, the client is the full resolution inside the box. (It
    // was 0.02 m off while the region's closure walked 5 rings: lifted Butterfly's wavelets reach
    // 7, core's closure_rings, patch_layout.h.)
    const exact = await getBytes(`${lifted.url}/v1/region?bbox=${bbox}&max_error=0`);
    const gap = await promiseWorst(lifted.url, liftedInfo, exact);
    assert.ok(gap <= 1e-6, `holding the max_error=0 stream, the client is ${gap} m off`);
  } finally {
    await lifted.stop();
  }
});

test('a truncated region stream is an error, not a partial result', () => {
  assert.throws(() => decodePatchStream(region.subarray(0, region.length - 3)), /truncated/);
  // Cut inside the first patch's length-delimited body.
  assert.throws(() => decodePatchStream(region.subarray(0, 5)), /truncated/);
});

test('the incremental decoder gives the same patches however the stream is cut', () => {
  const whole = decodePatchStream(region);
  assert.ok(whole.length > 10);
  for (const size of [1, 7, 100, 4096]) {
    const decoder = new PatchStreamDecoder();
    const got = [];
    for (let at = 0; at < region.length; at += size) {
      got.push(...decoder.push(region.subarray(at, Math.min(region.length, at + size))));
    }
    decoder.end();
    assert.deepEqual(got, whole);
  }
  const cut = new PatchStreamDecoder();
  cut.push(region.subarray(0, region.length - 1));
  assert.throws(() => cut.end(), /truncated/);
});

test('a patch with the wrong count or truncated coefficients is refused, changing nothing', async () => {
  const core = await loaded();
  const before = core.synthesise({ values: true });
  const statsBefore = core.stats();
  const patches = decodePatchStream(region);
  const p = patches.find((q) => q.coefficients.length > 4 && q.firstLevel > 1);
  assert.ok(p);
  assert.throws(() => core.applyPatch({ ...p, coefficientCount: p.coefficientCount + 1 }),
    /coefficients/);
  assert.throws(() => core.applyPatch({ ...p, coefficients: p.coefficients.subarray(0, 2) }),
    /truncated|varint|decode|coefficients/i);
  assert.throws(() => core.applyPatch({ ...p, lastLevel: p.lastLevel + 1 }), /levels/);
  assert.throws(() => core.applyPatch({ ...p, id: 'x7-01' }), /not a triangle name/);
  assert.throws(() => core.applyPatch({ ...p, id: 0n }), /triangle/);
  assert.throws(() => core.applyPatch({ ...p, id: p.id + (1n << 64n) }), /64-bit/);
  assert.throws(() => core.applyPatch({ ...p, id: -p.id }), /64-bit/);
  assert.deepEqual(core.stats(), statsBefore);
  const after = core.synthesise({ values: true });
  assert.deepEqual(after.values, before.values);
  // Still alive.
  assert.ok(Number.isFinite(core.elevation(30, 85)));
});

test('one /v1/patch body decodes to the same patch as in the stream', async () => {
  const patches = decodePatchStream(region);
  const p = patches[patches.length - 1];
  const single = decodePatch(await getBytes(`${server.url}/v1/patch/${p.name}`));
  assert.equal(single.id, p.id);
  assert.equal(triangleName(single.id), p.name);
  assert.deepEqual(single.coefficients, p.coefficients);
  assert.equal(single.coefficientCount, p.coefficientCount);
  assert.equal(single.quantum, info.quantum);
  assert.equal(single.bound, p.bound);
});

// Written here, byte by byte from the proto3 encoding guide: the id (field 1, fixed64), then the
// bound as code 158 (field 12, varint: tag 0x60, 158 = 0x9e 0x01), or as an old server's double
// (field 7, fixed64: tag 0x39).
test('a patch bound decodes from its code, never below it, and from an old server\'s double', () => {
  const id = [0x09, 1, 0, 0, 0, 0, 0, 0, 0x38];
  const coded = decodePatch(Uint8Array.from([...id, 0x60, 0x9e, 0x01]));
  assert.equal(coded.bound, 2 ** (30 / 8));
  assert.ok(coded.bound >= 12.5 && 2 ** (29 / 8) < 12.5);
  assert.equal(decodePatch(Uint8Array.from([...id, 0x60, 0x00])).bound, 0);
  assert.equal(decodePatch(Uint8Array.from([...id, 0x60, 0xff, 0x01])).bound, Infinity);
  const double = new Uint8Array(8);
  new DataView(double.buffer).setFloat64(0, 12.5, true);
  assert.equal(decodePatch(Uint8Array.from([...id, 0x39, ...double])).bound, 12.5);
  assert.throws(() => decodePatch(Uint8Array.from([...id, 0x61, 0, 0, 0, 0, 0, 0, 0, 0])),
    /field 12 has wire type 1/);
});

test('removing a patch drops its detail; applying it again restores the synthesis', async () => {
  const core = await loaded();
  const full = core.synthesise({ values: true });
  const patches = decodePatchStream(region);
  // The level-1 patch with the most finer patches inside it (one at the closure's edge may hold
  // none, and the restriction of its neighbours keeps its triangle subdivided).
  const within = (c) => patches.filter((p) => triangleName(p.id).startsWith(c.name));
  const coarse = patches.filter((p) => p.firstLevel === 2)
    .reduce((best, p) => (!best || within(p).length > within(best).length ? p : best), undefined);
  assert.ok(coarse, 'a patch of level 1');
  const inside = within(coarse);
  assert.ok(inside.length > 1, 'the patch holds finer ones');
  assert.equal(core.removePatch(coarse.name), inside.length);
  const fewer = core.synthesise();
  assert.ok(fewer.vertexCount < full.vertexCount);
  for (const p of inside) core.applyPatch(p);
  const again = core.synthesise({ values: true });
  assert.equal(again.vertexCount, full.vertexCount);
  assert.equal(core.stats().patches, patches.length);
  assert.equal(core.elevation(-100, 0), NaN);
});

test('reset refuses info it cannot synthesise, with a reason', async () => {
  const core = await loadCore(wasm);
  assert.throws(() => core.reset({ ...info, basis: 'bio-haar' }), /vertex bases/);
  assert.throws(() => core.reset({ ...info, shape: 'cube' }), /unknown shape/);
  assert.throws(() => core.reset({ ...info, root_lambda: [1, 2] }), /root_lambda/);
  assert.throws(() => core.reset({ ...info, lifting_integrals: 'deepest' }), /unknown lifting rule/);
  assert.throws(() => core.applyPatch(decodePatchStream(region)[0]), /reset/);
  core.reset(info);
  assert.deepEqual(core.stats(), { coefficients: 0, patches: 0, vertices: 12, triangles: 0,
    bytesHeld: core.stats().bytesHeld });
});

// Below the base level (format version 4): a forest refined to 30 m, streamed with deep=1. The
// WebAssembly core draws the deep patches as the native one does, below the base level, with no
// crack where deep leaves meet coarser ones.
test('deep patches: the WASM core draws below the base level as the native core does', async () => {
  const deepDir = tempDir();
  const forest = await buildForest(deepDir.path, { level: 5, tolerance: 30, maxLevel: 12,
    deepBand: 2 });
  const deepServer = await serve(forest);
  try {
    const deepInfo = await getJson(`${deepServer.url}/v1/info`);
    assert.equal(deepInfo.deep_band, 2);
    assert.ok(Number(deepInfo.deep_patches) > 0);
    const bbox = [BOX.west, BOX.south, BOX.east, BOX.north].join(',');
    const url = `${deepServer.url}/v1/region?bbox=${bbox}&max_error=30&deep=1`;
    const stream = await getBytes(url);
    const patches = decodePatchStream(stream);
    const deep = patches.filter((p) => p.mask.length > 0);
    assert.ok(deep.length > 10, `only ${deep.length} deep patches`);
    const core = await loadCore(wasm);
    core.reset(deepInfo);
    for (const p of patches) core.applyPatch(p);
    const mesh = core.synthesise({ values: true });
    assert.ok(mesh.deepestLevel > deepInfo.level, `deepest ${mesh.deepestLevel}`);
    const native = await nativeClient(deepDir.path, deepInfo, stream);
    assert.equal(mesh.vertexCount, native.summary.vertices);
    assert.deepEqual(mesh.indices, native.indices);
    assert.deepEqual(mesh.positions, native.positions);
    let worst = 0;
    for (let v = 0; v < mesh.vertexCount; v++) {
      worst = Math.max(worst, Math.abs(mesh.values[v] - native.values[v]));
    }
    assert.ok(worst <= 1e-6, `WASM and native differ by ${worst} m`);
    // Crack-free: every directed edge once, and its reverse present.
    const n = mesh.vertexCount;
    const directed = new Set();
    for (let i = 0; i < mesh.indices.length; i += 3) {
      for (let k = 0; k < 3; k++) {
        const e = mesh.indices[i + k] * n + mesh.indices[i + ((k + 1) % 3)];
        assert.ok(!directed.has(e), 'a directed edge used twice');
        directed.add(e);
      }
    }
    for (const e of directed) {
      const a = Math.floor(e / n);
      const b = e % n;
      assert.ok(directed.has(b * n + a), `edge ${a}-${b} has one triangle (a crack)`);
    }
  } finally {
    await deepServer.stop();
    deepDir.remove();
  }
});
