// Synthesis speed of the WebAssembly core in Node against the native build of the same C++
// (spherelet-client --bench) in the same run, on one region stream of a served forest (issue 5's
// target: >= 20 M coefficients/s in Node and within 2x of native; measured, never asserted).
//
//   SPHERELET=... SPHERELET_CLIENT=... SPHERELET_CLIENT_WASM=... \
//     node web-client/bench/synthesis-bench.mjs --forest FILE [--bbox W,S,E,N] [--max-error E]
//     [--repeats N]
// bench/run-wasm-vs-native.sh builds what is needed and runs this on the ETOPO5 earth forest.
// Prints one JSON object: the region (patches, coefficients held, vertices synthesised), the
// median seconds of one synthesis (the transform alone: SparseTransform::synthesise on every
// vertex of the sparse forest) in WASM and native, coefficients/s for both and their ratio, and
// the first apply-everything-and-synthesise (mesh included) for both.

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
    repeats: { type: 'string', default: '15' },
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
  const core = await loadCore(readFileSync(env('SPHERELET_CLIENT_WASM')));
  core.reset(info);
  const patches = decodePatchStream(region);
  for (const p of patches) core.applyPatch(p);
  const mesh = core.synthesise();
  const firstWasm = (performance.now() - t0) / 1000;

  core.synthesisPass();  // warm-up
  const seconds = [];
  let synthesised = 0;
  for (let r = 0; r < repeats; r++) {
    const s = performance.now();
    synthesised = core.synthesisPass();
    seconds.push((performance.now() - s) / 1000);
  }
  const native = await nativeClient(dir.path, info, region, ['--bench', String(repeats + 1)]);
  const wasmRate = synthesised / median(seconds);
  const nativeRate = native.summary.bench.coefficients_per_second;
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
    wasm_first_apply_and_synthesise_seconds: firstWasm,
    native_first_apply_and_synthesise_seconds: native.summary.apply_and_synthesise_seconds,
    wasm_bytes_held: core.stats().bytesHeld,
  };
  const text = JSON.stringify(out, null, 2);
  console.log(text);
  if (process.env.SPHERELET_BENCH_OUT) writeFileSync(join(process.env.SPHERELET_BENCH_OUT), text);
} finally {
  await server.stop();
  dir.remove();
}
