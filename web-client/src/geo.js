// Geometry of the view on the unit sphere, in the core's frame (core/src/sphere.cpp: x towards
// lat 0 lon 0, z towards the north pole), and latitude/longitude boxes as the server takes them
// (docs/design.md, "HTTP API": west > east crosses the antimeridian). Pure functions: no
// three.js, no DOM, so Node's test runner checks them.

export const EARTH_RADIUS_M = 6371008.8; // mean radius (IUGG)

// The radius of the body the forest lies on, one scene unit: /v1/info's `radius` (Mars's, the
// Moon's, ...), the earth's from servers that predate it. Each context (page, worker) sets it
// from the info it reads.
export let bodyRadius = EARTH_RADIUS_M;
export function setBodyRadius(info) {
  bodyRadius = info && Number(info.radius) > 0 ? Number(info.radius) : EARTH_RADIUS_M;
}
const DEG = Math.PI / 180;

export function toUnitVector(lat, lon) {
  const la = lat * DEG;
  const lo = lon * DEG;
  return [Math.cos(la) * Math.cos(lo), Math.cos(la) * Math.sin(lo), Math.sin(la)];
}

// Longitude in (-180, 180], as core's to_lat_lon.
export function toLatLon(v) {
  const lat = Math.atan2(v[2], Math.hypot(v[0], v[1])) / DEG;
  let lon = Math.atan2(v[1], v[0]) / DEG;
  if (lon <= -180) lon += 360;
  return { lat, lon };
}

export function wrapLon(lon) {
  let l = ((((lon + 180) % 360) + 360) % 360) - 180;
  if (l === -180 && lon > 0) l = 180;
  return l;
}

// A box's longitudes as an arc: start (west) and width in [0, 360].
function lonArc(box) {
  const [w, , e] = box;
  if (e - w >= 360) return { start: -180, width: 360 };
  let width = e - w;
  if (width < 0) width += 360; // crosses the antimeridian
  return { start: w, width };
}

const mod360 = (x) => ((x % 360) + 360) % 360;

export function boxContains(outer, inner) {
  if (inner[1] < outer[1] || inner[3] > outer[3]) return false;
  const o = lonArc(outer);
  const i = lonArc(inner);
  if (o.width >= 360) return true;
  if (i.width >= 360) return false;
  return mod360(i.start - o.start) + i.width <= o.width + 1e-9;
}

export function boxIntersects(a, b) {
  if (a[3] < b[1] || b[3] < a[1]) return false;
  const p = lonArc(a);
  const q = lonArc(b);
  if (p.width >= 360 || q.width >= 360) return true;
  return mod360(q.start - p.start) <= p.width || mod360(p.start - q.start) <= q.width;
}

// The box grown by `fraction` of its size on every side (at least `minDegrees`), clamped.
export function growBox(box, fraction, minDegrees = 0) {
  const arc = lonArc(box);
  const dLat = Math.max((box[3] - box[1]) * fraction, minDegrees);
  const dLon = Math.max(arc.width * fraction, minDegrees);
  const south = Math.max(-90, box[1] - dLat);
  const north = Math.min(90, box[3] + dLat);
  // A box that reaches a pole holds every longitude near it.
  if (arc.width + 2 * dLon >= 360 || south === -90 || north === 90) {
    return [-180, south, 180, north];
  }
  return [wrapLon(arc.start - dLon), south, wrapLon(arc.start + arc.width + dLon), north];
}

// The smallest longitude arc holding every longitude of `lons`: the circle minus its largest gap.
export function coveringLonArc(lons) {
  if (lons.length === 0) return null;
  const s = lons.map(wrapLon).sort((x, y) => x - y);
  let gap = s[0] + 360 - s[s.length - 1];
  let west = s[0];
  let east = s[s.length - 1];
  for (let i = 1; i < s.length; ++i) {
    if (s[i] - s[i - 1] > gap) {
      gap = s[i] - s[i - 1];
      west = s[i];
      east = s[i - 1];
    }
  }
  return { west, east, width: 360 - gap };
}

// Snaps a box outwards to a grid of power-of-two degrees an eighth of its size (10 at most), so that small
// moves of the camera ask for the same box (and the server's ETag and the have= rule hit).
export function snapBox(box) {
  const arc = lonArc(box);
  const size = Math.max(arc.width, box[3] - box[1], 1e-6);
  const step = Math.min(2 ** Math.floor(Math.log2(size / 8)), 10);
  const south = Math.max(-90, Math.floor(box[1] / step) * step);
  const north = Math.min(90, Math.ceil(box[3] / step) * step);
  const west = Math.floor(arc.start / step) * step;
  const east = Math.ceil((arc.start + arc.width) / step) * step;
  if (east - west >= 360 || south === -90 || north === 90) return [-180, south, 180, north];
  return [wrapLon(west), south, wrapLon(east), north];
}

function sub(a, b) {
  return [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
}
function dot(a, b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The nearest intersection of the ray eye + t dir (t > 0, dir unit) with the sphere of `radius`.
export function raySphere(eye, dir, radius = 1) {
  const b = dot(eye, dir);
  const c = dot(eye, eye) - radius * radius;
  const disc = b * b - c;
  if (disc < 0) return null;
  const t = -b - Math.sqrt(disc);
  if (t <= 0) return null;
  return [eye[0] + t * dir[0], eye[1] + t * dir[1], eye[2] + t * dir[2]];
}

export const MIN_PAD_DEGREES = 0.005; // about 550 m

// What of the unit sphere a camera at `eye` sees: `rayDir(nx, ny)` gives the unit direction
// through normalised device coordinates in [-1, 1]^2 and `project(p)` a point's device
// coordinates [x, y]. Returns the box (snapped), and the distance to the nearest visible surface
// point (in radii), which sets the metres per pixel.
export function visibleRegion(eye, rayDir, project, samples = 16) {
  const lats = [];
  const lons = [];
  let nearest = Infinity;
  let missed = false;
  const take = (p) => {
    const ll = toLatLon(p);
    lats.push(ll.lat);
    lons.push(ll.lon);
    nearest = Math.min(nearest, Math.hypot(...sub(p, eye)));
  };
  for (let i = 0; i <= samples; ++i) {
    for (let j = 0; j <= samples; ++j) {
      const hit = raySphere(eye, rayDir((2 * i) / samples - 1, (2 * j) / samples - 1));
      if (hit) take(hit);
      else missed = true;
    }
  }
  const d = Math.hypot(...eye);
  if (missed) horizon(eye, d, project, take);
  if (lats.length === 0) return null;
  let south = Math.min(...lats);
  let north = Math.max(...lats);
  // A pole in sight: every longitude is seen around it.
  let allLons = false;
  for (const z of [1, -1]) {
    const pole = [0, 0, z];
    const [x, y] = project(pole);
    if (eye[2] * z > 1 && Math.abs(x) <= 1 && Math.abs(y) <= 1) {
      allLons = true;
      if (z > 0) north = 90;
      else south = -90;
    }
  }
  const arc = coveringLonArc(lons);
  // The samples lie on the region's edges (the screen's border, the horizon) a grid step apart;
  // between them an edge may bulge out a little. At least MIN_PAD_DEGREES more on every side: no
  // more, since at the lowest altitude the view is 0.01 degrees across, where a pad of 0.1 degrees
  // asked for 330 times the area in sight, and in a forest refined to level 20 (7 m triangles)
  // the patches a box needs at a few metres grow with its area.
  const box = allLons || arc.width > 300
    ? [-180, south, 180, north]
    : [arc.west, south, arc.east, north];
  return { box: snapBox(growBox(box, 0.5 / samples, MIN_PAD_DEGREES)), nearest, distance: d };
}

// Points of the horizon circle (where rays from `eye` graze the sphere) that are on screen.
function horizon(eye, d, project, take) {
  const n = eye.map((x) => x / d);
  const c = n.map((x) => x / d);
  const r = Math.sqrt(Math.max(0, 1 - 1 / (d * d)));
  const helper = Math.abs(n[2]) < 0.9 ? [0, 0, 1] : [1, 0, 0];
  const u = normalise(cross(n, helper));
  const v = cross(n, u);
  for (let k = 0; k < 128; ++k) {
    const a = (2 * Math.PI * k) / 128;
    const p = [0, 1, 2].map((i) => c[i] + r * (Math.cos(a) * u[i] + Math.sin(a) * v[i]));
    const [x, y] = project(p);
    if (Math.abs(x) <= 1.02 && Math.abs(y) <= 1.02) take(p);
  }
}

function cross(a, b) {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}
function normalise(a) {
  const l = Math.hypot(...a);
  return a.map((x) => x / l);
}

// The max_error to ask for (docs/design.md, "The error bound"): an error of E metres in height,
// drawn with `exaggeration`, spans E * exaggeration / metresPerPixel pixels; keep that under
// `tolerance` pixels. Rounded down to a ladder of 2^(k/2) metres so that nearby views share
// requests.
export function maxErrorFor({ nearest, fovY, heightPx, tolerance, exaggeration, floor = 0 }) {
  const metresPerPixel = (nearest * bodyRadius * 2 * Math.tan(fovY / 2)) / heightPx;
  const raw = (metresPerPixel * tolerance) / Math.max(exaggeration, 1e-9);
  const laddered = 2 ** (Math.floor(Math.log2(Math.max(raw, 1e-6)) * 2) / 2);
  return { metresPerPixel, maxError: Math.max(laddered, floor) };
}

// The deepest level on screen (the panel's "deepest level"): the greatest level among the mesh's
// vertices that lie inside the view (clip space of `viewProjection`, a column-major 4x4 as
// three.js keeps it) and on the near side of the globe, where the surface faces the eye. A leaf
// of level L has a corner new at level L (its parent's edge midpoints), so this is the level of
// the finest triangles in sight, not of the whole mesh the worker holds.
export function deepestVisibleLevel(positions, levels, eye, viewProjection) {
  const m = viewProjection;
  let deepest = 0;
  for (let i = 0; i < levels.length; ++i) {
    const level = levels[i];
    if (level <= deepest) continue;
    const x = positions[3 * i];
    const y = positions[3 * i + 1];
    const z = positions[3 * i + 2];
    // Behind the horizon: the eye sees the outside of the surface at p only if (eye - p).p > 0.
    if ((eye[0] - x) * x + (eye[1] - y) * y + (eye[2] - z) * z <= 0) continue;
    const w = m[3] * x + m[7] * y + m[11] * z + m[15];
    if (!(w > 0)) continue;
    const cx = m[0] * x + m[4] * y + m[8] * z + m[12];
    const cy = m[1] * x + m[5] * y + m[9] * z + m[13];
    if (Math.abs(cx) <= w && Math.abs(cy) <= w) deepest = level;
  }
  return deepest;
}
