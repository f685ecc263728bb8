// Zoom and pan on a globe: the camera looks at the centre from latitude, longitude and altitude
// (in earth radii above the surface), north up. A drag turns the globe under the pointer at the
// speed of the ground, the wheel and a pinch scale the altitude (so zooming slows near the ground
// instead of hitting it), the keyboard does both. Clicks (no drag) go to `onClick`.

const MIN_ALTITUDE = 2e-4; // about 1.3 km
const MAX_ALTITUDE = 8;
const MAX_LAT = 89.5; // the camera keeps north up, which the pole itself would not define

export const DEFAULT_VIEW = { lat: 20, lon: 0, altitude: 2.2 };

// The view with each of lat, lon, altitude that `view` gives (a number) put in range, the others
// from `base`.
export function clampView(view, base = DEFAULT_VIEW) {
  return {
    lat: Math.max(-MAX_LAT, Math.min(MAX_LAT, view.lat ?? base.lat)),
    lon: wrap(view.lon ?? base.lon),
    altitude: Math.max(MIN_ALTITUDE, Math.min(MAX_ALTITUDE, view.altitude ?? base.altitude)),
  };
}

// The view a regional forest starts in (/v1/info's footprint, {west, south, east, north}):
// above its centre, from an altitude (in radii above the ground, as DEFAULT_VIEW's) at which
// the camera's 45 degrees take in its larger side.
export function footprintView(f) {
  const width = f.east >= f.west ? f.east - f.west : f.east - f.west + 360;
  const lat = (f.south + f.north) / 2;
  const across = Math.max(width * Math.cos((lat * Math.PI) / 180), f.north - f.south);
  const altitude = ((across * Math.PI) / 180 / 2 / Math.tan(Math.PI / 8)) * 1.2;
  return clampView({ lat, lon: f.west + width / 2, altitude: Math.min(altitude, DEFAULT_VIEW.altitude) });
}

// What the URL's hash (#lat=..&lon=..&alt=..&tol=..&exag=..&shade=0|1) says, each in range;
// undefined where it says nothing (or not a number). boot.js reads it for the first frame, main.js
// for the rest. shade=0 turns the hillshade off (the tints alone), anything else on.
export function readHashText(hash) {
  const q = new URLSearchParams(String(hash).replace(/^#/, ''));
  const num = (k) => (q.has(k) && Number.isFinite(Number(q.get(k))) ? Number(q.get(k)) : undefined);
  const clamp = (v, lo, hi) => (v === undefined ? undefined : Math.min(hi, Math.max(lo, v)));
  return {
    lat: num('lat'),
    lon: num('lon'),
    altitude: num('alt'),
    tolerance: clamp(num('tol'), 1, 8),
    exaggeration: clamp(num('exag'), 1, 100),
    shading: q.has('shade') ? q.get('shade') !== '0' : undefined,
    forest: forestName(q.get('forest')),
  };
}

// A forest's name as the server takes it in /v1/forests/{name}/ (docs/http.md, "Forests"), or
// undefined for anything else.
export function forestName(text) {
  return typeof text === 'string' && /^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$/.test(text) ? text : undefined;
}

// Where a forest's /v1/info is: under its name, or the bare route for the server's default.
export function forestInfoPath(name) {
  return name ? `/v1/forests/${name}/info` : '/v1/info';
}

export class GlobeControls {
  constructor(element, { onChange, onClick }) {
    this.element = element;
    this.view = { ...DEFAULT_VIEW };
    this.onChange = onChange;
    this.onClick = onClick;
    this.pointers = new Map();
    this.fovY = Math.PI / 4;
    this.listen();
  }

  setView(view) {
    this.view = clampView(view, this.view);
    this.onChange(this.view);
  }

  // Degrees of ground per pixel at the point under the screen's centre.
  degreesPerPixel() {
    const h = this.element.clientHeight || 1;
    return ((Math.min(this.view.altitude, 3) * 2 * Math.tan(this.fovY / 2)) / h) * (180 / Math.PI);
  }

  pan(dx, dy) {
    const k = this.degreesPerPixel();
    const coslat = Math.max(0.05, Math.cos((this.view.lat * Math.PI) / 180));
    this.setView({ lat: this.view.lat + dy * k, lon: this.view.lon - (dx * k) / coslat });
  }

  zoom(factor) {
    this.setView({ altitude: this.view.altitude * factor });
  }

  listen() {
    const el = this.element;
    el.style.touchAction = 'none';
    el.addEventListener('pointerdown', (e) => {
      el.setPointerCapture(e.pointerId);
      this.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, x0: e.clientX, y0: e.clientY });
    });
    el.addEventListener('pointermove', (e) => this.move(e));
    const end = (e) => {
      const p = this.pointers.get(e.pointerId);
      if (!p) return;
      this.pointers.delete(e.pointerId);
      const moved = Math.hypot(e.clientX - p.x0, e.clientY - p.y0);
      if (e.type === 'pointerup' && moved < 4 && this.pointers.size === 0 && !this.pinched) {
        const r = el.getBoundingClientRect();
        this.onClick(e.clientX - r.left, e.clientY - r.top);
      }
      if (this.pointers.size === 0) this.pinched = false;
    };
    el.addEventListener('pointerup', end);
    el.addEventListener('pointercancel', end);
    el.addEventListener(
      'wheel',
      (e) => {
        e.preventDefault();
        const lines = e.deltaMode === 1 ? e.deltaY * 40 : e.deltaMode === 2 ? e.deltaY * 800 : e.deltaY;
        this.zoom(Math.exp(lines * 0.002));
      },
      { passive: false },
    );
    el.addEventListener('dblclick', () => this.zoom(0.5));
    el.tabIndex = 0;
    window.addEventListener('keydown', (e) => this.key(e));
  }

  move(e) {
    const p = this.pointers.get(e.pointerId);
    if (!p) return;
    const others = [...this.pointers.entries()].filter(([id]) => id !== e.pointerId);
    if (others.length === 1) {
      // A pinch: the altitude scales with the inverse of the fingers' distance.
      const [, q] = others[0];
      const before = Math.hypot(p.x - q.x, p.y - q.y);
      const after = Math.hypot(e.clientX - q.x, e.clientY - q.y);
      if (before > 0 && after > 0) this.zoom(before / after);
      this.pinched = true;
    } else if (others.length === 0) {
      this.pan(e.clientX - p.x, e.clientY - p.y);
    }
    p.x = e.clientX;
    p.y = e.clientY;
  }

  key(e) {
    if (e.target && /^(INPUT|SELECT|TEXTAREA)$/.test(e.target.tagName)) return;
    const step = 40; // pixels' worth of ground per key press
    const actions = {
      ArrowLeft: () => this.pan(step, 0),
      ArrowRight: () => this.pan(-step, 0),
      ArrowUp: () => this.pan(0, step),
      ArrowDown: () => this.pan(0, -step),
      '+': () => this.zoom(0.8),
      '=': () => this.zoom(0.8),
      PageUp: () => this.zoom(0.8),
      '-': () => this.zoom(1.25),
      PageDown: () => this.zoom(1.25),
    };
    const action = actions[e.key];
    if (action) {
      e.preventDefault();
      action();
    }
  }
}

function wrap(lon) {
  return ((((lon + 180) % 360) + 360) % 360) - 180;
}
