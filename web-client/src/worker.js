// The Web Worker that holds the coefficients: it runs the core's own synthesis (WebAssembly,
// web-client/src/synthesis/), asks the server for what the view lacks, applies patches coarse to
// fine as the region stream arrives and posts meshes back, so that the page never waits on it.
//
// Messages in:  {type: 'init', origin}
//               {type: 'view', box: [w, s, e, n], maxError}
//               {type: 'exaggeration', value}
//               {type: 'pick', id, eye: [x, y, z], dir: [x, y, z]}  {type: 'ground', lat, lon}
// Messages out: {type: 'info', info}  {type: 'mesh', ...buffers, stats}  {type: 'stats', stats}
//               {type: 'pick', id, lat, lon, elevation}  {type: 'ground', lat, lon, elevation}
//               {type: 'error', message}

import { loadCore } from './synthesis/core.js';
import { PatchStreamDecoder } from './synthesis/patch-stream.js';
import { Holdings } from './holdings.js';
import { buildMesh } from './mesh.js';
import { holeLookup } from './holes.js';
import { bodyRadius, boxContains, growBox, raySphere, setBodyRadius, toLatLon } from './geo.js';
import { boundFor, coreLevel, forestBase, regionQuery } from './forest.js';

// The core's module (web-client/wasm/build-wasm.sh writes it there; vite bundles it hashed).
const wasmUrl = new URL('./synthesis/spherelet_client.wasm', import.meta.url);

const MESH_INTERVAL_MS = 150; // while a stream runs, at most one mesh per this
const WORLD = [-180, -90, 180, 90];

const state = {
  origin: '',
  core: null,
  info: null,
  hole: null, // holes.js's lookup of /v1/info's holes, or null
  holdings: new Holdings(),
  want: null, // {box, maxError}
  inflight: null, // {box, maxError, controller, record}
  exaggeration: 10,
  synth: null,
  bytesReceived: 0,
  patchesReceived: 0,
  patchesFreed: 0,
  requests: 0,
  lastMeshAt: 0,
  dirty: false,
  retryMs: 500,
  ids: new Map(), // String(id) -> the id as the decoder gave it
};

function post(message, transfer = []) {
  self.postMessage(message, transfer);
}

function fail(error) {
  post({ type: 'error', message: String(error && error.message ? error.message : error) });
}

self.onmessage = (event) => {
  const m = event.data;
  try {
    if (m.type === 'init') init(m).catch(fail);
    else if (m.type === 'view') {
      state.want = { box: m.box, maxError: m.maxError, seq: m.seq };
      schedule();
    } else if (m.type === 'exaggeration') {
      // main.js says it once at start: a mesh again only when it changes.
      if (m.value === state.exaggeration) return;
      state.exaggeration = m.value;
      postMesh(false);
    } else if (m.type === 'pick') pick(m);
    else if (m.type === 'ground') ground(m);
  } catch (e) {
    fail(e);
  }
};

// When the steps towards the first globe happened, on the page's clock (ms from navigation), for
// the e2e test's figures: the worker's start, the core and /v1/info ready, the first region
// request, its first bytes, and the first mesh from patches posted (with its synthesis and mesh
// times).
const marks = {};
const mark = (name) => {
  marks[name] ??= performance.timeOrigin + performance.now() - state.pageOrigin;
};

// boot.js hands over /v1/info and the compiled core when it could fetch them (it starts before
// this script has even loaded); what it could not, this fetches itself.
async function init({ origin, infoPath, pageOrigin, info: given, module, exaggeration }) {
  state.origin = origin;
  if (exaggeration !== undefined) state.exaggeration = exaggeration; // the page's, from its URL
  state.pageOrigin = pageOrigin ?? performance.timeOrigin;
  mark('workerStart');
  state.startedAt = { worker: performance.timeOrigin, marks, given: Boolean(given && module) };
  const [info, core] = await Promise.all([
    given ?? fetch(`${origin}${infoPath ?? '/v1/info'}`).then(jsonOrThrow),
    loadCore(module ?? wasmUrl),
  ]);
  state.info = info;
  state.hole = holeLookup(info.holes); // a regional forest's NODATA: drawn as nothing
  setBodyRadius(info); // the globe is drawn at the forest's body's radius
  // Every region from the forest's versioned routes: one version, whatever the server reloads.
  state.base = `${origin}${forestBase(info)}`;
  state.core = core;
  state.startedAt.ready = performance.now();
  mark('workerReady');
  // The core synthesises down to the level it is given: a forest refined below its base level
  // (max_level > level) needs the deeper one (forest.js, coreLevel).
  core.reset({ ...info, level: coreLevel(info) });
  post({ type: 'info', info, readyAt: performance.timeOrigin + performance.now() });
  // The world's coarse stream needs no view: ask for it first, so that the server works on it
  // while this synthesises the root triangles' mesh.
  if (!state.want) state.want = { box: WORLD, maxError: worldMaxError(info), seq: null };
  schedule();
  postMesh(true);
}

// Whether a 404 says the server now holds another version of the forest (the versioned base
// held is gone): the page then starts again on the new one (main.js), rather than mixing the two.
async function replaced(response) {
  const body = await response.clone().json().catch(() => null);
  if (!body || !body.error || body.error.code !== 'unknown_version') return false;
  post({ type: 'forest-replaced', message: body.error.message });
  return true;
}

async function jsonOrThrow(response) {
  const body = await response.json().catch(() => null);
  if (!response.ok) {
    const why = body && body.error ? body.error.message : response.statusText;
    throw new Error(`${response.url}: ${response.status} ${why}`);
  }
  return body;
}

// The bound that holds for what is held of the view's box: that of the complete stream with the
// least max_error whose box contains it (the basis of the next request), null before there is one.
function boundHeld() {
  const basis = state.want && state.holdings.basisFor(state.want.box);
  return basis ? boundFor(state.info, basis.maxError, basis.saidBound) : null;
}

function stats() {
  const core = state.core ? state.core.stats() : {};
  return {
    ...core,
    bytesReceived: state.bytesReceived,
    patchesReceived: state.patchesReceived,
    patchesHeld: state.holdings.patchCount,
    patchesFreed: state.patchesFreed,
    requests: state.requests,
    inFlight: state.inflight ? 1 : 0,
    maxError: state.want ? state.want.maxError : null,
    bound: boundHeld(),
    viewSeq: state.want ? state.want.seq : null,
    // Everything the last view asked for is held (and nothing is streaming).
    satisfied: Boolean(!state.inflight && state.want && satisfied(state.want)),
    deepestLevel: state.synth ? state.synth.deepestLevel : 0,
    exaggeration: state.exaggeration,
    timing: state.timing,
    startedAt: state.startedAt,
  };
}

// Synthesises what is held (when it changed) and posts the mesh, its buffers transferred.
function postMesh(resynthesise) {
  if (!state.core) return;
  const t0 = performance.now();
  if (resynthesise || !state.synth) state.synth = state.core.synthesise();
  const t1 = performance.now();
  const mesh = buildMesh(state.synth, state.exaggeration, footprintBox(state.info), state.hole);
  state.timing = { synthesiseMs: t1 - t0, meshMs: performance.now() - t1 };
  if (state.holdings.patchCount > 0 && !marks.firstPatchedMeshPosted) {
    mark('firstPatchedMeshPosted');
    marks.firstPatchedSynthesiseMs = state.timing.synthesiseMs;
    marks.firstPatchedMeshMs = state.timing.meshMs;
  }
  state.lastMeshAt = performance.now();
  state.dirty = false;
  post({ type: 'mesh', ...mesh, stats: stats() }, [
    mesh.positions.buffer,
    mesh.normals.buffer,
    mesh.heights.buffer,
    mesh.indices.buffer,
    mesh.levels.buffer,
  ]);
}

// Whether what is held or coming already gives `want`.
function satisfied(want) {
  const basis = state.holdings.basisFor(want.box);
  return basis && basis.maxError <= want.maxError;
}

function covers(flight, want) {
  return boxContains(flight.box, want.box) && flight.maxError <= want.maxError;
}

// One region stream at a time: the newest view wins, a stream that no longer serves it stops.
function schedule() {
  if (!state.core || !state.want) return;
  const want = state.want;
  if (state.inflight) {
    if (covers(state.inflight, want)) {
      post({ type: 'stats', stats: stats() });
      return;
    }
    // The world's first stream is the basis of all later ones: it is never cut short.
    if (!state.inflight.record.pinned) state.inflight.controller.abort();
    post({ type: 'stats', stats: stats() });
    return; // its end calls schedule() again
  }
  const freed = state.holdings.release(growBox(want.box, 0.5, 2));
  if (freed.length) {
    for (const id of freed) removePatch(id);
    state.patchesFreed += freed.length;
    postMesh(true);
  }
  if (satisfied(want)) {
    post({ type: 'stats', stats: stats() });
    return;
  }
  // The first stream is the whole world, kept for good: every later box lies inside it, so
  // every later request can say have= and never brings the coarse patches again.
  const first = state.holdings.records.length === 0;
  const box = first ? WORLD : want.box;
  const maxError = first ? Math.max(want.maxError, worldMaxError(state.info)) : want.maxError;
  const done = fetchRegion(box, maxError, first);
  post({ type: 'stats', stats: stats() });
  done.then(
    () => {
      state.retryMs = 500;
      schedule();
    },
    (e) => {
      // Shown in the panel; tried again later, less and less often, never in a tight loop.
      fail(e);
      state.retryMs = Math.min(2 * state.retryMs, 30_000);
      setTimeout(schedule, state.retryMs);
    },
  );
}

// A regional forest's footprint as a box [west, south, east, north]; null for the whole sphere.
function footprintBox(info) {
  const f = info && info.footprint;
  return f ? [f.west, f.south, f.east, f.north] : null;
}

// The whole world's first stream is coarse (half the value range: a few hundred patches of the
// earth), so that the first globe comes at once; the view's own stream refines it right after.
function worldMaxError(info) {
  const range = Number(info.max_value) - Number(info.min_value);
  return Number.isFinite(range) && range > 0 ? 2 ** Math.round(Math.log2(range / 2)) : 0;
}

function removePatch(id) {
  try {
    state.core.removePatch(state.ids.get(id) ?? id);
    state.ids.delete(id);
  } catch {
    // Already gone with an ancestor ("frees that patch and the detail below it").
  }
}

async function fetchRegion(box, maxError, pinned) {
  const basis = state.holdings.basisFor(box);
  let url = `${state.base}/region?bbox=${box.join(',')}&max_error=${maxError}`;
  url += regionQuery(state.info);
  if (basis) url += `&have=${basis.maxError}`;
  const controller = new AbortController();
  const record = state.holdings.begin(box, maxError, { pinned });
  state.inflight = { box, maxError, controller, record };
  state.requests += 1;
  mark('firstRegionRequest');
  try {
    const response = await fetch(url, { signal: controller.signal });
    mark('firstRegionResponse');
    // The first mesh of a stream comes MESH_INTERVAL_MS after its response, not after the last
    // mesh of the one before: a small stream (the world's first) is then synthesised once, whole,
    // rather than once for its first chunk and again at its end.
    state.lastMeshAt = Math.max(state.lastMeshAt, performance.now());
    if (response.status === 404 && (await replaced(response))) return;
    if (!response.ok) await jsonOrThrow(response);
    // The contract's header for the bound an answer meets (docs/design.md, "HTTP API"), when the
    // server sends it; else the bound is max(max_error, T) (forest.js, boundFor).
    record.saidBound = response.headers.get('X-Spherelet-Bound');
    await consume(response.body.getReader(), record);
    state.holdings.complete(record);
  } catch (e) {
    if (e.name !== 'AbortError') throw e;
  } finally {
    state.inflight = null;
    if (state.dirty) postMesh(true);
  }
}

// Applies the patches of a stream as their bytes arrive, posting meshes along the way.
async function consume(reader, record) {
  const decoder = new PatchStreamDecoder();
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    mark('firstRegionBytes');
    state.bytesReceived += value.length;
    for (const patch of decoder.push(value)) apply(record, patch);
    // Synthesis takes time too: leave at least twice its last duration between meshes.
    const wait = Math.max(MESH_INTERVAL_MS, 2 * (state.timing?.synthesiseMs ?? 0));
    if (state.dirty && performance.now() - state.lastMeshAt > wait) postMesh(true);
  }
  decoder.end(); // throws if the stream stopped inside a patch
  mark('firstRegionEnd');
}

function apply(record, patch) {
  state.patchesReceived += 1;
  if (state.holdings.add(record, String(patch.id))) {
    state.core.applyPatch(patch);
    state.dirty = true;
  }
}

// The height under the camera, which its altitude is counted from.
function ground({ lat, lon }) {
  if (!state.core) return;
  const elevation = state.core.elevation(lat, lon);
  post({ type: 'ground', lat, lon, elevation: Number.isFinite(elevation) ? elevation : 0 });
}

// The point of the relief under a ray: intersect the sphere, read the height there, and again
// with the sphere through that height (the relief is drawn exaggerated), twice.
function pick({ id, eye, dir }) {
  if (!state.core) return;
  let radius = 1;
  let result = null;
  for (let i = 0; i < 3; ++i) {
    const p = raySphere(eye, dir, radius) ?? raySphere(eye, dir, 1);
    if (!p) break;
    const { lat, lon } = toLatLon(p);
    const elevation = state.core.elevation(lat, lon);
    result = { lat, lon, elevation };
    if (!Number.isFinite(elevation)) break;
    radius = 1 + (elevation * state.exaggeration) / bodyRadius;
  }
  post({ type: 'pick', id, maxError: state.want?.maxError, ...(result ?? { lat: NaN, lon: NaN, elevation: NaN }) });
}
