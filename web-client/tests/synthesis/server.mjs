// What the Node tests and the benchmark share: a forest built by the real `spherelet build` from
// Debian's etopo60, the real `spherelet serve` on an ephemeral loopback port, and the native
// client tool (web-client/wasm/client_tool.cpp) run on the same bytes as the WebAssembly core.
// Paths come from the environment (ctest sets them; see tests/CMakeLists.txt).

import { spawn, execFile } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { promisify } from 'node:util';

const run = promisify(execFile);

export const ETOPO60 = 'NETCDF:"/usr/share/ferret-vis/data/etopo60.cdf":ROSE';

export function env(name) {
  const v = process.env[name];
  if (!v) throw new Error(`${name} is not set (ctest sets it; see tests/CMakeLists.txt)`);
  return v;
}

export function tempDir() {
  const dir = mkdtempSync(join(tmpdir(), 'spherelet-wasm-'));
  return { path: dir, remove: () => rmSync(dir, { recursive: true, force: true }) };
}

// `spherelet build` into dir; returns the forest's path.
// With `tolerance`, refined below `level` to it (deep patches of `deepBand` levels, to maxLevel).
export async function buildForest(dir, { shape = 'icosahedron', basis = 'butterfly', level = 7,
  band = 2, quantum = 0.5, input = ETOPO60, tolerance = 0, maxLevel = 20, deepBand = 3 } = {}) {
  const out = join(dir, `${shape}-${basis}-${level}${tolerance ? `-t${tolerance}` : ''}.forest`);
  const deep = tolerance ? ['--tolerance', String(tolerance), '--max-level', String(maxLevel),
    '--deep-band', String(deepBand)] : [];
  await run(env('SPHERELET'), ['build', '--input', input, '--output', out, '--shape', shape,
    '--basis', basis, '--level', String(level), '--band', String(band),
    '--quantum', String(quantum), ...deep], { maxBuffer: 1 << 24 });
  return out;
}

// The real server on 127.0.0.1, port chosen by the kernel; resolves once it prints its URL.
export function serve(forest) {
  return new Promise((resolve, reject) => {
    const child = spawn(env('SPHERELET'),
      ['serve', '--forest', forest, '--port', '0', '--address', '127.0.0.1', '--quiet'],
      { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    // A level-10 lifted forest takes a while to load on a loaded machine (the benchmarks).
    const limit = Number(process.env.SPHERELET_SERVE_TIMEOUT_MS ?? 60000);
    const timer = setTimeout(() => {
      child.kill('SIGKILL');
      reject(new Error(`spherelet serve did not start in ${limit / 1000} s: ${err}`));
    }, limit);
    child.stdout.on('data', (d) => {
      out += d;
      const m = /serving .* at (http:\/\/127\.0\.0\.1:\d+)/.exec(out);
      if (m) {
        clearTimeout(timer);
        resolve({
          url: m[1],
          stop: () => new Promise((done) => {
            child.once('exit', done);
            child.kill('SIGTERM');
          }),
        });
      }
    });
    child.stderr.on('data', (d) => { err += d; });
    child.once('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`spherelet serve exited ${code}: ${err}`));
    });
  });
}

export async function getBytes(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status} ${await r.text()}`);
  return new Uint8Array(await r.arrayBuffer());
}

export async function getJson(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status} ${await r.text()}`);
  return r.json();
}

// The native tool on the same info and region bytes: its JSON line and its mesh.
export async function nativeClient(dir, info, region, extra = []) {
  const infoPath = join(dir, 'info.json');
  const regionPath = join(dir, 'region.bin');
  const meshPath = join(dir, 'mesh.bin');
  writeFileSync(infoPath, JSON.stringify(info));
  writeFileSync(regionPath, region);
  const { stdout } = await run(env('SPHERELET_CLIENT'),
    ['--info', infoPath, '--region', regionPath, '--mesh', meshPath, ...extra],
    { maxBuffer: 1 << 24 });
  const b = readFileSync(meshPath);
  const buf = b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength);
  const head = new Uint32Array(buf, 0, 2);
  const n = head[0];
  const k = head[1];
  let at = 8;
  const positions = new Float32Array(buf, at, 3 * n);
  at += 12 * n;
  const values = new Float64Array(buf.slice(at, at + 8 * n));
  at += 8 * n;
  const indices = new Uint32Array(buf.slice(at, at + 4 * k));
  return { summary: JSON.parse(stdout), positions, values, indices };
}
