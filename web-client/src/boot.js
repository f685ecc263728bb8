// The page's entry, kept small so that it runs at once. It starts the worker, fetches /v1/info
// (of the forest the URL names, #forest=NAME)
// and compiles the core's WebAssembly module while it streams in (both handed to the worker, which
// would otherwise start them only once its own script had loaded and run, 200-300 ms later on a
// loaded machine), draws the worker's first meshes itself (first-frame.js) and, once the first
// globe is on screen, loads the globe proper (main.js, three.js), which takes over. Messages that arrive before
// main.js is ready wait in sphereletEarly.
import { DEFAULT_VIEW, clampView, forestInfoPath, readHashText } from './controls.js';
import { FirstFrame, isSoftware } from './first-frame.js';

const marks = { boot: performance.now() };
window.sphereletMarks = marks;
const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
window.sphereletWorker = worker;
window.sphereletEarly = [];
worker.onerror = (event) =>
  window.sphereletEarly.push({ type: 'error', message: event.message || 'the worker failed' });

// Either may fail (an old browser, a server error): the worker then fetches them itself and
// reports what went wrong.
const hash = readHashText(location.hash);
const wasmUrl = new URL('./synthesis/spherelet_client.wasm', import.meta.url);
// The forest the URL names (#forest=NAME), or the server's default.
const infoPath = forestInfoPath(hash.forest);
const info = fetch(`${location.origin}${infoPath}`)
  .then((r) => (r.ok ? r.json() : undefined))
  .catch(() => undefined)
  .finally(() => (marks.infoFetched = performance.now()));
const module = (
  WebAssembly.compileStreaming
    ? WebAssembly.compileStreaming(fetch(wasmUrl))
    : Promise.resolve(undefined)
)
  .catch(() => undefined)
  .finally(() => (marks.moduleCompiled = performance.now()));
Promise.all([info, module]).then(([i, m]) =>
  worker.postMessage({
    type: 'init',
    origin: location.origin,
    infoPath,
    pageOrigin: performance.timeOrigin,
    info: i,
    module: m,
    exaggeration: hash.exaggeration,
  }),
);

// The first frame: a canvas over three's (which main.js makes), not taking the pointer.
const canvas = document.createElement('canvas');
canvas.id = 'first-frame';
canvas.style.cssText = 'position:fixed;inset:0;width:100%;height:100%;pointer-events:none';
document.getElementById('globe').after(canvas);
const first = FirstFrame.create(canvas);
window.sphereletFirstFrame = first;
// main.js asks for multisampling only with a GPU.
window.sphereletSoftwareGL = first ? isSoftware(first.gl) : false;
first?.warmUp();
marks.firstFrameReady = performance.now();

if (first) {
  first.view = clampView(hash, DEFAULT_VIEW);
  first.shading = hash.shading ?? true;
}
worker.onmessage = (event) => {
  window.sphereletEarly.push(event.data);
  if (event.data.type === 'mesh') first?.show(event.data);
  else if (event.data.type === 'error') loadMain(); // main.js's panel shows it
};

// main.js (three.js, 525 KB) is fetched, compiled and run only once the first globe is on screen:
// on this 2-core machine its parse and evaluation took the CPU that the worker and the first
// frame need (web-client/README.md, "Measured"). Without a first frame, or if no globe comes
// within LOAD_MAIN_AFTER_MS (a slow or failing server), it loads at once or then.
const LOAD_MAIN_AFTER_MS = 3000;
let mainLoading = false;
function loadMain() {
  if (mainLoading) return;
  mainLoading = true;
  marks.mainRequested = performance.now();
  import('./main.js');
}
if (first) {
  first.onGlobe = (t) => {
    marks.firstFrameGlobe = t;
    loadMain();
  };
  setTimeout(loadMain, LOAD_MAIN_AFTER_MS);
} else {
  loadMain();
}
