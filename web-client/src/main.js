// The page: a three.js globe drawn from the meshes the worker posts, the controls, the panel.
// The view is kept in the URL's hash (#lat=..&lon=..&alt=..&tol=..&exag=..[&shade=0][&forest=NAME])
// so it can be shared.

import * as THREE from 'three';
import { GlobeControls, footprintView, readHashText } from './controls.js';
import {
  bodyRadius,
  deepestVisibleLevel,
  setBodyRadius,
  toUnitVector,
  visibleRegion,
} from './geo.js';
import { viewMaxError } from './forest.js';
import { Panel } from './panel.js';
import { globeMaterial } from './material.js';
import './style.css';

// The same object as boot.js's, so that its later marks show too.
const marks = Object.assign(window.sphereletMarks, { mainStart: performance.now() });
const canvas = document.getElementById('globe');
let firstFrame = window.sphereletFirstFrame; // boot.js's, until three has drawn a globe
// Multisampling only with a GPU: in software WebGL it cost about a quarter of the time to the
// first globe (docs/benchmarks.md). boot.js's first-frame context told which.
const antialias = !window.sphereletSoftwareGL;
marks.antialias = antialias;
const renderer = new THREE.WebGLRenderer({ canvas, antialias, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x05070d);
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 20);
camera.up.set(0, 0, 1); // the core's frame: z towards the north pole
const material = globeMaterial();
const geometry = new THREE.BufferGeometry();
const globe = new THREE.Mesh(geometry, material);
globe.frustumCulled = false;
scene.add(globe);
marks.renderer = performance.now();
const panel = new Panel(document.getElementById('panel'));
// Started by boot.js before three.js was even parsed, so the core and the first stream load
// while the renderer starts.
const worker = window.sphereletWorker;
// The forest the page was started on (#forest=NAME; boot.js asked for its /v1/info).
const shownForest = readHashText(location.hash).forest;
// Whether the page was opened on a view (the hash is rewritten with the view from then on).
const openedOnAView = readHashText(location.hash).lat !== undefined;
const settings = { tolerance: 2, exaggeration: 10, shading: true, forest: shownForest };
const app = { firstGlobeMs: null, meshes: 0, stats: {}, info: null, errors: [], picks: [], viewSeq: 0 };
app.marks = marks;
let drawn = null; // the mesh on screen: positions and per-vertex levels
window.spherelet = app; // read by the end-to-end test and handy in the console

const controls = new GlobeControls(canvas, {
  onChange: () => {
    if (app.meshes > 0) dropFirstFrame(); // it shows the view it started with
    placeCamera();
    scheduleView();
    writeHash();
  },
  onClick: (x, y) => pick(x, y),
});
controls.fovY = (camera.fov * Math.PI) / 180;

// The altitude is counted from the drawn (exaggerated) relief under the camera, so that zooming
// onto the Himalaya stops above the mountains, not inside them. The worker reads the height.
const ground = { lat: 0, lon: 0, elevation: 0, asked: null };
const lift = () => (ground.elevation * settings.exaggeration) / bodyRadius;

function askGround() {
  const { lat, lon } = controls.view;
  if (ground.asked && ground.asked.lat === lat && ground.asked.lon === lon) return;
  ground.asked = { lat, lon };
  worker.postMessage({ type: 'ground', lat, lon });
}

function placeCamera() {
  const { lat, lon, altitude } = controls.view;
  const p = toUnitVector(lat, lon).map((c) => c * (1 + lift() + altitude));
  camera.position.set(p[0], p[1], p[2]);
  camera.near = Math.max(altitude * 0.1, 1e-6);
  camera.far = 1 + lift() + altitude + 1.2;
  camera.lookAt(0, 0, 0);
  camera.updateProjectionMatrix();
  camera.updateMatrixWorld();
  // The hillshade's light is in each point's own frame (shaders.js); the camera's side of the
  // globe sets only the limb's darkening.
  material.uniforms.eye.value.copy(camera.position);
  material.uniforms.shading.value = settings.shading ? 1 : 0;
  requestRender();
}

// What the view needs: the visible box and the max_error of its finest visible point.
let viewTimer = 0;
function scheduleView() {
  clearTimeout(viewTimer);
  viewTimer = setTimeout(() => {
    viewTimer = 0;
    sendView();
  }, 120);
}

function sendView() {
  if (!app.info) return;
  camera.updateMatrixWorld();
  const eye = camera.position.toArray();
  const v = new THREE.Vector3();
  const rayDir = (x, y) => v.set(x, y, 0.5).unproject(camera).sub(camera.position).normalize().toArray();
  const project = (p) => {
    v.set(p[0], p[1], p[2]).project(camera);
    return [v.x, v.y];
  };
  const region = visibleRegion(eye, rayDir, project);
  if (!region) return;
  askGround();
  // Pixels x tolerance / exaggeration, never below the forest's tolerance T (forest.js): no
  // level is capped here, the server brings whatever levels (to max_level) that max_error needs.
  const { maxError, metresPerPixel } = viewMaxError(app.info, {
    // The nearest point of the sphere, but no nearer than the relief under the camera.
    nearest: Math.max(controls.view.altitude, region.nearest - Math.max(lift(), 0)),
    fovY: controls.fovY,
    heightPx: canvas.clientHeight,
    tolerancePx: settings.tolerance,
    exaggeration: settings.exaggeration,
  });
  app.view = { box: region.box, maxError, metresPerPixel, ...controls.view };
  panel.setView(app.view);
  showDeepestLevel();
  app.viewSeq += 1;
  worker.postMessage({ type: 'view', box: region.box, maxError, seq: app.viewSeq });
}

function pick(x, y) {
  const ndc = new THREE.Vector2((x / canvas.clientWidth) * 2 - 1, 1 - (y / canvas.clientHeight) * 2);
  const ray = new THREE.Raycaster();
  ray.setFromCamera(ndc, camera);
  const id = app.picks.length;
  app.picks.push({ id, x, y, pending: true });
  worker.postMessage({
    type: 'pick',
    id,
    eye: ray.ray.origin.toArray(),
    dir: ray.ray.direction.toArray(),
  });
}

function onMessage(m) {
  if (m.type === 'info') {
    marks.info = performance.now();
    // When the worker had the core and /v1/info, on this page's clock.
    marks.workerReady = m.readyAt - performance.timeOrigin;
    app.info = m.info;
    setBodyRadius(m.info);
    // A regional forest opens over its footprint, unless the hash says where to look.
    if (m.info.footprint && !openedOnAView) {
      controls.setView(footprintView(m.info.footprint));
    }
    panel.setInfo(m.info);
    offerForests();
    sendView();
  } else if (m.type === 'mesh') {
    showMesh(m);
  } else if (m.type === 'stats') {
    app.stats = m.stats;
    panel.setStats(m.stats);
  } else if (m.type === 'ground') {
    if (ground.asked && m.lat === ground.asked.lat && m.lon === ground.asked.lon) {
      const moved = Math.abs(m.elevation - ground.elevation) > 1;
      ground.elevation = m.elevation;
      if (moved) {
        placeCamera();
        scheduleView();
      }
    }
  } else if (m.type === 'pick') {
    Object.assign(app.picks[m.id], m, { pending: false });
    panel.setPick(m);
  } else if (m.type === 'forest-replaced') {
    // The server reloaded the forest: start again on its new version, in the same view; but not
    // twice within RELOAD_GUARD_MS (servers behind one address holding different versions would
    // make it a loop): then the panel says why.
    if (reloadAllowed()) location.reload();
    else panel.setError(`${m.message} (reload the page once the servers agree)`);
  } else if (m.type === 'error') {
    app.errors.push(m.message);
    panel.setError(m.message);
  }
}

const RELOAD_GUARD_MS = 30_000;
function reloadAllowed() {
  try {
    const last = Number(sessionStorage.getItem('spherelet-reloaded-at') ?? 0);
    if (Date.now() - last < RELOAD_GUARD_MS) return false;
    sessionStorage.setItem('spherelet-reloaded-at', String(Date.now()));
  } catch {
    // No session storage (a sandboxed frame): reload, unguarded.
  }
  return true;
}

// The forest switch: the server's forests, the one shown chosen; another one reloads the page on
// it (#forest=NAME), since nothing held of one forest is any use for another.
function offerForests() {
  fetch(`${location.origin}/v1/forests`)
    .then((r) => (r.ok ? r.json() : null))
    .then((list) => {
      if (!list || !Array.isArray(list.forests)) return;
      app.forests = list;
      panel.setForests(list, app.info.name ?? list.default, (name) => {
        settings.forest = name === list.default ? undefined : name;
        writeHash();
        location.reload();
      });
    })
    .catch(() => {}); // a server before /v1/forests: no switch
}

// The deepest level in sight (not the whole mesh's, which holds detail the worker has not freed
// yet and parts behind the globe).
function showDeepestLevel() {
  if (!drawn) return;
  camera.updateMatrixWorld();
  const viewProjection = new THREE.Matrix4().multiplyMatrices(
    camera.projectionMatrix,
    camera.matrixWorldInverse,
  );
  app.visibleDeepestLevel = deepestVisibleLevel(
    drawn.positions,
    drawn.levels,
    camera.position.toArray(),
    viewProjection.elements,
  );
  panel.setDeepestLevel(app.visibleDeepestLevel);
}

function showMesh(m) {
  marks.firstMesh ??= performance.now();
  if (m.stats.patchesHeld > 0) marks.firstPatchedMesh ??= performance.now();
  geometry.setAttribute('position', new THREE.BufferAttribute(m.positions, 3));
  geometry.setAttribute('normal', new THREE.BufferAttribute(m.normals, 3));
  geometry.setAttribute('height', new THREE.BufferAttribute(m.heights, 1));
  geometry.setIndex(new THREE.BufferAttribute(m.indices, 1));
  geometry.computeBoundingSphere();
  firstFrame?.show(m);
  drawn = { positions: m.positions, levels: m.levels };
  app.drawn = { positions: m.positions, indices: m.indices }; // for the end-to-end test
  app.meshes += 1;
  ground.asked = null; // the height under the camera may have sharpened
  askGround();
  app.stats = m.stats;
  panel.setStats(m.stats);
  showDeepestLevel();
  requestRender(() => {
    // From the navigation's start to the first globe drawn from patches (not the 20 root
    // triangles alone, which come before any).
    if (m.stats.patchesHeld === 0) return;
    marks.threeFirstGlobe ??= performance.now();
    firstGlobe(marks.threeFirstGlobe, 'three');
    dropFirstFrame();
  });
}

// From navigation to the first globe drawn from patches (not the 20 root triangles alone, which
// come before any), by boot.js's first frame or by three.
function firstGlobe(t, by) {
  if (app.firstGlobeMs !== null) return;
  app.firstGlobeMs = t;
  marks.firstGlobeBy = by;
  panel.setFirstGlobe(t);
}

// boot.js's first frame (first-frame.js) draws the worker's meshes until it has drawn a globe from
// patches; three does not draw until the frame after that, so that its program's compile at its
// first draw (100-600 ms in software WebGL) cannot hold up the frame that shows that globe. Its
// canvas goes once three has drawn a globe, or when the view moves (it shows the first view).
function holdThree(frameTime) {
  if (!firstFrame || app.errors.length > 0) return false;
  return firstFrame.globeFrame === undefined || frameTime <= firstFrame.globeFrame;
}

function dropFirstFrame() {
  if (!firstFrame) return;
  firstFrame.dispose();
  firstFrame = null;
  window.sphereletFirstFrame = null;
  marks.firstFrameDropped = performance.now();
}

let renderQueued = false;
const afterRender = [];
function requestRender(then) {
  if (then) afterRender.push(then);
  if (renderQueued) return;
  renderQueued = true;
  requestAnimationFrame((time) => {
    renderQueued = false;
    if (holdThree(time)) {
      requestRender(); // try again next frame
      return;
    }
    renderer.render(scene, camera);
    for (const f of afterRender.splice(0)) f();
  });
}

function resize() {
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  requestRender();
  scheduleView();
}
new ResizeObserver(resize).observe(canvas);

// Settings and the view from the hash; the panel's sliders write them back.
function readHash() {
  const { tolerance, exaggeration, shading, forest, ...view } = readHashText(location.hash);
  // Another forest in a hash typed or pasted: the page starts again on it.
  if (forest !== shownForest) {
    location.reload();
    return;
  }
  if (tolerance !== undefined) settings.tolerance = tolerance;
  if (exaggeration !== undefined && exaggeration !== settings.exaggeration) {
    settings.exaggeration = exaggeration;
    // The worker lifts the mesh by it (and the normals follow): a new hash's exaggeration too.
    worker.postMessage({ type: 'exaggeration', value: settings.exaggeration });
  }
  if (shading !== undefined) settings.shading = shading;
  panel.setSettings(settings);
  controls.setView(view);
}

let writing = false;
function writeHash() {
  if (writing) return;
  const { lat, lon, altitude } = controls.view;
  const hash = `#lat=${lat.toFixed(4)}&lon=${lon.toFixed(4)}&alt=${altitude.toPrecision(4)}` +
    `&tol=${settings.tolerance}&exag=${settings.exaggeration}${settings.shading ? '' : '&shade=0'}` +
    (settings.forest ? `&forest=${settings.forest}` : '');
  writing = true;
  history.replaceState(null, '', hash);
  writing = false;
}
window.addEventListener('hashchange', readHash);

panel.onSettings((s) => {
  const exaggerationChanged = s.exaggeration !== settings.exaggeration;
  const shadingChanged = s.shading !== settings.shading;
  Object.assign(settings, s);
  if (exaggerationChanged) {
    worker.postMessage({ type: 'exaggeration', value: settings.exaggeration });
  }
  if (exaggerationChanged || shadingChanged) placeCamera();
  writeHash();
  scheduleView();
});

app.setView = (view) => controls.setView(view);
// The view is settled: asked for, all of it held, drawn.
app.idle = () =>
  !viewTimer && !renderQueued && !firstFrame && app.viewSeq > 0 &&
  app.stats.viewSeq === app.viewSeq && app.stats.satisfied === true;
readHash();
worker.postMessage({ type: 'exaggeration', value: settings.exaggeration });
// Last, once everything above is defined (a message may draw at once).
if (marks.firstFrameGlobe !== undefined) firstGlobe(marks.firstFrameGlobe, 'first-frame');
else if (firstFrame) {
  firstFrame.onGlobe = (t) => {
    marks.firstFrameGlobe = t;
    firstGlobe(t, 'first-frame');
  };
}
for (const m of window.sphereletEarly.splice(0)) onMessage(m);
worker.onmessage = (event) => onMessage(event.data);
worker.onerror = (e) => {
  app.errors.push(e.message);
  panel.setError(e.message || 'the worker failed to start');
};
