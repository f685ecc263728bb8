// The globe in Firefox (issue 5: "works in current Chromium and Firefox"). Playwright's Firefox
// needs its own patched build, which cannot be fetched here, so this drives Debian's firefox-esr
// directly over WebDriver BiDi (Firefox's own remote protocol): it opens the page, waits until
// the view is settled, fails on any error the page recorded, and saves a screenshot. Firefox
// has no WebGL headless here, so it runs in Xvfb (software GL). Not part of CI (it needs
// firefox-esr and xvfb, about 300 MB); run by hand against a running server:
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
const ok = state.idle && state.errors.length === 0 && state.stats.triangles > 0;
stop(ok ? 0 : 1, JSON.stringify({ ok, screenshot: out, ...state, stats: undefined, triangles: state.stats?.triangles }));
