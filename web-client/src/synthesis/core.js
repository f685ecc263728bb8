// The core's synthesis in the browser: the WebAssembly module that em++ builds from
// web-client/wasm/ (client_api.h: the C functions over the C++ ClientCore, which runs the core's
// SparseForest and SparseTransform). No transform is written in JavaScript: this file only moves
// bytes in and typed arrays out. See README.md beside it for the API.

import { triangleIdFromName } from './triangle-name.js';

const STATS = ['coefficients', 'patches', 'vertices', 'triangles', 'bytesHeld'];

// The module imports a few WASI functions (written for C's stdio and abort, which the core
// reaches only on a bug) and a memory-growth notice.
function imports(state) {
  const text = new TextDecoder();
  return {
    env: {
      emscripten_notify_memory_growth() {},
    },
    wasi_snapshot_preview1: {
      proc_exit(code) {
        throw new Error(`the synthesis core stopped (exit ${code})`);
      },
      fd_close: () => 0,
      fd_seek: () => 0,
      fd_write(fd, iov, iovcnt, written) {
        const view = new DataView(state.memory.buffer);
        let total = 0;
        let line = '';
        for (let i = 0; i < iovcnt; i++) {
          const ptr = view.getUint32(iov + 8 * i, true);
          const len = view.getUint32(iov + 8 * i + 4, true);
          line += text.decode(new Uint8Array(state.memory.buffer, ptr, len));
          total += len;
        }
        if (line.trim()) console.error(`spherelet core: ${line.trimEnd()}`);
        view.setUint32(written, total, true);
        return 0;
      },
    },
  };
}

async function wasmBytes(source) {
  if (source instanceof ArrayBuffer || ArrayBuffer.isView(source)) return source;
  const response = await fetch(source);
  if (!response.ok) throw new Error(`cannot load the synthesis core: HTTP ${response.status}`);
  return response.arrayBuffer();
}

// wasmSource: the .wasm as an ArrayBuffer or typed array, its URL, or a compiled
// WebAssembly.Module (boot.js compiles it while it streams in and hands it to the worker).
export async function loadCore(wasmSource) {
  const state = { memory: null };
  const instance =
    wasmSource instanceof WebAssembly.Module
      ? await WebAssembly.instantiate(wasmSource, imports(state))
      : (await WebAssembly.instantiate(await wasmBytes(wasmSource), imports(state))).instance;
  state.memory = instance.exports.memory;
  instance.exports._initialize();
  return new Core(instance.exports);
}

function idOf(id) {
  if (typeof id === 'bigint') {
    if (id < 0n || id >= 1n << 64n) throw new Error('a triangle id is an unsigned 64-bit value');
    return id;
  }
  if (typeof id === 'string') return triangleIdFromName(id);
  throw new TypeError('a patch id is a BigInt or a triangle name such as "07-0312"');
}

function field(o, camel, snake) {
  return o[camel] !== undefined ? o[camel] : o[snake];
}

export class Core {
  constructor(exports) {
    this.x = exports;
    this.broken = null;
    this.held = false;
  }

  // Every call into the module goes through here: a trap (a bug in the core) leaves the module
  // unusable, and says so on every later call instead of returning garbage.
  call(f) {
    if (this.broken) throw new Error(`the synthesis core failed earlier: ${this.broken}`);
    try {
      return f();
    } catch (e) {
      if (e instanceof WebAssembly.RuntimeError) this.broken = e.message;
      throw e;
    }
  }

  error() {
    const ptr = this.x.sp_error();
    const bytes = new Uint8Array(this.x.memory.buffer, ptr);
    return new TextDecoder().decode(bytes.subarray(0, bytes.indexOf(0)));
  }

  // Copies `bytes` into the module for the duration of f(pointer).
  withBytes(bytes, f) {
    const ptr = this.x.sp_alloc(bytes.length);
    if (ptr === 0) throw new Error('the synthesis core is out of memory');
    try {
      new Uint8Array(this.x.memory.buffer, ptr, bytes.length).set(bytes);
      return f(ptr);
    } finally {
      this.x.sp_free(ptr);
    }
  }

  withString(s, f) {
    const bytes = new TextEncoder().encode(`${s}\0`);
    return this.withBytes(bytes, f);
  }

  // f([pointer, ...]) with each string NUL-terminated in the module.
  withStrings(strings, f, done = []) {
    if (done.length === strings.length) return f(done);
    return this.withString(strings[done.length], (p) => this.withStrings(strings, f, [...done, p]));
  }

  // info: the /v1/info JSON (lifting_integrals: "finest", "local" or "local-refined", the forest's
  // rule; absent means "finest"). Drops everything held.
  reset(info) {
    if (!info || typeof info !== 'object') throw new TypeError('reset needs the /v1/info object');
    const roots = Float64Array.from(field(info, 'rootLambda', 'root_lambda') ?? []);
    const rule = field(info, 'liftingIntegrals', 'lifting_integrals');
    const text = [info.shape, info.basis, rule].map((t) => String(t ?? ''));
    this.call(() =>
      this.withStrings(text, ([shape, basis, lifting]) =>
        this.withBytes(new Uint8Array(roots.buffer), (root) => {
          const deepBand = Number(field(info, 'deepBand', 'deep_band') ?? 0) | 0;
          const rc = this.x.sp_reset(shape, basis, Number(info.level) | 0, Number(info.band) | 0,
            Number(info.quantum), root, roots.length, lifting, deepBand);
          this.held = rc === 0;
          if (rc !== 0) throw new Error(`reset: ${this.error()}`);
        }),
      ),
    );
  }

  // patch: a decoded Patch (patch-stream.js). Throws Error(message), changing nothing, when the
  // patch is malformed or not one of this forest.
  applyPatch(patch) {
    if (!patch || typeof patch !== 'object') throw new TypeError('applyPatch needs a Patch');
    const id = idOf(patch.id ?? patch.name);
    const coefficients = patch.coefficients ?? new Uint8Array(0);
    const mask = patch.mask ?? new Uint8Array(0);  // a deep patch's subdivision (patch.proto)
    if (!(coefficients instanceof Uint8Array)) throw new TypeError('coefficients must be bytes');
    if (!(mask instanceof Uint8Array)) throw new TypeError('mask must be bytes');
    this.call(() =>
      this.withBytes(coefficients, (ptr) =>
        this.withBytes(mask, (maskPtr) => {
          const rc = this.x.sp_apply_patch(
            Number(id >> 32n),
            Number(id & 0xffffffffn),
            Number(field(patch, 'firstLevel', 'first_level')) | 0,
            Number(field(patch, 'lastLevel', 'last_level')) | 0,
            Number(field(patch, 'coefficientCount', 'coefficient_count')) >>> 0,
            Number(patch.quantum),
            ptr,
            coefficients.length,
            maskPtr,
            mask.length,
          );
          if (rc !== 0) throw new Error(this.error());
        }),
      ),
    );
  }

  // Frees that patch and every held patch inside its triangle; returns how many were dropped.
  removePatch(id) {
    const raw = idOf(id);
    return this.call(() => {
      const n = this.x.sp_remove_patch(Number(raw >> 32n), Number(raw & 0xffffffffn));
      if (n < 0) throw new Error(this.error());
      return n;
    });
  }

  // -> { positions, heights, indices, levels (per vertex, the level it is new at), deepestLevel,
  // vertexCount, triangleCount } as copies (safe
  // to transfer to another thread); with { values: true } also the heights and the unit vectors
  // unrounded (values, positions64: Float64Array).
  synthesise(options = {}) {
    return this.call(() => {
      if (this.x.sp_synthesise() !== 0) throw new Error(this.error());
      const n = this.x.sp_vertex_count();
      const k = this.x.sp_index_count();
      const buffer = this.x.memory.buffer;  // after the synthesis: memory may have grown
      const out = {
        positions: new Float32Array(buffer, this.x.sp_positions(), 3 * n).slice(),
        heights: new Float32Array(buffer, this.x.sp_heights(), n).slice(),
        indices: new Uint32Array(buffer, this.x.sp_indices(), k).slice(),
        levels: new Uint8Array(buffer, this.x.sp_levels(), n).slice(),
        deepestLevel: this.x.sp_deepest_level(),
        vertexCount: n,
        triangleCount: k / 3,
      };
      if (options.values) {
        out.values = new Float64Array(buffer, this.x.sp_values(), n).slice();
        out.positions64 = new Float64Array(buffer, this.x.sp_positions_f64(), 3 * n).slice();
      }
      return out;
    });
  }

  // Metres (the forest's units) at (lat, lon) in degrees from what is held, or NaN.
  elevation(lat, lon) {
    return this.call(() => this.x.sp_elevation(Number(lat), Number(lon)));
  }

  stats() {
    return this.call(() => Object.fromEntries(STATS.map((k, i) => [k, this.x.sp_stat(i)])));
  }

  // One synthesis pass (the transform alone), for benchmarks: the coefficients synthesised.
  synthesisPass() {
    return this.call(() => {
      const n = this.x.sp_synthesis_pass();
      if (n < 0) throw new Error(this.error());
      return n;
    });
  }
}
