// The page's entry: starts the worker at once (it loads the WebAssembly core, /v1/info and the
// first, coarse world stream), then loads the globe (three.js) beside it. Messages that arrive
// before the globe is ready wait in sphereletEarly.
window.sphereletMarks = { boot: performance.now() };
const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
window.sphereletWorker = worker;
window.sphereletEarly = [];
worker.onmessage = (event) => window.sphereletEarly.push(event.data);
worker.onerror = (event) =>
  window.sphereletEarly.push({ type: 'error', message: event.message || 'the worker failed' });
worker.postMessage({ type: 'init', origin: location.origin, pageOrigin: performance.timeOrigin });
import('./main.js');
