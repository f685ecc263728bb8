// The globe in Firefox (issue 5: "works in current Chromium and Firefox"). Playwright's Firefox
// needs its own patched build, which cannot be fetched here, so this drives Debian's firefox-esr
// directly over WebDriver BiDi (Firefox's own remote protocol): it opens the page, waits until
// the view is settled, fails on any error the page recorded, and saves a screenshot. Firefox
// has no WebGL headless here, so it runs in Xvfb (software GL). It passes when the view
// settles with no error and the canvas shows ocean and land colours. The e2e test
// (tests/e2e/globe.test.mjs) runs it against its server; by hand, against a running one:
//
//   apt-get install -y firefox-esr xvfb xauth
//   xvfb-run -a -s "-screen 0 1280x800x24" \
//     node --experimental-websocket web-client/tests/firefox/check.mjs \
//     'http://127.0.0.1:8080/#lat=20&lon=60&alt=2.2' build/e2e/firefox.png

import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

const [url, out = 'firefox.png'] = process.argv.slice(2);
if (!url) {
  console.error('usage: check.mjs URL [OUT.png]');
  process.exit(2);
}
const port = 9300 + Math.floor(Math.random() * 600);
const profile = mkdtempSync(path.join(tmpdir(), 'spherelet-firefox-'));
writeFileSync(path.join(profile, 'user.js'), 'user_pref("webgl.force-enabled", true);\n');
const firefox = spawn(
  'firefox-esr',
  ['--no-remote', '--profile', profile, '--remote-debugging-port', String(port), '--window-size', '1024,720', 'about:blank'],
  { stdio: ['ignore', 'ignore', 'pipe'] },
);
const stop = (code, message) => {
  if (message) console.log(message);
  firefox.kill();
  rmSync(profile, { recursive: true, force: true });
  process.exit(code);
};
setTimeout(() => stop(1, 'firefox check: no settled globe within 120 s'), 120_000);

await new Promise((resolve) => {
  firefox.stderr.on('data', (d) => String(d).includes('WebDriver BiDi listening') && resolve());
});
const ws = new WebSocket(`ws://127.0.0.1:${port}/session`);
await new Promise((resolve) => ws.addEventListener('open', resolve));
let next = 0;
const waiting = new Map();
ws.addEventListener('message', (e) => {
  const m = JSON.parse(e.data);
  if (m.id && waiting.has(m.id)) {
    waiting.get(m.id)(m);
    waiting.delete(m.id);
  }
});
const send = (method, params) =>
  new Promise((resolve) => {
    const id = ++next;
    waiting.set(id, resolve);
    ws.send(JSON.stringify({ id, method, params }));
  });

await send('session.new', { capabilities: {} });
const context = (await send('browsingContext.getTree', {})).result.contexts[0].context;
await send('browsingContext.navigate', { context, url, wait: 'complete' });
const probe = `JSON.stringify({ idle: window.spherelet?.idle?.() ?? false,
  firstGlobeMs: window.spherelet?.firstGlobeMs, stats: window.spherelet?.stats,
  started: Boolean(window.spherelet), errors: window.spherelet?.errors ?? [],
  webgl2: !!document.createElement('canvas').getContext('webgl2'), agent: navigator.userAgent })`;
let state;
for (;;) {
  const r = await send('script.evaluate', { expression: probe, target: { context }, awaitPromise: false });
  state = JSON.parse(r.result.result.value);
  if (state.idle || state.errors.length || !state.webgl2) break;
  await new Promise((resolve) => setTimeout(resolve, 500));
}
const shot = await send('browsingContext.captureScreenshot', { context });
writeFileSync(out, Buffer.from(shot.result.data, 'base64'));
// The globe rendered: the canvas's pixels (the WebGL buffer is preserved) hold ocean and land
// colours, by the e2e test's rule (clearly blue; clearly green or brown), not a blank canvas.
const share = `(() => {
  const src = document.getElementById('globe');
  const c = document.createElement('canvas');
  c.width = 128;
  c.height = 90;
  const g = c.getContext('2d');
  g.drawImage(src, 0, 0, c.width, c.height);
  const d = g.getImageData(0, 0, c.width, c.height).data;
  let ocean = 0, land = 0;
  for (let i = 0; i < d.length; i += 4) {
    const [r, gr, b] = [d[i], d[i + 1], d[i + 2]];
    if (b > r + 40 && b >= gr) ocean += 1;
    else if ((gr > b + 15 || r > b + 15) && r + gr + b > 80) land += 1;
  }
  return JSON.stringify({ ocean: ocean / (d.length / 4), land: land / (d.length / 4) });
})()`;
const pixels = state.webgl2
  ? JSON.parse((await send('script.evaluate', { expression: share, target: { context }, awaitPromise: false }))
    .result.result.value)
  : { ocean: 0, land: 0 };
const ok = state.idle && state.errors.length === 0 && state.stats.triangles > 0 &&
  pixels.ocean > 0.05 && pixels.land > 0.02;
stop(ok ? 0 : 1, JSON.stringify({ ok, screenshot: out, pixels, ...state, stats: undefined,
  triangles: state.stats?.triangles }));
