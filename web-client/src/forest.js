// What /v1/info says about the forest's detail and its bounds (issue 16), read the same way by the
// worker, the page and the panel. Pure functions: no DOM, no three.js, so Node's runner checks them.
//
// Fields that today's server may not send yet, each meaning "as before" when absent (proto3: a
// new field's default must mean the old behaviour; proto/spherelet/v1/patch.proto):
// - bound_kind: "source" (format version 3: every bound holds against the source raster) or
//   "representation" (older forests: against the forest's own full-resolution synthesis).
//   Absent or anything else: "representation".
// - tolerance: T, in the forest's units. The full-resolution forest is within T of the source at
//   every source sample, and a region asked below T is answered with everything, bound T. So
//   asking for less than T brings nothing more: T is the floor of max_error. Absent or 0: none.
// - max_level: the deepest level present (>= level, the base level); the forest is refined below
//   `level` where the source needs it. Absent or less than level: level.
// - deep_patches, deep_band: how many deep patches refine the forest below `level`, in bands of
//   deep_band levels. With deep patches the worker asks its regions with deep=1 (docs/http.md):
//   the stream then carries them and honours the tolerance T, not only min_max_error (the base's).

import { maxErrorFor } from './geo.js';

function field(info, snake, camel) {
  if (!info) return undefined;
  return info[snake] !== undefined ? info[snake] : info[camel];
}

function nonNegative(x) {
  const v = Number(x);
  return Number.isFinite(v) && v > 0 ? v : 0;
}

export function forestTerms(info) {
  const level = Math.max(0, Number(field(info, 'level', 'level')) | 0);
  const deepest = Number(field(info, 'max_level', 'maxLevel')) | 0;
  return {
    boundKind: field(info, 'bound_kind', 'boundKind') === 'source' ? 'source' : 'representation',
    tolerance: nonNegative(field(info, 'tolerance', 'tolerance')),
    level,
    maxLevel: Math.max(level, deepest),
    minMaxError: nonNegative(field(info, 'min_max_error', 'minMaxError')),
    units: String(field(info, 'units', 'units') || 'm'),
    deep:
      nonNegative(field(info, 'deep_patches', 'deepPatches')) > 0 &&
      (Number(field(info, 'deep_band', 'deepBand')) | 0) > 0,
  };
}

// The least max_error worth asking for: the forest's tolerance T (below it the server sends
// everything and its bound is T), or the smallest max_error a stream without deep patches
// honours, whichever is larger (with deep patches, asked for with deep=1: T).
export function maxErrorFloor(info) {
  const t = forestTerms(info);
  return t.deep ? t.tolerance : Math.max(t.tolerance, t.minMaxError);
}

// The query a region request adds for a forest with deep patches (the worker's fetchRegion).
export function regionQuery(info) {
  return forestTerms(info).deep ? '&deep=1' : '';
}

// The max_error a view asks for: metres per pixel at its nearest visible point x the tolerance in
// pixels / the exaggeration, laddered (geo.js, maxErrorFor), and never below the forest's floor.
// Nothing else caps it: no level is implied, the server picks the levels (down to max_level) that
// the max_error needs. view: {nearest (radii), fovY (radians), heightPx, tolerancePx, exaggeration}.
export function viewMaxError(info, view) {
  return maxErrorFor({
    nearest: view.nearest,
    fovY: view.fovY,
    heightPx: view.heightPx,
    tolerance: view.tolerancePx,
    exaggeration: view.exaggeration,
    floor: maxErrorFloor(info),
  });
}

// The bound that holds for what a client holds from a complete stream asked at `maxError`: what
// the server said it met (`X-Spherelet-Bound`, docs/design.md "HTTP API", when it says it), else
// max(maxError, T) (the rule above). Against the source or the forest, as `boundKind` says.
export function boundFor(info, maxError, said) {
  const s = Number(said);
  if (said !== undefined && said !== null && said !== '' && Number.isFinite(s) && s >= 0) return s;
  return Math.max(Number(maxError), forestTerms(info).tolerance);
}

// The patch levels of a forest of finest level L cut in bands of `band` levels aligned on L, as
// the core's patch_levels_for (core/src/patch_order.cpp): [0, 1, 4, 7] for L = 10, band 3.
export function patchLevelsFor(finest, band) {
  const levels = [];
  if (!(band >= 1) || !(finest >= 1) || finest > 29) return levels;
  for (let end = finest; end > 0; end -= band) levels.unshift(Math.max(0, end - band));
  return levels;
}

// The finest level to hand the synthesis core (sp_reset's `level`): it accepts the patches of the
// bands aligned on that level and synthesises down to it. That is max_level when the forest's own
// patch_levels are the bands of max_level (a forest deeper than its base level, cut as the core
// cuts), else the base level, as before (with no patch_levels given, max_level).
export function coreLevel(info) {
  const t = forestTerms(info);
  if (t.maxLevel === t.level) return t.level;
  const band = Number(field(info, 'band', 'band')) | 0;
  const given = field(info, 'patch_levels', 'patchLevels');
  if (!Array.isArray(given) || given.length === 0) return t.maxLevel;
  const same = (levels) =>
    levels.length === given.length && levels.every((l, i) => l === Number(given[i]));
  if (same(patchLevelsFor(t.maxLevel, band))) return t.maxLevel;
  return t.level;
}

// The prefix of every route a client asks of the forest /v1/info described: its versioned base
// (immutable, so a reload of the forest on the server never mixes two versions in what the client
// holds), or /v1 from servers that predate it.
export function forestBase(info) {
  return info && typeof info.base === 'string' && info.base.startsWith('/v1/') ? info.base : '/v1';
}
