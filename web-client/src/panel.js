// The panel: what the globe shows and what it cost (issue 5), the bound that holds for what is on
// screen and against what (issue 16), the tolerance and exaggeration sliders and the hillshade
// switch, and the read-out of the last click. Every figure is also in a data-value attribute,
// unformatted, for scripts and the end-to-end test. The texts come from the pure functions below
// (tests/unit/panel.test.js).

import { forestTerms } from './forest.js';

const FIELDS = [
  ['max-error', 'max_error'],
  ['metres-per-pixel', 'metres / pixel'],
  ['deepest-level', 'deepest level in sight'],
  ['coefficients', 'coefficients'],
  ['patches', 'patches held'],
  ['bytes', 'bytes received'],
  ['in-flight', 'requests in flight'],
  ['requests', 'requests made'],
  ['vertices', 'vertices'],
  ['first-globe', 'first globe'],
];

// What the forest is: shape, basis, its levels (base level, and the deepest where the source
// needed more) and its tolerance T when it has one.
export function datasetText(info) {
  const t = forestTerms(info);
  const levels = t.maxLevel > t.level ? `levels ${t.level} to ${t.maxLevel}` : `level ${t.level}`;
  const tolerance = t.tolerance > 0 ? `, T ${formatMetres(t.tolerance)}` : '';
  return `${info.shape}, ${info.basis}, ${levels}${tolerance}${footprintText(info.footprint)}`;
}

// "; regional: 60.5..109.5 E, 10.5..49.5 N" for a regional forest's footprint, else "".
function footprintText(f) {
  if (!f) return '';
  const lon = (x) => `${Math.abs(x)} ${x < 0 ? 'W' : 'E'}`;
  const lat = (y) => `${Math.abs(y)} ${y < 0 ? 'S' : 'N'}`;
  return `; regional: ${lon(f.west)}..${lon(f.east)}, ${lat(f.south)}..${lat(f.north)}`;
}

// "12.0 m against the source" (bound_kind "source": format version 3) or "... against the forest"
// (older forests, whose bounds hold against their own full-resolution synthesis).
export function boundText(bound, info) {
  if (bound === null || bound === undefined || !Number.isFinite(Number(bound))) return '–';
  const against = forestTerms(info).boundKind === 'source' ? 'the source' : 'the forest';
  return `${formatMetres(Number(bound))} against ${against}`;
}

// The deepest level among the vertices in sight, with the deepest the forest has beside it.
export function deepestLevelText(level, info) {
  return info ? `${level} (forest: ${forestTerms(info).maxLevel})` : String(level);
}

export class Panel {
  constructor(root) {
    this.root = root;
    root.innerHTML = `
      <h1>spherelet</h1>
      <label id="forest-switch" hidden>forest <select id="forest"></select></label>
      <div class="dataset" data-field="dataset"></div>
      <div class="bound">bound: <span id="stat-bound">–</span></div>
      <dl>${FIELDS.map(([k, label]) => `<dt>${label}</dt><dd id="stat-${k}">–</dd>`).join('')}</dl>
      <label>tolerance <output id="tolerance-value"></output> px
        <input id="tolerance" type="range" min="1" max="8" step="0.5"></label>
      <label>exaggeration <output id="exaggeration-value"></output>x
        <input id="exaggeration" type="range" min="1" max="100" step="1"></label>
      <label><input id="shading" type="checkbox"> hillshade</label>
      <div id="pick" class="pick">click the globe for latitude, longitude and elevation</div>
      <div id="error" class="error" hidden></div>`;
    this.tolerance = root.querySelector('#tolerance');
    this.exaggeration = root.querySelector('#exaggeration');
    this.shading = root.querySelector('#shading');
    this.info = null;
    this.deepestLevel = null;
  }

  // The server's forests (GET /v1/forests) as a choice, shown when there is more than one;
  // `onPick(name)` when another is chosen.
  setForests(list, current, onPick) {
    const select = this.root.querySelector('#forest');
    select.replaceChildren(
      ...list.forests.map((f) => {
        const option = document.createElement('option');
        option.value = f.name;
        option.textContent = f.default ? `${f.name} (default)` : f.name;
        return option;
      }),
    );
    select.value = current ?? list.default;
    this.root.querySelector('#forest-switch').hidden = list.forests.length < 2;
    select.onchange = () => onPick(select.value);
  }

  set(key, value, text) {
    const el = this.root.querySelector(`#stat-${key}`);
    el.dataset.value = String(value);
    el.textContent = text ?? String(value);
  }

  setInfo(info) {
    this.info = info;
    const el = this.root.querySelector('[data-field=dataset]');
    el.textContent = datasetText(info);
    const t = forestTerms(info);
    Object.assign(el.dataset, {
      boundKind: t.boundKind,
      tolerance: String(t.tolerance),
      level: String(t.level),
      maxLevel: String(t.maxLevel),
    });
    if (this.deepestLevel !== null) this.setDeepestLevel(this.deepestLevel);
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
    // The bound for what is on screen: that of the complete stream the view's box is held at.
    if (s.bound !== undefined) this.set('bound', s.bound ?? '', boundText(s.bound, this.info));
  }

  // The deepest level in sight (main.js reads it from the mesh on screen); data-value is it alone.
  setDeepestLevel(level) {
    this.deepestLevel = level;
    this.set('deepest-level', level, deepestLevelText(level, this.info));
    if (this.info) {
      const el = this.root.querySelector('#stat-deepest-level');
      el.dataset.maxLevel = String(forestTerms(this.info).maxLevel);
    }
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
    this.shading.checked = s.shading !== false;
    this.root.querySelector('#tolerance-value').textContent = s.tolerance;
    this.root.querySelector('#exaggeration-value').textContent = s.exaggeration;
  }

  onSettings(callback) {
    const read = () => {
      const s = {
        tolerance: Number(this.tolerance.value),
        exaggeration: Number(this.exaggeration.value),
        shading: this.shading.checked,
      };
      this.setSettings(s);
      callback(s);
    };
    this.tolerance.addEventListener('input', read);
    this.exaggeration.addEventListener('input', read);
    this.shading.addEventListener('change', read);
  }
}

export function formatMetres(m) {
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
