// Hypsometric tints with bathymetry: height in metres to an sRGB colour. Blues below sea level
// (darker with depth), greens to browns to snow above it, so that ocean and land read apart at a
// glance (and in the end-to-end test's pixels). The ramp is a texture that the fragment shader
// reads at the interpolated height, so coasts follow the 0 m contour across triangles instead of
// the vertices' staircase.

const STOPS = [
  [-11000, 0x08, 0x1d, 0x58],
  [-6000, 0x0b, 0x3c, 0x8c],
  [-3000, 0x1f, 0x63, 0xb4],
  [-1000, 0x3d, 0x8b, 0xd0],
  [-150, 0x73, 0xb3, 0xe6],
  [0, 0xa6, 0xd4, 0xf2],
  [0, 0x2f, 0x7d, 0x32],
  [300, 0x6b, 0xa3, 0x4a],
  [1000, 0xc8, 0xb8, 0x62],
  [2000, 0xa8, 0x7a, 0x3e],
  [3500, 0x80, 0x5a, 0x3a],
  [5000, 0xd8, 0xd4, 0xcf],
  [7000, 0xff, 0xff, 0xff],
  [9000, 0xff, 0xff, 0xff],
];

export const RAMP_LOW = -11000;
export const RAMP_HIGH = 9000;
export const RAMP_SIZE = 4096; // about 5 m a texel

// The sRGB colour at `height` (heights beyond the ramp get its ends; NaN gets sea level).
export function colourAt(height) {
  const h = Number.isFinite(height) ? Math.min(RAMP_HIGH, Math.max(RAMP_LOW, height)) : 0;
  let k = 0;
  // Sea level itself is sea; the first stop at 0 is the shallow sea, the second the coast.
  while (k + 2 < STOPS.length && (STOPS[k + 1][0] < h || (STOPS[k + 1][0] === h && h > 0))) ++k;
  if (h > 0 && STOPS[k][0] === 0 && STOPS[k + 1][0] === 0) ++k;
  const a = STOPS[k];
  const b = STOPS[k + 1];
  const f = b[0] === a[0] ? 0 : Math.min(1, Math.max(0, (h - a[0]) / (b[0] - a[0])));
  return [1, 2, 3].map((c) => Math.round(a[c] + f * (b[c] - a[c])));
}

// RAMP_SIZE texels of RGBA, texel i at the height of its centre.
export function rampTexels() {
  const t = new Uint8Array(RAMP_SIZE * 4);
  for (let i = 0; i < RAMP_SIZE; ++i) {
    const h = RAMP_LOW + ((i + 0.5) / RAMP_SIZE) * (RAMP_HIGH - RAMP_LOW);
    t.set([...colourAt(h), 255], 4 * i);
  }
  return t;
}

export function isOceanColour(r, g, b) {
  return b > r + 40 && b >= g;
}

export function isLandColour(r, g, b) {
  return (g > b + 10 || r > b + 10) && r + g + b > 60;
}
