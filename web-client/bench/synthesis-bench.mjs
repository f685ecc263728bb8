// Synthesis speed of the WebAssembly core in Node against the native build of the same C++
// (spherelet-client --bench) in the same run, on one region stream of a served forest (issue 5's
// target: >= 20 M coefficients/s in Node and within 2x of native; measured, never asserted).
//
//   SPHERELET=... SPHERELET_CLIENT=... SPHERELET_CLIENT_WASM=... \
//     node web-client/bench/synthesis-bench.mjs --forest FILE [--bbox W,S,E,N] [--max-error E]
//     [--repeats N] [--refresh BATCHES]
// bench/run-wasm-vs-native.sh builds what is needed and runs this on the ETOPO5 earth forest.
// Prints one JSON object: the region (patches, coefficients held, vertices synthesised), the
// median seconds of one synthesis (the transform alone: SparseTransform::synthesise on every
// vertex of the sparse forest) in WASM and native, coefficients/s for both and their ratio, and
// the first apply-everything-and-synthesise (mesh included) for both; the same from the fastest
// run, and from the processes' CPU time over all runs (the figures to read on a loaded machine:
// the wall clock's median counts the time the process waited for a core); and the CPU time of
// the globe's refreshes: the stream applied in BATCHES parts (default 20), a mesh after each.

import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';

import { loadCore } from '../src/synthesis/core.js';
import { decodePatchStream } from '../src/synthesis/patch-stream.js';
import { env, getBytes, getJson, nativeClient, serve, tempDir } from '../tests/synthesis/server.mjs';

const { values } = parseArgs({
  options: {
    forest: { type: 'string' },
    bbox: { type: 'string', default: '70,20,100,40' },
    'max-error': { type: 'string', default: '0' },
    repeats: { type: 'string', default: '51' },
    refresh: { type: 'string', default: '20' },
  },
});
if (!values.forest) throw new Error('--forest FILE is required');
const repeats = Number(values.repeats);

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

const dir = tempDir();
const server = await serve(values.forest);
try {
  const info = await getJson(`${server.url}/v1/info`);
  const region = await getBytes(
    `${server.url}/v1/region?bbox=${values.bbox}&max_error=${values['max-error']}`);

  const t0 = performance.now();
  const cpu0 = process.cpuUsage();
  const core = await loadCore(readFileSync(env('SPHERELET_CLIENT_WASM')));
  core.reset(info);
  const patches = decodePatchStream(region);
  for (const p of patches) core.applyPatch(p);
  const mesh = core.synthesise();
  const firstWasm = (performance.now() - t0) / 1000;
  const firstCpu = process.cpuUsage(cpu0);

  core.synthesisPass();  // warm-up
  const seconds = [];
  let synthesised = 0;
  const cpuStart = process.cpuUsage();
  for (let r = 0; r < repeats; r++) {
    const s = performance.now();
    synthesised = core.synthesisPass();
    seconds.push((performance.now() - s) / 1000);
  }
  const cpu = process.cpuUsage(cpuStart);
  const wasmCpu = (cpu.user + cpu.system) / 1e6 / repeats;
  // The globe's refresh: the stream applied again in `batches` parts, a mesh after each (the
  // worker posts one at most every 150 ms while a stream runs).
  const batches = Number(values.refresh);
  core.reset(info);
  const refreshCpu0 = process.cpuUsage();
  let dearest = 0;
  for (let b = 1, next = 0; b <= batches; ++b) {
    const c0 = process.cpuUsage();
    const end = Math.floor((patches.length * b) / batches);
    for (; next < end; ++next) core.applyPatch(patches[next]);
    core.synthesise();
    const c = process.cpuUsage(c0);
    dearest = Math.max(dearest, (c.user + c.system) / 1e6);
  }
  const refreshCpu = process.cpuUsage(refreshCpu0);
  const native = await nativeClient(dir.path, info, region,
    ['--bench', String(repeats + 1), '--refresh', String(batches)]);
  const wasmRate = synthesised / median(seconds);
  const nativeRate = native.summary.bench.coefficients_per_second;
  // The fastest run too: on a shared machine the median includes time the process was not
  // scheduled, the minimum is the closest to the code's own speed.
  const wasmBest = synthesised / Math.min(...seconds);
  const nativeBest = synthesised / native.summary.bench.seconds_min;
  const out = {
    forest: values.forest,
    shape: info.shape,
    basis: info.basis,
    level: info.level,
    bbox: values.bbox,
    max_error: Number(values['max-error']),
    region_bytes: region.length,
    patches: patches.length,
    coefficients_held: core.stats().coefficients,
    vertices_synthesised: synthesised,
    triangles: mesh.triangleCount,
    deepest_level: mesh.deepestLevel,
    repeats,
    wasm_synthesis_seconds_median: median(seconds),
    native_synthesis_seconds_median: native.summary.bench.seconds_median,
    wasm_coefficients_per_second: wasmRate,
    native_coefficients_per_second: nativeRate,
    wasm_over_native_time: nativeRate / wasmRate,
    wasm_synthesis_seconds_min: Math.min(...seconds),
    native_synthesis_seconds_min: native.summary.bench.seconds_min,
    wasm_coefficients_per_second_best: wasmBest,
    native_coefficients_per_second_best: nativeBest,
    wasm_over_native_time_best: nativeBest / wasmBest,
    wasm_cpu_seconds_per_run: wasmCpu,
    native_cpu_seconds_per_run: native.summary.bench.cpu_seconds_per_run,
    wasm_coefficients_per_cpu_second: synthesised / wasmCpu,
    native_coefficients_per_cpu_second: synthesised / native.summary.bench.cpu_seconds_per_run,
    wasm_over_native_cpu_time: wasmCpu / native.summary.bench.cpu_seconds_per_run,
    wasm_first_apply_and_synthesise_seconds: firstWasm,
    native_first_apply_and_synthesise_seconds: native.summary.apply_and_synthesise_seconds,
    wasm_first_apply_and_synthesise_cpu_seconds: (firstCpu.user + firstCpu.system) / 1e6,
    native_first_apply_and_synthesise_cpu_seconds: native.summary.apply_and_synthesise_cpu_seconds,
    wasm_bytes_held: core.stats().bytesHeld,
    refresh_batches: batches,
    wasm_refresh_cpu_seconds: (refreshCpu.user + refreshCpu.system) / 1e6,
    native_refresh_cpu_seconds: native.summary.refresh.cpu_seconds,
    wasm_dearest_refresh_cpu_seconds: dearest,
    native_dearest_refresh_cpu_seconds: native.summary.refresh.dearest_refresh_cpu_seconds,
  };
  const text = JSON.stringify(out, null, 2);
  console.log(text);
  if (process.env.SPHERELET_BENCH_OUT) writeFileSync(join(process.env.SPHERELET_BENCH_OUT), text);
} finally {
  await server.stop();
  dir.remove();
}
