// The globe's refresh cost, WebAssembly modules side by side in one Node process (e.g. a build of
// main against a branch's): the /v1/region stream applied in BATCHES parts, a mesh synthesised
// after each, as the worker does while a stream runs; the modules take turns, ROUNDS times, so
// that the machine's load falls on all of them alike. CPU time (process.cpuUsage) per module.
//
//   node web-client/bench/refresh-bench.mjs --info INFO.json --region REGION.bin \
//     [--batches 20] [--rounds 3] A.wasm [B.wasm ...]
// INFO.json and REGION.bin as a server sends them (curl /v1/info, /v1/region?...).

import { readFileSync } from 'node:fs';
import { parseArgs } from 'node:util';

import { loadCore } from '../src/synthesis/core.js';
import { decodePatchStream } from '../src/synthesis/patch-stream.js';

const { values, positionals } = parseArgs({
  allowPositionals: true,
  options: {
    info: { type: 'string' },
    region: { type: 'string' },
    batches: { type: 'string', default: '20' },
    rounds: { type: 'string', default: '3' },
  },
});
if (!values.info || !values.region || positionals.length === 0) {
  throw new Error('usage: refresh-bench.mjs --info INFO.json --region REGION.bin A.wasm [B.wasm ...]');
}
const info = JSON.parse(readFileSync(values.info, 'utf8'));
const patches = decodePatchStream(readFileSync(values.region));
const batches = Number(values.batches);
const cores = await Promise.all(positionals.map((p) => loadCore(readFileSync(p))));

const cpu = (c) => (c.user + c.system) / 1e6;
function refresh(core) {
  core.reset(info);
  const start = process.cpuUsage();
  let dearest = 0;
  for (let b = 1, next = 0; b <= batches; ++b) {
    const t0 = process.cpuUsage();
    const end = Math.floor((patches.length * b) / batches);
    for (; next < end; ++next) core.applyPatch(patches[next]);
    // The core's part (synthesis and mesh in the module), not the copies out to JavaScript.
    if (core.x.sp_synthesise() !== 0) throw new Error(core.error());
    dearest = Math.max(dearest, cpu(process.cpuUsage(t0)));
  }
  return { cpuSeconds: cpu(process.cpuUsage(start)), dearestRefreshCpuSeconds: dearest };
}

const runs = positionals.map(() => []);
for (let r = 0; r < Number(values.rounds); ++r) {
  cores.forEach((core, i) => runs[i].push(refresh(core)));
}
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const out = positionals.map((wasm, i) => ({
  wasm,
  cpuSecondsMedian: median(runs[i].map((x) => x.cpuSeconds)),
  dearestRefreshCpuSecondsMedian: median(runs[i].map((x) => x.dearestRefreshCpuSeconds)),
  runs: runs[i],
}));
console.log(JSON.stringify({ patches: patches.length, batches, vertices: cores[0].stats().vertices, modules: out }, null, 2));
