// From the core's synthesis (unit vectors, heights in metres, crack-free triangles) to what
// three.js draws: positions lifted by the exaggerated height, normals of the lifted surface (the
// hillshade follows the relief, shaders.js) and the heights themselves, which the shader tints.
// The normals come from the lifted positions in double precision, not from their Float32 copy:
// a level-20 triangle is 7 m across, where Float32's steps near radius 1 (0.38 m) tilted the
// normals of a 6 degree slope by up to 1.8 degrees (0.66 with doubles, what the core's Float32
// unit vectors leave; tests/unit/mesh.test.js).

import { bodyRadius, boxContains, toLatLon } from './geo.js';

// `footprint`: a regional forest's (/v1/info, as [west, south, east, north]), or null; `hole`:
// its holes' lookup (holes.js), or null.
export function buildMesh(synth, exaggeration, footprint = null, hole = null) {
  const unit = synth.positions;
  const heights = synth.heights;
  const n = heights.length;
  const lifted = new Float64Array(3 * n);
  const heightsOut = new Float32Array(n);
  const scale = exaggeration / bodyRadius;
  for (let i = 0; i < n; ++i) {
    const h = heights[i];
    // Sea floor drawn at sea level would hide the bathymetry's light; relief goes both ways.
    const r = 1 + (Number.isFinite(h) ? h : 0) * scale;
    lifted[3 * i] = unit[3 * i] * r;
    lifted[3 * i + 1] = unit[3 * i + 1] * r;
    lifted[3 * i + 2] = unit[3 * i + 2] * r;
    heightsOut[i] = Number.isFinite(h) ? h : 0;
  }
  const positions = new Float32Array(lifted);
  // A copy (the worker transfers it and keeps the synthesis); slice() is one memcpy where
  // Uint32Array.from walks an iterator, which cost tens of ms on the first mesh, still unoptimised.
  const indices = footprint || hole
    ? drawnTriangles(unit, synth.indices, footprint, hole)
    : synth.indices instanceof Uint32Array
      ? synth.indices.slice()
      : Uint32Array.from(synth.indices);
  return {
    positions,
    normals: vertexNormals(lifted, indices),
    heights: heightsOut,
    indices,
    // A copy: the worker transfers it, and keeps the synthesis for the next exaggeration.
    levels: synth.levels ? synth.levels.slice() : new Uint8Array(n),
    vertexCount: n,
    triangleCount: indices.length / 3,
    deepestLevel: synth.deepestLevel,
  };
}

// The triangles of a regional forest's mesh that it draws: those whose centroid lies in its
// footprint and not in a hole. Beyond the footprint the forest's values only continue its edge,
// and in a hole they fill it from its rim; neither is served (docs/design.md, "Regional
// forests"), so nothing is drawn there; the drawn edges follow them to within half a triangle.
export function drawnTriangles(unit, indices, footprint, hole) {
  const kept = new Uint32Array(indices.length);
  let n = 0;
  for (let t = 0; t < indices.length; t += 3) {
    const c = [0, 0, 0];
    for (let k = 0; k < 3; ++k) {
      const v = 3 * indices[t + k];
      c[0] += unit[v];
      c[1] += unit[v + 1];
      c[2] += unit[v + 2];
    }
    const { lat, lon } = toLatLon(c);
    if (footprint && !boxContains(footprint, [lon, lat, lon, lat])) continue;
    if (hole && hole(lat, lon)) continue;
    kept[n++] = indices[t];
    kept[n++] = indices[t + 1];
    kept[n++] = indices[t + 2];
  }
  return kept.slice(0, n);
}

// Area-weighted vertex normals: the sum of the (unnormalised) face normals around each vertex.
// `positions` may be a Float64Array (buildMesh's lifted positions): the edges are then differences
// of doubles.
export function vertexNormals(positions, indices) {
  const normals = new Float32Array(positions.length);
  for (let t = 0; t < indices.length; t += 3) {
    const a = 3 * indices[t];
    const b = 3 * indices[t + 1];
    const c = 3 * indices[t + 2];
    const ux = positions[b] - positions[a];
    const uy = positions[b + 1] - positions[a + 1];
    const uz = positions[b + 2] - positions[a + 2];
    const vx = positions[c] - positions[a];
    const vy = positions[c + 1] - positions[a + 1];
    const vz = positions[c + 2] - positions[a + 2];
    let nx = uy * vz - uz * vy;
    let ny = uz * vx - ux * vz;
    let nz = ux * vy - uy * vx;
    // Outwards whatever the winding (the surface is star-shaped around the centre).
    if (nx * positions[a] + ny * positions[a + 1] + nz * positions[a + 2] < 0) {
      nx = -nx;
      ny = -ny;
      nz = -nz;
    }
    // Unrolled: the first mesh runs before the JIT has optimised this loop, where an array per
    // triangle cost more than the arithmetic.
    normals[a] += nx;
    normals[a + 1] += ny;
    normals[a + 2] += nz;
    normals[b] += nx;
    normals[b + 1] += ny;
    normals[b + 2] += nz;
    normals[c] += nx;
    normals[c + 1] += ny;
    normals[c + 2] += nz;
  }
  for (let i = 0; i < normals.length; i += 3) {
    const l = Math.hypot(normals[i], normals[i + 1], normals[i + 2]);
    if (l > 0) {
      normals[i] /= l;
      normals[i + 1] /= l;
      normals[i + 2] /= l;
    } else {
      // A vertex in no triangle: its radial direction.
      const r = Math.hypot(positions[i], positions[i + 1], positions[i + 2]) || 1;
      normals[i] = positions[i] / r;
      normals[i + 1] = positions[i + 1] / r;
      normals[i + 2] = positions[i + 2] / r;
    }
  }
  return normals;
}
