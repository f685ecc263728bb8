// Time to the first globe on screen for built pages side by side (e.g. dist/ of main and of a
// branch): each served by the real `spherelet serve` on an etopo60 forest (icosahedron level 8,
// as the e2e test), opened RUNS times in fresh contexts of Debian's headless Chromium (the e2e
// flags, swiftshader WebGL2), the pages taking turns so that the machine's load falls on all
// alike. Prints per page the times (ms from navigation, window.spherelet.firstGlobeMs), their
// median and the last run's marks (the page's and the worker's).
//
//   node web-client/bench/first-globe.mjs --spherelet build/ci/cli/spherelet [--runs 5] DIST...

import { execFileSync, spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { chromium } from 'playwright-core';

const { values, positionals: dists } = parseArgs({
  allowPositionals: true,
  options: { spherelet: { type: 'string' }, runs: { type: 'string', default: '5' } },
});
if (!values.spherelet || dists.length === 0) {
  throw new Error('usage: first-globe.mjs --spherelet BIN [--runs N] DIST...');
}
const work = mkdtempSync(path.join(tmpdir(), 'spherelet-first-globe-'));
const forest = path.join(work, 'etopo60.forest');
execFileSync(values.spherelet, ['build', '--input',
  'NETCDF:"/usr/share/ferret-vis/data/etopo60.cdf":ROSE', '--output', forest, '--level', '8'],
{ stdio: ['ignore', 'ignore', 'inherit'] });

function serve(dist) {
  const child = spawn(values.spherelet,
    ['serve', '--forest', forest, '--port', '0', '--web', path.resolve(dist), '--quiet'],
    { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let text = '';
    child.stdout.on('data', (d) => {
      text += d;
      const m = /serving .* at (http:\/\/127\.0\.0\.1:\d+)/.exec(text);
      if (m) resolve({ child, base: m[1] });
    });
    child.once('exit', (code) => reject(new Error(`spherelet serve exited with ${code}`)));
  });
}

const servers = [];
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  for (const d of dists) servers.push(await serve(d));
  const results = dists.map(() => []);
  for (let r = 0; r < Number(values.runs); ++r) {
    for (let i = 0; i < dists.length; ++i) {
      const context = await browser.newContext({ viewport: { width: 1024, height: 720 } });
      const page = await context.newPage();
      await page.goto(`${servers[i].base}/#lat=20&lon=60&alt=3.5&tol=8`);
      await page.waitForFunction(() => window.spherelet?.firstGlobeMs != null, null,
        { timeout: 60_000 }).catch(async (e) => {
        const state = await page.evaluate(() => JSON.stringify({ marks: window.spherelet?.marks,
          errors: window.spherelet?.errors, stats: window.spherelet?.stats })).catch(() => '');
        throw new Error(`${dists[i]}: no first globe (${state}): ${e.message}`);
      });
      results[i].push(await page.evaluate(() => ({
        ms: window.spherelet.firstGlobeMs,
        marks: window.spherelet.marks,
        worker: window.spherelet.stats?.startedAt?.marks ?? null,
      })));
      await context.close();
    }
  }
  const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
  console.log(JSON.stringify(dists.map((dist, i) => ({
    dist,
    firstGlobeMs: results[i].map((x) => Math.round(x.ms)),
    medianMs: Math.round(median(results[i].map((x) => x.ms))),
    lastMarks: results[i].at(-1).marks,
    lastWorkerMarks: results[i].at(-1).worker,
  })), null, 2));
} finally {
  await browser.close();
  for (const s of servers) s.child.kill('SIGTERM');
  rmSync(work, { recursive: true, force: true });
}
