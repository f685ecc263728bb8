// The panel: what the globe shows and what it cost (issue 5), the tolerance and exaggeration
// sliders, and the read-out of the last click. Every figure is also in a data-value attribute,
// unformatted, for scripts and the end-to-end test.

const FIELDS = [
  ['max-error', 'max_error'],
  ['metres-per-pixel', 'metres / pixel'],
  ['deepest-level', 'deepest level'],
  ['coefficients', 'coefficients'],
  ['patches', 'patches held'],
  ['bytes', 'bytes received'],
  ['in-flight', 'requests in flight'],
  ['requests', 'requests made'],
  ['vertices', 'vertices'],
  ['first-globe', 'first globe'],
];

export class Panel {
  constructor(root) {
    this.root = root;
    root.innerHTML = `
      <h1>spherelet</h1>
      <div class="dataset" data-field="dataset"></div>
      <dl>${FIELDS.map(([k, label]) => `<dt>${label}</dt><dd id="stat-${k}">–</dd>`).join('')}</dl>
      <label>tolerance <output id="tolerance-value"></output> px
        <input id="tolerance" type="range" min="1" max="8" step="0.5"></label>
      <label>exaggeration <output id="exaggeration-value"></output>x
        <input id="exaggeration" type="range" min="1" max="100" step="1"></label>
      <div id="pick" class="pick">click the globe for latitude, longitude and elevation</div>
      <div id="error" class="error" hidden></div>`;
    this.tolerance = root.querySelector('#tolerance');
    this.exaggeration = root.querySelector('#exaggeration');
  }

  set(key, value, text) {
    const el = this.root.querySelector(`#stat-${key}`);
    el.dataset.value = String(value);
    el.textContent = text ?? String(value);
  }

  setInfo(info) {
    this.root.querySelector('[data-field=dataset]').textContent =
      `${info.shape}, ${info.basis}, level ${info.level}`;
  }

  setView(view) {
    this.set('max-error', view.maxError, `${formatMetres(view.maxError)}`);
    this.set('metres-per-pixel', view.metresPerPixel, formatMetres(view.metresPerPixel));
  }

  setStats(s) {
    this.set('coefficients', s.coefficients ?? 0, (s.coefficients ?? 0).toLocaleString('en'));
    this.set('patches', s.patchesHeld ?? 0, (s.patchesHeld ?? 0).toLocaleString('en'));
    this.set('bytes', s.bytesReceived ?? 0, formatBytes(s.bytesReceived ?? 0));
    this.set('in-flight', s.inFlight ?? 0);
    this.set('requests', s.requests ?? 0);
    this.set('vertices', s.vertices ?? 0, (s.vertices ?? 0).toLocaleString('en'));
  }

  // The deepest level in sight (main.js reads it from the mesh on screen).
  setDeepestLevel(level) {
    this.set('deepest-level', level);
  }

  setFirstGlobe(ms) {
    this.set('first-globe', ms, `${Math.round(ms)} ms`);
  }

  setPick(p) {
    const el = this.root.querySelector('#pick');
    Object.assign(el.dataset, {
      lat: String(p.lat),
      lon: String(p.lon),
      elevation: String(p.elevation),
      maxError: String(p.maxError),
    });
    el.textContent = Number.isFinite(p.lat)
      ? `${fmtLat(p.lat)} ${fmtLon(p.lon)}: ${Number.isFinite(p.elevation) ? `${Math.round(p.elevation)} m` : 'no data'}`
      : 'off the globe';
  }

  setError(message) {
    const el = this.root.querySelector('#error');
    el.hidden = false;
    el.textContent = message;
  }

  setSettings(s) {
    this.tolerance.value = s.tolerance;
    this.exaggeration.value = s.exaggeration;
    this.root.querySelector('#tolerance-value').textContent = s.tolerance;
    this.root.querySelector('#exaggeration-value').textContent = s.exaggeration;
  }

  onSettings(callback) {
    const read = () => {
      const s = { tolerance: Number(this.tolerance.value), exaggeration: Number(this.exaggeration.value) };
      this.setSettings(s);
      callback(s);
    };
    this.tolerance.addEventListener('input', read);
    this.exaggeration.addEventListener('input', read);
  }
}

function formatMetres(m) {
  if (!Number.isFinite(m)) return '–';
  return m >= 1000 ? `${(m / 1000).toPrecision(3)} km` : `${m.toPrecision(3)} m`;
}

function formatBytes(b) {
  if (b < 1024) return `${b} B`;
  if (b < 1024 * 1024) return `${(b / 1024).toFixed(1)} KiB`;
  return `${(b / 1024 / 1024).toFixed(2)} MiB`;
}

const fmtLat = (lat) => `${Math.abs(lat).toFixed(3)}°${lat >= 0 ? 'N' : 'S'}`;
const fmtLon = (lon) => `${Math.abs(lon).toFixed(3)}°${lon >= 0 ? 'E' : 'W'}`;
