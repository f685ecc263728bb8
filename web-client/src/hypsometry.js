// Hypsometric tints with bathymetry: height in metres to a linear-RGB colour in [0, 1]^3. Blues
// below sea level (darker with depth), greens to browns to snow above it, so that ocean and land
// read apart at a glance (and in the end-to-end test's pixels).

const STOPS = [
  [-11000, 0x08, 0x1d, 0x58],
  [-6000, 0x0b, 0x3c, 0x8c],
  [-3000, 0x1f, 0x63, 0xb4],
  [-1000, 0x3d, 0x8b, 0xd0],
  [-150, 0x73, 0xb3, 0xe6],
  [0, 0xa6, 0xd4, 0xf2],
  [0.001, 0x2f, 0x7d, 0x32],
  [300, 0x6b, 0xa3, 0x4a],
  [1000, 0xc8, 0xb8, 0x62],
  [2000, 0xa8, 0x7a, 0x3e],
  [3500, 0x80, 0x5a, 0x3a],
  [5000, 0xd8, 0xd4, 0xcf],
  [7000, 0xff, 0xff, 0xff],
];

// 1 m steps from -11000 m to 9000 m: a lookup is cheaper than the search for millions of vertices.
const LOW = -11000;
const HIGH = 9000;
const TABLE = (() => {
  const t = new Float32Array((HIGH - LOW + 1) * 3);
  let k = 0;
  for (let h = LOW; h <= HIGH; ++h) {
    while (k + 2 < STOPS.length && STOPS[k + 1][0] < h) ++k;
    const a = STOPS[k];
    const b = STOPS[Math.min(k + 1, STOPS.length - 1)];
    const f = b[0] === a[0] ? 0 : Math.min(1, Math.max(0, (h - a[0]) / (b[0] - a[0])));
    for (let c = 0; c < 3; ++c) {
      const srgb = (a[c + 1] + f * (b[c + 1] - a[c + 1])) / 255;
      t[(h - LOW) * 3 + c] = srgb <= 0.04045 ? srgb / 12.92 : ((srgb + 0.055) / 1.055) ** 2.4;
    }
  }
  return t;
})();

// Writes the colour of `height` at out[offset .. offset + 2].
export function tint(height, out, offset) {
  let h = Number.isFinite(height) ? Math.round(height) : 0;
  // 0 m exactly is the sea surface; anything above it is land (ETOPO's coasts).
  if (height > 0 && h <= 0) h = 1;
  h = Math.min(HIGH, Math.max(LOW, h));
  const i = (h - LOW) * 3;
  out[offset] = TABLE[i];
  out[offset + 1] = TABLE[i + 1];
  out[offset + 2] = TABLE[i + 2];
}

export function isOceanColour(r, g, b) {
  return b > r + 40 && b >= g;
}

export function isLandColour(r, g, b) {
  return (g > b + 10 || r > b + 10) && r + g + b > 60;
}
